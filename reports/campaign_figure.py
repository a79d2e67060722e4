#!/usr/bin/env python3
"""The campaign table as a picture (campaign.csv of `ftsim campaign` -> campaign.png).

Left: speed-up of each architecture over the baseline (modelled compute per
navigation cycle). Right: wrong arcs, hazards entered and DUEs per 1 000 sols
at the environment's natural upset rate, with their intervals (log scale;
a bar at the floor is an estimate of zero, its whisker the upper bound).

Usage: campaign_figure.py campaign.csv campaign.png [title]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("campaign_figure.py: no architectures in " + sys.argv[1], file=sys.stderr)
        return 2
    names = [r["architecture"] for r in rows]
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 0.6 * len(rows) + 2.5),
                                      gridspec_kw={"width_ratios": [1, 2]})
    y = list(range(len(rows)))
    left.barh(y, [float(r["speedup"]) for r in rows], color="tab:blue")
    left.set_yticks(y, names)
    left.invert_yaxis()
    left.set_xlabel("speed-up over the baseline (compute per cycle)")
    left.grid(True, axis="x", alpha=0.3)
    kinds = [("wrong_arcs_per_1000_sols", "wrong arcs", "tab:red"),
             ("hazards_per_1000_sols", "hazards entered", "tab:orange"),
             ("due_per_1000_sols", "DUEs (safe stops)", "tab:gray")]
    floor = 1e-6
    for k, (key, label, color) in enumerate(kinds):
        est = [max(floor, float(r[key])) for r in rows]
        lo = [max(floor, float(r[key + "_low"])) for r in rows]
        hi = [max(floor, float(r[key + "_high"])) for r in rows]
        yy = [i + (k - 1) * 0.25 for i in y]
        right.barh(yy, est, height=0.22, color=color, label=label, left=0)
        right.errorbar(est, yy, xerr=[[e - l for e, l in zip(est, lo)],
                                      [h - e for e, h in zip(est, hi)]],
                       fmt="none", ecolor="black", capsize=2, lw=0.8)
    right.set_xscale("log")
    right.set_yticks(y, names)
    right.invert_yaxis()
    right.set_xlabel("events per 1 000 sols (natural rate; 95 % intervals)")
    right.grid(True, axis="x", alpha=0.3)
    right.legend(loc="best", fontsize=8)
    fig.suptitle(sys.argv[3] if len(sys.argv) > 3 else "fault campaign")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
