#!/usr/bin/env python3
"""Turn Google Benchmark JSON (with repetitions) into a Markdown table of medians.

Usage: bench_summary.py [--trials trials.csv] [--campaign-wall-s S] [--gcopter-minco-ns NS]
                        [--super-trial-baseline-s S] [--super-replay-baseline-ms MS]
                        micro.json [newer.json ...] > summary.md
A benchmark present in several files is taken from the last one that has it (a partial rerun with
--benchmark_filter updates just those rows). The first table holds the figures of issue 24 against
their targets, then the replay benchmarks (the figures of record for planning cost), then issue 13's
table. --trials (a paper campaign's trials.csv) adds the per-call planning time at 30 obstacles and
SUPER's cost per trial; --campaign-wall-s the wall time of the whole scenarios/paper.yaml with
--jobs 2; --gcopter-minco-ns GCOPTER's time for the same MINCO solve as BM_MincoSolveNewDurations<3>/8 (new
durations every call), measured side by side; --super-trial-baseline-s the baseline build's mean
wall_s of a super-5 trial at 30 obstacles; --super-replay-baseline-ms the baseline build's
BM_Replay/super_5 CPU time. A figure whose input is not given is marked "not measured".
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


def read_trials(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def per_method_plan_ms(rows, obstacles="30"):
    """method -> (median of trial plan_ms_median, max of plan_ms_max, mean wall_s, trials) at `obstacles`."""
    by = {}
    for r in rows:
        if r.get("obstacles") != obstacles or not r.get("plan_ms_median"):
            continue
        by.setdefault(r["method"], []).append(r)
    out = {}
    for m, rs in by.items():
        out[m] = (statistics.median(float(r["plan_ms_median"]) for r in rs),
                  max(float(r["plan_ms_max"]) for r in rs),
                  statistics.mean(float(r["wall_s"]) for r in rs if r.get("wall_s")) if any(r.get("wall_s") for r in rs) else None,
                  len(rs))
    return out


# The replay benchmarks: (run name, method).
REPLAYS = [("BM_Replay/spot", "spot"), ("BM_Replay/sogm", "sogm"), ("BM_Replay/super_5", "super-5")]


def met(ok):
    return "yes" if ok else "no"


def issue24_table(medians, counters, per_method, trials_path, args):
    """The figures of issue 24 with their targets (rows of a Markdown table)."""
    out = ["## Issue 24 figures\n",
           "| figure | target | now | met |",
           "|---|---|---|---|"]
    rep = counters.get("BM_Replay/spot", {})
    if "initial_median_ms" in rep:
        v = rep["initial_median_ms"]
        out.append(f"| SPOT Initial, CPU median per call (`BM_Replay/spot`; initial calls in the recording: {rep.get('initial_calls', 0):.0f}) "
                   f"| at most 5.00 ms | {v:.2f} ms | {met(v <= 5.0)} |")
    else:
        out.append("| SPOT Initial, CPU median per call (`BM_Replay/spot`) | at most 5.00 ms | not run | |")
    cyc = medians.get("BM_SpotInitialCycle")
    out.append(f"| SPOT Initial, synthetic cycle (`BM_SpotInitialCycle`, component figure) | at most 5.00 ms | "
               + (f"{fmt_time(cyc, 'ns')} | {met(cyc <= 5e6)} |" if cyc is not None else "not run | |"))
    hq = medians.get("BM_HashGridQuery/30")
    out.append("| hash-grid query (`BM_HashGridQuery/30`) | at most 150.0 ns | "
               + (f"{fmt_time(hq, 'ns')} | {met(hq <= 150.0)} |" if hq is not None else "not run | |"))
    fig = per_method.get("spot")
    if fig:
        out.append(f"| SPOT per-call max, 30-obstacle paper trials ({fig[3]} trials of {trials_path}) | at most 50 ms | "
                   f"{fig[1]:.1f} ms | {met(fig[1] <= 50.0)} |")
    else:
        out.append("| SPOT per-call max, 30-obstacle paper trials | at most 50 ms | not measured (pass --trials) | |")
    if "max_ms" in rep:
        out.append(f"| SPOT per-call max, CPU, replayed trial (`BM_Replay/spot`) | at most 50 ms | {rep['max_ms']:.1f} ms | {met(rep['max_ms'] <= 50.0)} |")
    minco = medians.get("BM_MincoSolveNewDurations<3>/8")
    if minco is not None and args["gcopter_minco_ns"] is not None:
        ratio = minco / args["gcopter_minco_ns"]
        out.append(f"| MINCO with new durations (`BM_MincoSolveNewDurations<3>/8`) vs GCOPTER ({args['gcopter_minco_ns']:.1f} ns side by side) "
                   f"| ratio at most 1.00 | {fmt_time(minco, 'ns')}, ratio {ratio:.2f} | {met(ratio <= 1.0)} |")
    else:
        now = fmt_time(minco, "ns") if minco is not None else "not run"
        out.append(f"| MINCO with new durations (`BM_MincoSolveNewDurations<3>/8`) vs GCOPTER | ratio at most 1.00 | {now}; ratio not measured (pass --gcopter-minco-ns) | |")
    sup = per_method.get("super-5")
    base = args["super_trial_baseline_s"]
    if sup and sup[2] is not None and base is not None:
        out.append(f"| super-5 mean wall_s per 30-obstacle trial ({sup[3]} trials) vs baseline {base:.3g} s | at most a third ({base / 3:.3g} s) "
                   f"| {sup[2]:.3g} s ({sup[2] / base:.2f} x) | {met(sup[2] <= base / 3)} |")
    else:
        out.append("| super-5 mean wall_s per 30-obstacle trial vs baseline | at most a third | not measured (pass --trials and --super-trial-baseline-s) | |")
    rs = medians.get("BM_Replay/super_5")
    base = args["super_replay_baseline_ms"]
    if rs is not None and base is not None:
        out.append(f"| super-5 CPU per replayed trial (`BM_Replay/super_5`) vs baseline {base:.4g} ms | at most a third ({base / 3:.4g} ms) "
                   f"| {rs / 1e6:.4g} ms ({rs / 1e6 / base:.2f} x) | {met(rs / 1e6 <= base / 3)} |")
    else:
        now = f"{rs / 1e6:.4g} ms" if rs is not None else "not run"
        out.append(f"| super-5 CPU per replayed trial (`BM_Replay/super_5`) vs baseline | at most a third | {now}; not compared (pass --super-replay-baseline-ms) | |")
    wall_s = args["campaign_wall_s"]
    if wall_s is not None:
        out.append(f"| scenarios/paper.yaml, 750 trials, --jobs 2, wall | at most 5 min | {wall_s / 60:.1f} min | {met(wall_s <= 300)} |")
    else:
        out.append("| scenarios/paper.yaml, 750 trials, --jobs 2, wall | at most 5 min | not measured (pass --campaign-wall-s) | |")
    return out


def replay_table(medians, counters, per_method):
    out = ["\n## Replay benchmarks (figures of record)\n",
           "Each replays a real 30-obstacle paper trial's recorded plan requests (bench/micro/data/replay/<method>.spotreq, "
           "recorded by `spot_record_requests`) through a fresh planner of this build. Open loop: the requests "
           "(states, clouds, boxes, active trajectory) are the recorded flight's, whatever the planner answers now. "
           "Per call: thread CPU time of plan(), median over repetitions of each call, then median and max over calls; "
           "per mode: the mode the planner was in when called (SPOT's hover calls search from scratch, as Initial does).\n",
           "| benchmark | CPU per trial | calls | per-call median | per-call max | initial (calls, median, max) | incremental | backup | hover |",
           "|---|---|---|---|---|---|---|---|---|"]

    def mode_cell(c, m):
        if f"{m}_calls" not in c:
            return "-"
        return f"{c[m + '_calls']:.0f}, {c[m + '_median_ms']:.2f} ms, {c[m + '_max_ms']:.2f} ms"

    for name, _ in REPLAYS:
        c = counters.get(name)
        if c is None or name not in medians:
            out.append(f"| `{name}` | not run | | | | | | | |")
            continue
        out.append(f"| `{name}` | {fmt_time(medians[name], 'ns')} | {c.get('calls', 0):.0f} | {c.get('median_ms', 0):.2f} ms | "
                   f"{c.get('max_ms', 0):.2f} ms | {mode_cell(c, 'initial')} | {mode_cell(c, 'incremental')} | {mode_cell(c, 'backup')} | {mode_cell(c, 'hover')} |")
    if per_method:
        out.append("\nThe same methods in the trials at 30 obstacles (wall time per call, from trials.csv):\n")
        out.append("| method | trials | median of trial medians | max | mean wall_s per trial |")
        out.append("|---|---|---|---|---|")
        for m, f in sorted(per_method.items()):
            wall = f"{f[2]:.3g} s" if f[2] is not None else "-"
            out.append(f"| {m} | {f[3]} | {f[0]:.1f} ms | {f[1]:.1f} ms | {wall} |")
    return out


def plan_ms_figures(rows):
    """Median of the per-trial plan_ms_median and max of plan_ms_max over SPOT rows at 30 obstacles."""
    med, mx = [], []
    for r in rows:
        if r.get("obstacles") != "30" or not r.get("plan_ms_median") or not r.get("method", "").startswith("spot"):
            continue
        med.append(float(r["plan_ms_median"]))
        mx.append(float(r["plan_ms_max"]))
    if not med:
        return None
    return statistics.median(med), max(mx), len(med)


def main(argv):
    trials, wall_s, paths = None, None, []
    args = {"gcopter_minco_ns": None, "super_trial_baseline_s": None, "super_replay_baseline_ms": None}
    i = 0
    while i < len(argv):
        if argv[i] == "--trials":
            trials = argv[i + 1]
            i += 2
        elif argv[i] == "--campaign-wall-s":
            wall_s = float(argv[i + 1])
            i += 2
        elif argv[i].startswith("--") and argv[i][2:].replace("-", "_") in args:
            args[argv[i][2:].replace("-", "_")] = float(argv[i + 1])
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
    medians, counters = {}, {}
    for b in benchmarks:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        medians[b.get("run_name", b["name"])] = to_ns(b["cpu_time"], b["time_unit"])
        counters[b.get("run_name", b["name"])] = {k: v for k, v in b.items() if isinstance(v, (int, float))}
    args["campaign_wall_s"] = wall_s
    trials_rows = read_trials(trials) if trials else None
    per_method = per_method_plan_ms(trials_rows) if trials_rows else {}
    print("\n".join(issue24_table(medians, counters, per_method, trials, args)))
    print("\n".join(replay_table(medians, counters, per_method)))
    print()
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
        fig = plan_ms_figures(trials_rows)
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
