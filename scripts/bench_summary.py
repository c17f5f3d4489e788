#!/usr/bin/env python3
"""Turn Google Benchmark JSON (with repetitions) into a Markdown table of medians.

Usage: bench_summary.py [--trials trials.csv] [--campaign-wall-s S] micro.json [newer.json ...] > summary.md
A benchmark present in several files is taken from the last one that has it (a partial rerun with
--benchmark_filter updates just those rows). The first table holds the figures of issue 13 against
their targets; --trials (a 30-obstacle paper campaign's trials.csv) adds the per-call planning
time, --campaign-wall-s the wall time of the whole scenarios/paper.yaml with --jobs 2.
"""
import csv
import json
import statistics
import sys

# Issue 13's table: (benchmark run name, figure before the issue, target in ns).
TARGETS = [
    ("BM_SpotInitialCycle", "15.2 to 17.3 ms", 5e6),
    ("BM_SpotIncrementalCycle", "2.2 to 2.9 ms", 1e6),
    ("BM_HashGridBuild/30", "40.6 to 46.7 ms", 5e6),
    ("BM_HashGridBuildAllBins/30", "(new: build plus all 81 bins, the eager cost)", None),
    ("BM_HashGridQuery/30", "556 to 724 ns", 150.0),
    ("BM_MincoSolve<3>/8", "2.9 to 3.0 us", 1.5e3),
    ("BM_TrajOpt8Pieces/spot", "11.0 to 11.4 ms", 4e6),
    ("BM_TrajOpt8Pieces/full", "(the defaults the baselines use: memory 16, about 400 evaluations)", None),
    ("BM_IntersectionVertices", "26.6 us", 10e3),
]


def fmt_time(value, unit):
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]
    ns = value * scale
    if ns < 1e3:
        return f"{ns:.1f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def load(paths):
    ctx, order, latest = {}, [], {}
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        ctx = data.get("context", ctx)
        for b in data.get("benchmarks", []):
            key = (b.get("run_name", b["name"]), b.get("aggregate_name", ""))
            if key not in latest:
                order.append(key)
            latest[key] = b
    return ctx, [latest[k] for k in order]


def to_ns(value, unit):
    return value * {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]


def plan_ms_figures(path):
    """Median of the per-trial plan_ms_median and max of plan_ms_max over SPOT rows at 30 obstacles."""
    med, mx = [], []
    with open(path) as f:
        for r in csv.DictReader(f):
            if r.get("obstacles") != "30" or not r.get("plan_ms_median") or not r.get("method", "").startswith("spot"):
                continue
            med.append(float(r["plan_ms_median"]))
            mx.append(float(r["plan_ms_max"]))
    if not med:
        return None
    return statistics.median(med), max(mx), len(med)


def main(argv):
    trials, wall_s, paths = None, None, []
    i = 0
    while i < len(argv):
        if argv[i] == "--trials":
            trials = argv[i + 1]
            i += 2
        elif argv[i] == "--campaign-wall-s":
            wall_s = float(argv[i + 1])
            i += 2
        else:
            paths.append(argv[i])
            i += 1
    ctx, benchmarks = load(paths)
    rows = []
    for b in benchmarks:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        counters = {k: v for k, v in b.items()
                    if k not in ("name", "run_name", "run_type", "repetitions", "repetition_index",
                                 "threads", "iterations", "real_time", "cpu_time", "time_unit",
                                 "aggregate_name", "aggregate_unit", "family_index",
                                 "per_family_instance_index", "label", "error_occurred",
                                 "error_message")
                    and isinstance(v, (int, float))}
        extra = ", ".join(f"{k}={v:.4g}" for k, v in sorted(counters.items()))
        rows.append((name, fmt_time(b["real_time"], b["time_unit"]),
                     fmt_time(b["cpu_time"], b["time_unit"]), extra))
    print("# Microbenchmarks (medians)\n")
    print(f"Host: {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs at "
          f"{ctx.get('mhz_per_cpu', '?')} MHz; Google Benchmark library build: {ctx.get('library_build_type', '?')} (our code: Release); "
          f"date: {ctx.get('date', '?')}.\n")
    load_avg = ctx.get("load_avg")
    if load_avg:
        print("Machine load when the run started (1/5/15 min): " + ", ".join(f"{x:.1f}" for x in load_avg) + ".\n")
    print("Regenerate with `scripts/bench` (medians of 5 repetitions). Names say what is measured: BM_StaticNearest/<nanoflann|pcl|brute>/<points>, BM_LidarScan/<bullet|analytic> (analytic: the closed-form backend the trials use), BM_DepthFrame/<backend>/<width>/<height>.\n")
    medians = {}
    for b in benchmarks:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        medians[b.get("run_name", b["name"])] = to_ns(b["cpu_time"], b["time_unit"])
    print("## Issue 13 figures (CPU medians)\n")
    print("| figure | before the issue | target | now | met |")
    print("|---|---|---|---|---|")
    for name, before, target in TARGETS:
        now = medians.get(name)
        now_s = fmt_time(now, "ns") if now is not None else "not run"
        met = "" if now is None or target is None else ("yes" if now <= target else "no")
        target_s = "-" if target is None else f"at most {fmt_time(target, 'ns')}"
        print(f"| `{name}` | {before} | {target_s} | {now_s} | {met} |")
    if trials:
        fig = plan_ms_figures(trials)
        if fig:
            print(f"| plan_ms, 30-obstacle paper trials ({fig[2]} trials of {trials}) | median of trial medians 22 ms, max 301 ms | median at most 5 ms, max at most 50 ms | median {fig[0]:.1f} ms, max {fig[1]:.1f} ms | {'yes' if fig[0] <= 5 and fig[1] <= 50 else 'no'} |")
    else:
        print("| plan_ms, 30-obstacle paper trials | median of trial medians 22 ms, max 301 ms | median at most 5 ms, max at most 50 ms | not measured (pass --trials) | |")
    if wall_s is not None:
        print(f"| scenarios/paper.yaml, --jobs 2 | about 20 minutes | at most 10 minutes | {wall_s / 60:.1f} min | {'yes' if wall_s <= 600 else 'no'} |")
    else:
        print("| scenarios/paper.yaml, --jobs 2 | about 20 minutes | at most 10 minutes | not measured (pass --campaign-wall-s) | |")
    print("\n## Every benchmark\n")
    print("Wall time is inflated when other work shares the machine (see the load above: the committed run shared 2 cores with five other engineers building); CPU time is the figure to compare.\n")
    print("| benchmark | wall (median) | CPU (median) | counters |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| `{r[0]}` | {r[1]} | {r[2]} | {r[3]} |")


if __name__ == "__main__":
    main(sys.argv[1:])
