#!/usr/bin/env python3
"""Turn Google Benchmark JSON (with repetitions) into a Markdown table of medians.

Usage: bench_summary.py micro.json [newer.json ...] > summary.md
A benchmark present in several files is taken from the last one that has it (a partial rerun with
--benchmark_filter updates just those rows).
"""
import json
import sys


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


def main(paths):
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
    print("Regenerate with `scripts/bench` (medians of 5 repetitions). StaticNearest/B/N: backend B (0 nanoflann, 1 PCL KdTreeFLANN, 2 brute force), N points. LidarScan/analytic:0 is Bullet ray tests, :1 the closed-form backend the trials use.\n")
    print("Wall time is inflated when other work shares the machine (the committed run shared it with a campaign); CPU time is the figure to compare.\n")
    print("| benchmark | wall (median) | CPU (median) | counters |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| `{r[0]}` | {r[1]} | {r[2]} | {r[3]} |")


if __name__ == "__main__":
    main(sys.argv[1:])
