#!/usr/bin/env python3
"""Figures of a campaign folder: success-rate bars with Wilson 95 % intervals, path-length box
plots (successful trials) and the time-to-goal ECDF, as PNG and PDF in DIR/figures/.

Usage: scripts/figures.py DIR        (reads DIR/trials.csv; any row order)
"""
import csv
import json
import os
import shutil
import subprocess
import sys

try:
    import matplotlib
except ModuleNotFoundError:
    sys.exit(f"figures: needs matplotlib for {sys.executable} (Python {sys.version.split()[0]}); "
             "Debian: apt install python3-matplotlib (scripts/setup), then run it with /usr/bin/python3")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

def find_spotsim():
    """$SPOTSIM, else this checkout's build/bin/spotsim, else `spotsim` on PATH."""
    if os.environ.get("SPOTSIM"):
        return os.environ["SPOTSIM"]
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "bin", "spotsim")
    return here if os.access(here, os.X_OK) else shutil.which("spotsim")


def method_labels():
    """(labels, paper order) from the method registry: `spotsim methods --format json` (each
    method's descriptor). Without a spotsim: names as labels, alphabetical order."""
    exe = find_spotsim()
    if not exe:
        return {}, []
    out = subprocess.run([exe, "methods", "--format", "json"], capture_output=True, text=True, check=True).stdout
    methods = json.loads(out)
    labels = {m["name"]: m["label"] for m in methods}
    paper = sorted((m for m in methods if m["paper_row"] > 0), key=lambda m: m["paper_row"])
    return labels, [m["name"] for m in paper]


LABELS = {}
PAPER_ORDER = []


def table_rows(d):
    """The long-format rows of `spotsim table DIR --format csv` (results/SCHEMA.md "Tables"): the
    Wilson intervals are computed once, in bench/campaign/src/stats.cpp, and read here. DIR/table.csv
    (scripts/run) is used when it is newer than trials.csv; otherwise spotsim writes it afresh."""
    cached = os.path.join(d, "table.csv")
    trials = os.path.join(d, "trials.csv")
    if os.path.exists(cached) and os.path.getmtime(cached) >= os.path.getmtime(trials):
        with open(cached, newline="") as f:
            text = f.read()
    else:
        exe = find_spotsim()
        if not exe:
            sys.exit(f"figures: no spotsim to compute the table of {d} (set SPOTSIM=build/bin/spotsim)")
        text = subprocess.run([exe, "table", d, "--format", "csv"], check=True, capture_output=True,
                              text=True).stdout
    return list(csv.DictReader(text.splitlines()))


def success_intervals(d):
    """{(cell, method, obstacles): (success %, Wilson low %, Wilson high %)} from Table I."""
    out = {}
    for r in table_rows(d):
        if r["table"] != "I":
            continue
        v = out.setdefault((r.get("cell", ""), r["method"], int(r["obstacles"])), {})
        v[r["metric"]] = float(r["value"])
    return {k: (v["success_pct"], v["wilson_lo_pct"], v["wilson_hi_pct"]) for k, v in out.items()
            if {"success_pct", "wilson_lo_pct", "wilson_hi_pct"} <= v.keys()}


def error_bar(iv):
    """(y, below, above) of one interval; the clip at 0 guards the printed rounding at 0 or 100 %."""
    p, a, b = iv
    return p, max(0.0, p - a), max(0.0, b - p)


def order(methods):
    rank = {m: i for i, m in enumerate(PAPER_ORDER)}
    return sorted(set(methods), key=lambda m: (rank.get(m, len(rank)), m))


def load(path):
    with open(path, newline="") as f:
        text = f.read()
    if text and not text.endswith("\n"):  # torn last row of an interrupted run
        text = text[: text.rfind("\n") + 1]
    return list(csv.DictReader(text.splitlines()))


def save(fig, out_dir, name):
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out_dir, f"{name}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)


# The paper's default of each factor of scenarios/sensitivity.yaml (where the `default` cell sits).
FACTOR_DEFAULTS = {"latency_s": "0.05", "noise": "none", "speed_max": "0.5"}
FACTOR_LABELS = {"latency_s": "planning latency (s)", "noise": "tracker noise",
                 "speed_max": "obstacle top speed (m/s)"}


def sensitivity(rows, cells, intervals, out):
    """Success rate vs each factor of a sweep (cells named factor=value; a cell named `default`
    joins every factor at FACTOR_DEFAULTS), Wilson 95 % intervals: DIR/figures/sensitivity."""
    groups = {}
    for c in cells:
        if "=" in c and " " not in c:
            k, v = c.split("=", 1)
            groups.setdefault(k, []).append((v, c))
    if not groups:  # cartesian cells: one axis, the cell names
        groups = {"cell": [(c, c) for c in cells]}
    if "default" in cells:
        for k in groups:
            groups[k].append((FACTOR_DEFAULTS.get(k, "default"), "default"))
    for k in groups:
        def key(vc):
            try:
                return (0, float(vc[0]), "")
            except ValueError:
                return (0 if vc[0] in ("none", "default") else 1, 0.0, vc[0])
        groups[k].sort(key=key)
    methods = order(r["method"] for r in rows)
    fig, axes = plt.subplots(1, len(groups), figsize=(3.4 * len(groups), 3.4), sharey=True, squeeze=False)
    for ax, (k, vcs) in zip(axes[0], groups.items()):
        for i, m in enumerate(methods):
            xs, ys, lo, hi = [], [], [], []
            for j, (v, c) in enumerate(vcs):
                ivs = [iv for (cc, mm, _), iv in intervals.items() if cc == c and mm == m]
                if len(ivs) != 1:  # no trial, or several obstacle counts (not a one-axis sweep)
                    continue
                p, below, above = error_bar(ivs[0])
                xs.append(j + 0.08 * (i - (len(methods) - 1) / 2))
                ys.append(p)
                lo.append(below)
                hi.append(above)
            ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=LABELS.get(m, m))
        ax.set_xticks(range(len(vcs)))
        ax.set_xticklabels([v for v, _ in vcs])
        ax.set_xlabel(FACTOR_LABELS.get(k, k))
        ax.set_ylim(0, 105)
    axes[0][0].set_ylabel("success rate (%)")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle("Sensitivity: success rate (Wilson 95 % interval), one factor at a time")
    save(fig, out, "sensitivity")


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = argv[1]
    labels, paper_order = method_labels()
    LABELS.update(labels)
    PAPER_ORDER.extend(paper_order)
    rows = load(os.path.join(d, "trials.csv"))
    if not rows:
        print(f"figures: {d}/trials.csv has no rows", file=sys.stderr)
        return 2
    out = os.path.join(d, "figures")
    os.makedirs(out, exist_ok=True)
    cells = []
    for r in rows:
        if r.get("cell", "") not in cells:
            cells.append(r.get("cell", ""))
    intervals = success_intervals(d)
    if cells != [""]:
        sensitivity(rows, cells, intervals, out)
        # The per-count figures below show the first cell (the default of a one-factor study),
        # and say so in their titles.
        rows = [r for r in rows if r.get("cell", "") == cells[0]]
    shown = f", cell {cells[0]}" if cells != [""] else ""
    methods = order(r["method"] for r in rows)
    counts = sorted({int(r["obstacles"]) for r in rows})
    cell = {}
    for r in rows:
        cell.setdefault((r["method"], int(r["obstacles"])), []).append(r)

    # Success rate per method and obstacle count, Wilson 95 % error bars.
    fig, ax = plt.subplots(figsize=(7, 3.6))
    width = 0.8 / max(1, len(methods))
    for i, m in enumerate(methods):
        xs, ys, lo, hi = [], [], [], []
        for j, c in enumerate(counts):
            iv = intervals.get((cells[0], m, c))
            if iv is None:
                continue
            p, below, above = error_bar(iv)
            xs.append(j + (i - (len(methods) - 1) / 2) * width)
            ys.append(p)
            lo.append(below)
            hi.append(above)
        ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=LABELS.get(m, m))
    ax.set_xticks(range(len(counts)))
    ax.set_xticklabels([f"{c} obstacles" for c in counts])
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Success rate (Wilson 95 % interval)" + shown)
    save(fig, out, "success_rate")

    # Path length of successful trials.
    fig, axes = plt.subplots(1, len(counts), figsize=(3.2 * len(counts), 3.4), sharey=True, squeeze=False)
    for ax, c in zip(axes[0], counts):
        data, labels = [], []
        for m in methods:
            v = [float(r["path_length_m"]) for r in cell.get((m, c), []) if r["outcome"] == "success"]
            data.append(v if v else [float("nan")])
            labels.append(LABELS.get(m, m))
        ax.boxplot(data, labels=labels)
        ax.set_title(f"{c} obstacles{shown}")
        ax.tick_params(axis="x", rotation=60, labelsize=7)
    axes[0][0].set_ylabel("path length (m), successful trials")
    save(fig, out, "path_length")

    # Time to goal ECDF (failures never reach 1: the curve ends at the success rate).
    fig, axes = plt.subplots(1, len(counts), figsize=(3.2 * len(counts), 3.2), sharey=True, squeeze=False)
    for ax, c in zip(axes[0], counts):
        for m in methods:
            rs = cell.get((m, c), [])
            if not rs:
                continue
            t = sorted(float(r["flight_time_s"]) for r in rs if r["outcome"] == "success")
            ys = [(i + 1) / len(rs) for i in range(len(t))]
            ax.step([0.0] + t, [0.0] + ys, where="post", label=LABELS.get(m, m))
        ax.set_title(f"{c} obstacles{shown}")
        ax.set_xlabel("time to goal (s)")
    axes[0][0].set_ylabel("fraction of trials at the goal")
    axes[0][-1].legend(fontsize=7)
    save(fig, out, "time_to_goal_ecdf")
    extra = ",sensitivity" if cells != [""] else ""
    print(f"figures: wrote {out}/{{success_rate,path_length,time_to_goal_ecdf{extra}}}.{{png,pdf}}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
