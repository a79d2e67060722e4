#!/usr/bin/env python3
"""Draws the figures of `ftsim report` from the data files it writes.

Every number comes from DATA_DIR (written by the C++ side); this script only
lays them out. A figure is drawn when its data file exists:

  throughput.csv   -> throughput.png          (part 1, throughput_figure.py)
  trade.csv        -> trade.png               (part 2)
  outcomes.csv     -> outcomes.png            (part 3)
  seu_rates.csv    -> seu_rates.png           (part 4)
  table3.csv       -> table3.png              (part 5)
  paths.csv, maps.csv, rocks.csv -> traverse_maps.png   (part 6)
  diagnostic.json  -> gestalt_diagnostic.png  (part 6)

Usage: report_figures.py DATA_DIR FIGURE_DIR
"""
import csv
import json
import math
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Ellipse, Patch, Polygon  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import throughput_figure  # noqa: E402

DPI = 110
ARCH_COLOURS = ["#7f3c8d", "#11a579", "#3969ac", "#f2b701", "#e73f74", "#80ba5a", "#e68310",
                "#008695", "#cf1c90", "#4b4b8f"]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    return float(s) if s not in ("", None) else float("nan")


def colours(names):
    return {n: ARCH_COLOURS[i % len(ARCH_COLOURS)] for i, n in enumerate(names)}


def save(fig, path):
    # "tight": nothing (a label, a legend) is cut at the edges.
    fig.savefig(path, dpi=DPI, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)


# Part 2 ------------------------------------------------------------------

def trade(data, out):
    rs = rows(data)
    names = [r["architecture"] for r in rs]
    col = colours(names)
    fig, ax = plt.subplots(figsize=(9, 5.6))
    vals = []
    for r in rs:
        for key, ok in (("wrong_arcs", r["extrapolated"] == "1"), ("hazards", r["hazards_measured"] == "1")):
            if ok:
                vals += [v for v in (num(r[key]), num(r[key + "_high"])) if v > 0]
    floor = min(vals) / 5 if vals else 1e-3
    kinds = [("wrong_arcs", "extrapolated", "o", "wrong arcs accepted (job-level)", -0.06),
             ("hazards", "hazards_measured", "^", "hazards entered (traverse-level)", 0.06)]
    for r in rs:
        x0 = num(r["speedup"])
        for key, flag, marker, _, dx in kinds:
            if r[flag] != "1":
                continue
            x = x0 + dx  # the two kinds side by side at the architecture's speed-up
            est, lo, hi = num(r[key]), num(r[key + "_low"]), num(r[key + "_high"])
            c = col[r["architecture"]]
            if est > 0:
                ax.errorbar([x], [est], yerr=[[est - max(lo, floor)], [hi - est]], fmt=marker,
                            color=c, ms=8, capsize=4, lw=1.4)
            else:
                # zero observed: the upper bound, with an arrow down
                ax.errorbar([x], [hi], yerr=[[hi * 0.6]], uplims=[True], fmt=marker, color=c,
                            mfc="white", ms=8, capsize=0, lw=1.4)
    ax.set_yscale("log")
    ax.set_ylim(bottom=floor)
    ax.set_xlabel("speed-up over the baseline (modelled compute per navigation cycle) [x]")
    ax.set_ylabel("navigation errors per 1 000 sols (log)")
    ax.grid(True, which="major", alpha=0.3)
    arch_handles = [Line2D([], [], color=col[n], marker="s", ls="", ms=8, label=n) for n in names]
    kind_handles = [Line2D([], [], color="0.3", marker=m, ls="", ms=8, label=l)
                    for _, _, m, l, _ in kinds]
    kind_handles.append(Line2D([], [], color="0.3", marker="o", mfc="white", ls="", ms=8,
                               label="none observed: 95 % upper bound"))
    leg = ax.legend(handles=arch_handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                    fontsize=8, title="architecture", title_fontsize=8)
    ax.add_artist(leg)
    ax.legend(handles=kind_handles, loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=8,
              title="event", title_fontsize=8)
    ax.set_title("The trade: speed against navigation errors (95 % intervals)", fontsize=11)
    fig.tight_layout()
    save(fig, out)


# Part 3 ------------------------------------------------------------------

CLASS_COLOURS = {"masked": "#9ecae1", "corrected": "#31a354", "recovered": "#a1d99b",
                 "crash": "#756bb1", "hang": "#bcbddc", "DUE": "#fd8d3c", "SDC": "#de2d26",
                 "not applied": "#d9d9d9"}


def outcomes(data, out):
    rs = rows(data)
    classes = list(dict.fromkeys(r["class"] for r in rs))
    groups = {"architecture": [], "target": []}
    counts = {}
    for r in rs:
        key = (r["grouping"], r["group"])
        if r["group"] not in groups[r["grouping"]]:
            groups[r["grouping"]].append(r["group"])
        counts.setdefault(key, {})[r["class"]] = int(r["count"])
    n_rows = max(len(groups["architecture"]), len(groups["target"]), 1)
    fig, axes = plt.subplots(1, 2, figsize=(13, 0.45 * n_rows + 2.6))
    for ax, grouping, title in ((axes[0], "architecture", "per architecture"),
                                (axes[1], "target", "per fault target (all architectures)")):
        names = groups[grouping]
        for i, g in enumerate(names):
            c = counts[(grouping, g)]
            total = sum(c.values())
            left = 0.0
            for k in classes:
                share = 100.0 * c.get(k, 0) / total if total else 0
                if share > 0:
                    ax.barh(i, share, left=left, color=CLASS_COLOURS.get(k, "0.5"),
                            edgecolor="white", lw=0.5)
                    if share >= 7:
                        ax.text(left + share / 2, i, f"{share:.0f}", ha="center", va="center",
                                fontsize=7)
                left += share
            ax.text(101, i, f"n={total}", va="center", fontsize=8)
        ax.set_yticks(range(len(names)), names, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlim(0, 112)
        ax.set_xticks([0, 20, 40, 60, 80, 100])
        ax.set_xlabel("share of job-level upsets [%]")
        ax.set_title(title, fontsize=10)
    handles = [Patch(color=CLASS_COLOURS.get(k, "0.5"), label=k) for k in classes]
    fig.legend(handles=handles, loc="lower center", ncol=len(classes), fontsize=8,
               frameon=False)
    fig.suptitle("Outcome classes of job-level upsets", fontsize=11)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    save(fig, out)


# Part 4 ------------------------------------------------------------------

ENV_MARKERS = ["s", "P", "X", "h", "*", "p"]


def seu_rates(data, out):
    rs = rows(data)
    names = list(dict.fromkeys(r["architecture"] for r in rs))
    col = colours(names)
    envs = list(dict.fromkeys(r["label"] for r in rs if r["kind"] == "environment"))
    env_marker = {e: ENV_MARKERS[i % len(ENV_MARKERS)] for i, e in enumerate(envs)}
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.4))
    panels = [("sdc", "silent data corruptions per 1 000 sols"),
              ("due", "DUEs (safe stops) per 1 000 sols"),
              ("p_two_per_cycle", "P(two or more upsets in one cycle)")]
    positive = [num(r[k]) for r in rs for k in ("sdc_high", "due_high", "p_two_per_cycle")
                if r.get(k) and num(r[k]) > 0]
    for ax, (key, label) in zip(axes, panels):
        for a in names:
            c = col[a]
            curve = [r for r in rs if r["architecture"] == a and r["kind"] == "curve"]
            x = [num(r["upsets_per_hour"]) for r in curve]
            ok = [r["single_fault"] == "1" for r in curve]
            if key == "p_two_per_cycle":
                y = [num(r[key]) for r in curve]
                lo = hi = None
            else:
                if not curve or curve[0][key] == "":
                    continue
                est = [num(r[key]) for r in curve]
                lo = [num(r[key + "_low"]) for r in curve]
                hi = [num(r[key + "_high"]) for r in curve]
                y = est if any(v > 0 for v in est) else hi
            # solid where the single-fault assumption holds, dashed beyond
            xs_ok = [xi for xi, o in zip(x, ok) if o]
            ys_ok = [yi for yi, o in zip(y, ok) if o]
            cut = len(xs_ok)
            zero = key != "p_two_per_cycle" and not any(v > 0 for v in [num(r[key]) for r in curve])
            style = ":" if zero else "-"
            ax.plot(xs_ok, ys_ok, style, color=c, lw=1.8)
            ax.plot(x[max(cut - 1, 0):], y[max(cut - 1, 0):], "--", color=c, lw=1.2, alpha=0.7)
            if lo is not None and not zero:
                ax.fill_between(x, [max(v, 1e-30) for v in lo], hi, color=c, alpha=0.12, lw=0)
            for r in rs:
                if r["architecture"] != a or r[key] == "":
                    continue
                xv, yv = num(r["upsets_per_hour"]), num(r[key])
                if key != "p_two_per_cycle" and zero:
                    yv = num(r[key + "_high"])
                if not yv > 0:
                    continue
                if r["kind"] == "environment":
                    ax.plot([xv], [yv], env_marker[r["label"]], color=c, mec="black", mew=0.5,
                            ms=7)
                elif r["kind"] == "limit":
                    ax.plot([xv], [yv], "o", color="white", mec=c, mew=2, ms=8)
                elif r["kind"] == "observed" and key != "p_two_per_cycle":
                    est, l, h = num(r[key]), num(r[key + "_low"]), num(r[key + "_high"])
                    if est > 0:
                        ax.errorbar([xv], [est], yerr=[[est - max(l, est * 1e-3)], [h - est]],
                                    fmt="D", color=c, mec="black", ms=7, capsize=3)
                    else:
                        ax.errorbar([xv], [h], yerr=[[h * 0.6]], uplims=[True], fmt="D",
                                    color=c, mfc="white", ms=7)
                elif r["kind"] == "acceleration" and key == "p_two_per_cycle":
                    ax.plot([xv], [yv], "D", color=c, mec="black", ms=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        limits = [num(r["upsets_per_hour"]) for r in rs if r["kind"] == "limit"]
        if limits:
            # Beyond the first architecture's limit two upsets in one cycle
            # are no longer rare.
            ax.axvspan(min(limits), ax.get_xlim()[1], color="0.5", alpha=0.1, lw=0)
            ax.text(min(limits) * 1.15, 0.03, "multiple upsets\nper cycle not rare",
                    transform=ax.get_xaxis_transform(), fontsize=8, color="0.3")
        ax.set_xlabel("upsets per hour on the architecture's parts [1/h] (log)")
        ax.set_ylabel(label + " (log)")
        ax.grid(True, which="major", alpha=0.25)
        if key == "p_two_per_cycle" and positive:
            ax.set_ylim(bottom=max(min(positive) / 3, 1e-16), top=1.5)
    handles = [Line2D([], [], color=col[a], lw=2, label=a) for a in names]
    handles += [Line2D([], [], color="0.4", marker=env_marker[e], ls="", mec="black", label=e)
                for e in envs]
    handles += [Line2D([], [], color="0.4", lw=1.8, label="single-fault extrapolation (solid)"),
                Line2D([], [], color="0.4", lw=1.2, ls="--",
                       label="beyond its limit: P(>=2)/P(>=1) > 5 %"),
                Line2D([], [], color="0.4", lw=1.8, ls=":", label="0 observed: upper bound"),
                Line2D([], [], color="white", marker="o", mec="0.3", mew=2, ls="",
                       label="where the single-fault assumption ends"),
                Line2D([], [], color="0.4", marker="D", mec="black", ls="",
                       label="traverse-level trials (observed)")]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8, frameon=False)
    fig.suptitle("SDC and DUE rates against the SEU rate, across environments and accelerations",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    save(fig, out)


# Part 5 ------------------------------------------------------------------

GRID_MARKERS = {"50": "o", "20": "s", "10": "^"}


def table3(data, out):
    rs = [r for r in rows(data) if num(r["paper_s"]) > 0 and num(r["model_s"]) > 0]
    procs = list(dict.fromkeys(r["processor"] for r in rs))
    stages = list(dict.fromkeys(r["stage"] for r in rs))
    cmap = plt.get_cmap("tab20")
    scol = {s: ("black" if s == "total" else cmap(i % 20)) for i, s in enumerate(stages)}
    cols = 2 if len(procs) > 1 else 1
    lines = max((len(procs) + cols - 1) // cols, 1)
    fig, axes = plt.subplots(lines, cols, figsize=(6.2 * cols, 5.6 * lines + 1.4), squeeze=False)
    for ax in axes.flat[len(procs):]:
        ax.axis("off")
    for ax, p in zip(axes.flat, procs):
        mine = [r for r in rs if r["processor"] == p]
        lo = min(min(num(r["paper_s"]), num(r["model_s"])) for r in mine) / 2
        hi = max(max(num(r["paper_s"]), num(r["model_s"])) for r in mine) * 2
        ax.plot([lo, hi], [lo, hi], color="0.3", lw=1)
        ax.fill_between([lo, hi], [lo * 0.8, hi * 0.8], [lo * 1.2, hi * 1.2], color="0.85",
                        lw=0)
        for r in mine:
            ax.plot(num(r["paper_s"]), num(r["model_s"]), GRID_MARKERS.get(r["grid_cm"], "o"),
                    color=scol[r["stage"]], mec="black", mew=0.4, ms=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
        ax.set_xlabel("paper (seed Table 3) [s]")
        ax.set_ylabel("model [s]")
        ax.set_title(p + (" (seed Table 2)" if p.startswith("r3000") else ""), fontsize=10)
        ax.grid(True, which="major", alpha=0.25)
    handles = [Line2D([], [], color=scol[s], marker="o", ls="", mec="black", mew=0.4, label=s)
               for s in stages]
    handles += [Line2D([], [], color="0.5", marker=m, ls="", label=f"{g} cm grid")
                for g, m in GRID_MARKERS.items()]
    handles.append(Patch(color="0.85", label="within +-20 %"))
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8, frameon=False)
    fig.suptitle("Table 3 reproduced: modelled vs paper time per stage and grid size", fontsize=11)
    fig.tight_layout(rect=(0, 0.09, 1, 0.97))
    save(fig, out)


# Part 6 ------------------------------------------------------------------

def traverse_maps(data_dir, out):
    maps = rows(os.path.join(data_dir, "maps.csv"))
    paths = rows(os.path.join(data_dir, "paths.csv"))
    rocks = rows(os.path.join(data_dir, "rocks.csv"))
    n = len(maps)
    cols = min(n, 3)
    lines = (n + cols - 1) // cols
    fig, axes = plt.subplots(lines, cols, figsize=(6.2 * cols, 6.4 * lines + 0.6), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, m in zip(axes.flat, maps):
        mine = [p for p in paths if p["trial"] == m["trial"]]
        xs = [num(p["x"]) for p in mine]
        ys = [num(p["y"]) for p in mine]
        # The paths' neighbourhood, square, at least 4 m across.
        cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
        half = max(max(xs) - min(xs), max(ys) - min(ys), 3.0) / 2 + 1.0
        x0, x1, y0, y1 = cx - half, cx + half, cy - half, cy + half
        for r in rocks:
            if r["scenario"] != m["scenario"]:
                continue
            hazard = r["hazard"] == "1"
            ax.add_patch(Ellipse((num(r["x"]), num(r["y"])), 2 * num(r["semi_major"]),
                                 2 * num(r["semi_minor"]),
                                 angle=math.degrees(num(r["orientation"])),
                                 facecolor="#d08c60" if hazard else "none",
                                 edgecolor="#8c2d04" if hazard else "0.55", lw=0.8))
        for run, style in (("golden", dict(color="black", lw=4, alpha=0.45, marker="o", ms=4,
                                           label="golden (fault-free)")),
                           ("faulty", dict(color="#e41a1c", lw=1.4, ls="--", marker=".", ms=5,
                                           label="faulty"))):
            pts = [p for p in mine if p["run"] == run]
            ax.plot([num(p["x"]) for p in pts], [num(p["y"]) for p in pts], **style)
            if run == "faulty":
                first = int(m["first_arc_difference"])
                fp = [p for p in pts if p["cycle"] == str(first - 1)] if first > 0 else pts[:1]
                if first >= 0 and fp:
                    ax.plot(num(fp[0]["x"]), num(fp[0]["y"]), "o", color="#ff7f00", mec="black",
                            ms=9, label=f"first arc difference (cycle {first})")
                hz = [p for p in pts if p["hazards"] not in ("0", "")]
                if hz:
                    ax.plot([num(p["x"]) for p in hz], [num(p["y"]) for p in hz], "X",
                            color="#e41a1c", mec="black", ms=12, label="hazard entered")
        ax.plot(num(m["start_x"]), num(m["start_y"]), "o", color="#4daf4a", mec="black", ms=9,
                label="start")
        gx, gy = num(m["goal_x"]), num(m["goal_y"])
        if x0 <= gx <= x1 and y0 <= gy <= y1:
            ax.plot(gx, gy, "*", color="#377eb8", mec="black", ms=14, label="goal")
            ax.add_patch(plt.Circle((gx, gy), num(m["goal_tolerance"]), fill=False,
                                    color="#377eb8", ls=":"))
        else:
            # The goal lies off this view: an arrow towards it.
            dx, dy = gx - cx, gy - cy
            d = math.hypot(dx, dy)
            ax.annotate(f"goal ({gx:g}, {gy:g}) m, {d:.1f} m away",
                        xy=(cx + dx / d * half * 0.95, cy + dy / d * half * 0.95),
                        xytext=(cx + dx / d * half * 0.45, cy + dy / d * half * 0.45),
                        arrowprops=dict(arrowstyle="->", color="#377eb8", lw=1.5),
                        color="#377eb8", fontsize=8, ha="center")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_xlabel("world x [m]")
        ax.set_ylabel("world y [m]")
        ax.grid(True, alpha=0.25)
        ax.set_title("\n".join(textwrap.wrap(m["label"], 56)), fontsize=9)
        ax.legend(loc="best", fontsize=7, framealpha=0.9)
    head = textwrap.wrap("Worst traverse-level trials: golden vs faulty true paths "
                         "(filled rocks: taller than obst-height)", 60 * cols)
    fig.suptitle("\n".join(head), fontsize=11)
    # Room for the suptitle above the panels' (wrapped) titles.
    fig.tight_layout(rect=(0, 0, 1, 1 - (0.035 * len(head) + 0.01) / lines))
    save(fig, out)


def diagnostic(data, out):
    with open(data) as f:
        d = json.load(f)
    runs = d["runs"]
    fig = plt.figure(figsize=(13, 10))
    grid = fig.add_gridspec(2, 2, height_ratios=[3, 1.4])
    cmap = plt.get_cmap("RdYlGn").copy()
    cmap.set_bad("0.6")
    xs, ys = [], []
    for r in runs:
        nx = r["xelts"]
        for i, u in enumerate(r["unknown"]):
            if not u:
                xs.append(r["x_min"] + (i % nx + 0.5) * r["xstep"])
                ys.append(r["y_min"] + (i // nx + 0.5) * r["ystep"])
        for arc in r["arcs"]:
            xs += [p[0] for p in arc["points"]]
            ys += [p[1] for p in arc["points"]]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    half = max(max(xs) - min(xs), max(ys) - min(ys)) / 2 + 0.4
    view = ((cx - half, cx + half), (cy - half, cy + half))
    for i, r in enumerate(runs):
        ax = fig.add_subplot(grid[0, i])
        nx, ny = r["xelts"], r["yelts"]
        img = [[float("nan") if r["unknown"][iy * nx + ix] else r["goodness"][iy * nx + ix]
                for ix in range(nx)] for iy in range(ny)]
        x0, y0 = r["x_min"], r["y_min"]
        x1, y1 = x0 + nx * r["xstep"], y0 + ny * r["ystep"]
        im = ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, vmin=0,
                       vmax=255, interpolation="nearest")
        for k, arc in enumerate(r["arcs"]):
            if not arc["points"]:
                continue
            xs = [p[0] for p in arc["points"]]
            ys = [p[1] for p in arc["points"]]
            if r["vetoed"][k]:
                ax.plot(xs, ys, color="#b2182b", lw=0.8, alpha=0.8)
            else:
                v = r["merged"][k] / 255
                ax.plot(xs, ys, color=(1 - v, 1 - v, 1 - v), lw=0.8)
        ch = r["arcs"][r["chosen"]]
        if ch["points"]:
            ax.plot([p[0] for p in ch["points"]], [p[1] for p in ch["points"]], color="#2166ac",
                    lw=3.5, label=f"chosen arc {r['chosen']}")
        ax.add_patch(Polygon(r["rover"], closed=True, fill=False, edgecolor="#2166ac", lw=1.5))
        # Zoom to the known cells and the arcs, the same view for both runs.
        ax.set_xlim(*view[0])
        ax.set_ylim(*view[1])
        ax.set_xlabel("world x [m]")
        ax.set_ylabel("world y [m]")
        ax.set_title(f"{r['run']}: chose arc {r['chosen']}"
                     + ("" if r["safe"] else " (no safe arc)"), fontsize=10)
        if ch["points"]:
            ax.legend(loc="upper right", fontsize=8)
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02, label="cell goodness (0 bad .. 255 good)")
    ax = fig.add_subplot(grid[1, :])
    styles = {"golden": dict(color="black", lw=2), "faulty": dict(color="#e41a1c", lw=1.4, ls="--")}
    for r in runs:
        ax.plot(range(len(r["merged"])), r["merged"], marker=".", label=f"{r['run']} merged vote",
                **styles.get(r["run"], {}))
        ax.plot([r["chosen"]], [r["merged"][r["chosen"]]], "o", ms=11, mfc="none",
                mec=styles.get(r["run"], {}).get("color", "k"), mew=2)
    kinds = [a["kind"] for a in runs[0]["arcs"]]
    for k in range(1, len(kinds)):
        if kinds[k] != kinds[k - 1]:
            ax.axvline(k - 0.5, color="0.6", lw=0.8)
    start = 0
    for k in range(1, len(kinds) + 1):
        if k == len(kinds) or kinds[k] != kinds[start]:
            ax.text((start + k - 1) / 2, 262, kinds[start].replace("point-turn", "turns"),
                    ha="center", fontsize=8, color="0.3")
            start = k
    ax.set_ylim(0, 280)
    ax.set_xlim(-0.5, len(kinds) - 0.5)
    ax.set_xlabel("candidate arc (vote order: forward hard left .. hard right, backward, turns)")
    ax.set_ylabel("merged vote (0..255)")
    ax.grid(True, alpha=0.25)
    ax.legend(loc="lower right", fontsize=8)
    title = "GESTALT at " + d["label"]
    if d.get("faults"):
        faults = d["faults"].split("; ")
        title += "\n" + (f"{len(faults)} upsets up to this cycle (listed in the report)"
                         if len(faults) > 1 else "upset: " + faults[0])
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save(fig, out)


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    data, figures = argv[1], argv[2]
    os.makedirs(figures, exist_ok=True)

    def have(name):
        return os.path.exists(os.path.join(data, name))

    def path(name):
        return os.path.join(data, name)

    def fig(name):
        return os.path.join(figures, name)

    if have("throughput.csv"):
        code = throughput_figure.main(["throughput_figure.py", path("throughput.csv"),
                                       fig("throughput.png")])
        if code:
            return code
    if have("trade.csv"):
        trade(path("trade.csv"), fig("trade.png"))
    if have("outcomes.csv"):
        outcomes(path("outcomes.csv"), fig("outcomes.png"))
    if have("seu_rates.csv"):
        seu_rates(path("seu_rates.csv"), fig("seu_rates.png"))
    if have("table3.csv"):
        table3(path("table3.csv"), fig("table3.png"))
    if have("maps.csv") and have("paths.csv") and have("rocks.csv"):
        traverse_maps(data, fig("traverse_maps.png"))
    if have("diagnostic.json"):
        diagnostic(path("diagnostic.json"), fig("gestalt_diagnostic.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
