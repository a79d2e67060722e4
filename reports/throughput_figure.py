#!/usr/bin/env python3
"""Draws throughput.png from the throughput.csv written by `ftsim throughput`.

Left: modelled compute time per navigation cycle for each architecture,
split into co-processor/master compute and redundancy overhead (transfers,
dispatch, digests, votes), with the speed-up over the baseline architecture
named in the CSV's `baseline` column (throughput.baseline). Right: metres per hour once image acquisition and driving are
included. Every number comes from the CSV; nothing is computed here but
the layout.

Usage: throughput_figure.py throughput.csv throughput.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    with open(argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"{argv[1]}: no architectures", file=sys.stderr)
        return 2
    names = [r["architecture"] for r in rows][::-1]
    compute = [float(r["compute_only_s"]) for r in rows][::-1]
    overhead = [float(r["overhead_s"]) for r in rows][::-1]
    speedup = [float(r["speedup_vs_baseline"]) for r in rows][::-1]
    baseline = rows[0]["baseline"]
    mph = [float(r["metres_per_hour"]) for r in rows][::-1]
    rad_hard = [r["master_only"] == "true" for r in rows][::-1]

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 0.55 * len(rows) + 2.2),
                                   gridspec_kw={"width_ratios": [3, 2]})
    y = range(len(names))
    colors = ["#b05a2a" if rh else "#2a6fb0" for rh in rad_hard]
    ax1.barh(y, compute, color=colors, label="compute")
    ax1.barh(y, overhead, left=compute, color="#e0b040", label="transfers, dispatch, digests, votes")
    ax1.set_xscale("log")
    totals = [c + o for c, o in zip(compute, overhead)]
    ax1.set_xlim(min(c for c in compute if c > 0) * 0.5, max(totals) * 3)
    ax1.set_yticks(list(y))
    ax1.set_yticklabels(names)
    ax1.set_xlabel("modelled compute time per nav cycle [s] (log)")
    for i, (c, o, s) in enumerate(zip(compute, overhead, speedup)):
        ax1.text((c + o) * 1.08, i, f"{s:.1f}x", va="center", fontsize=9)
    ax1.legend(loc="lower right", fontsize=8)
    ax1.set_title(f"Compute per cycle; speed-up vs {baseline}", fontsize=10)

    ax2.barh(y, mph, color=colors)
    ax2.set_yticks(list(y))
    ax2.set_yticklabels([])
    ax2.set_xlabel("traverse rate [m/h] (with image acquisition and driving)")
    for i, m in enumerate(mph):
        ax2.text(m * 1.02, i, f"{m:.1f}", va="center", fontsize=9)
    ax2.set_xlim(0, max(mph) * 1.2)
    ax2.set_title("Traverse rate", fontsize=10)
    fig.suptitle("ftsim throughput vs redundancy (modelled time; rad-hard master-only in brown)",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
