#!/usr/bin/env python3
"""The example plugin from an installed SpotBench through the real spotsim (test spot_plugin_example).

1. `cmake --install` the build into a fresh prefix; it holds spot/core/plugin.hpp.
2. Configure and build examples/plugin against that prefix only: no include path of its compile
   commands points into the source or the build tree.
3. `spotsim run --plugin` on a small paper campaign [straight, stop-line, stop-line-fast (a variant
   flying 1.6x its speed cap)]: the plugin's rows meet the same worlds (seeds) as `straight`; the
   straight rows equal those of a run without the plugin (wall-time columns aside); the variant's
   rows are flagged above the caps in `message`, the base's are not; meta.json names the plugin
   with its path and file hash.
4. A changed plugin file: `--resume` and `merge` refuse it (exit 2, naming plugin.file_hash) unless
   `--force-config`.
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys

ap = argparse.ArgumentParser()
for a in ("cmake", "build-dir", "source-dir", "work-dir", "spotsim", "generator", "cxx", "build-type", "cxx-flags"):
    ap.add_argument("--" + a, default="")
o = ap.parse_args()
o.spotsim, o.work_dir = os.path.abspath(o.spotsim), os.path.abspath(o.work_dir)
failures = []
WALL = {"wall_s", "plan_ms_median", "plan_ms_max"}


def sh(args, ok=(0,), **kw):
    r = subprocess.run(args, capture_output=True, text=True, **kw)
    if r.returncode not in ok:
        sys.exit("FAIL: %s -> %d\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return r


shutil.rmtree(o.work_dir, ignore_errors=True)
os.makedirs(o.work_dir)
prefix = os.path.join(o.work_dir, "prefix")
sh([o.cmake, "--install", o.build_dir, "--prefix", prefix])
if not os.path.isfile(os.path.join(prefix, "include", "spot", "core", "plugin.hpp")):
    failures.append("spot/core/plugin.hpp is not installed")

build = os.path.join(o.work_dir, "build")
configure = [o.cmake, "-S", os.path.join(o.source_dir, "examples", "plugin"), "-B", build, "-G", o.generator,
             "-DCMAKE_PREFIX_PATH=" + prefix, "-DCMAKE_CXX_COMPILER=" + o.cxx, "-DCMAKE_BUILD_TYPE=" + o.build_type,
             "-DCMAKE_CXX_FLAGS_INIT=" + o.cxx_flags, "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON"]
if os.environ.get("CMAKE_CXX_COMPILER_LAUNCHER"):
    configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=" + os.environ["CMAKE_CXX_COMPILER_LAUNCHER"])
sh(configure)
with open(os.path.join(build, "compile_commands.json")) as f:
    commands = json.load(f)
src, bld = os.path.realpath(o.source_dir), os.path.realpath(o.build_dir)
for c in commands:
    for inc in re.findall(r"(?:-I|-isystem )\s*(\S+)", c["command"]):
        p = os.path.realpath(inc)
        if (p.startswith(bld) or p.startswith(src + os.sep)) and not p.startswith(os.path.realpath(o.work_dir)):
            failures.append("include path from the tree: " + inc)
sh([o.cmake, "--build", build])
plugin = os.path.join(build, "libstop_line.so")

# A small paper campaign: the paper's scenario with the campaign's methods replaced.
with open(os.path.join(o.source_dir, "scenarios", "paper.yaml")) as f:
    paper = f.read()
methods = ('[straight, stop-line, {name: stop-line-fast, base: stop-line, label: "Stop line (too fast)", '
           'options: {speed_fraction: 1.6}}]')
text, n = re.subn(r"(?m)^  methods: \[.*\]$", "  methods: " + methods, paper)
assert n == 1, "paper.yaml's campaign.methods line not found"
scenario = os.path.join(o.work_dir, "paper-plugin.yaml")
with open(scenario, "w") as f:
    f.write(text)
common = ["--obstacles", "10", "--trials", "2", "--progress", "never", "--jobs", "2"]


def rows(folder):
    with open(os.path.join(folder, "trials.csv")) as f:
        return list(csv.DictReader(f))


def strip(r):
    return {k: v for k, v in r.items() if k not in WALL}


base_out = os.path.join(o.work_dir, "builtin")
sh([o.spotsim, "run", "--scenario", os.path.join(o.source_dir, "scenarios", "paper.yaml"), "--method", "straight",
    "--out", base_out] + common)
out = os.path.join(o.work_dir, "with-plugin")
sh([o.spotsim, "run", "--plugin", plugin, "--scenario", scenario, "--out", out] + common)
got = rows(out)
by = {}
for r in got:
    by.setdefault(r["method"], []).append(r)
worlds = lambda rs: sorted((r["obstacles"], r["trial"], r["seed"]) for r in rs)
if sorted(by) != ["stop-line", "stop-line-fast", "straight"]:
    failures.append("methods in trials.csv: %s" % sorted(by))
else:
    if worlds(by["stop-line"]) != worlds(by["straight"]) or worlds(by["stop-line-fast"]) != worlds(by["straight"]):
        failures.append("the plugin's rows meet other worlds than straight's")
    if len(by["stop-line"]) != 2:
        failures.append("expected 2 stop-line rows, got %d" % len(by["stop-line"]))
    if sorted(map(str, map(strip, by["straight"]))) != sorted(map(str, map(strip, rows(base_out)))):
        failures.append("straight's rows changed when a plugin is loaded")
    for r in by["stop-line-fast"]:
        if "above" not in r["message"] or "caps" not in r["message"]:
            failures.append("stop-line-fast over its caps is not flagged: %r" % r["message"])
    for r in by["stop-line"]:
        if "caps" in r["message"] or r["outcome"] == "error":
            failures.append("stop-line flagged or failed: %s %r" % (r["outcome"], r["message"]))
with open(os.path.join(out, "meta.json")) as f:
    meta = json.load(f)
entries = {m["name"]: m for m in meta["campaign"]["methods"]}
for name in ("stop-line", "stop-line-fast"):
    p = entries.get(name, {}).get("plugin", {})
    if p.get("path") != plugin or not re.fullmatch(r"[0-9a-f]{16}", p.get("file_hash", "")):
        failures.append("meta.json plugin of %s: %s" % (name, p))
if "plugin" in entries.get("straight", {}):
    failures.append("meta.json names a plugin for straight")

# A changed plugin file refuses --resume and merge unless --force-config.
changed = os.path.join(o.work_dir, "changed")
os.makedirs(changed)
copy = os.path.join(changed, "libstop_line.so")
shutil.copy(plugin, copy)
part_a = os.path.join(o.work_dir, "part-a")
sh([o.spotsim, "run", "--plugin", copy, "--scenario", scenario, "--method", "stop-line", "--out", part_a] + common)
with open(copy, "ab") as f:
    f.write(b"\0rebuilt")  # still loads; another file hash
resume = [o.spotsim, "run", "--plugin", copy, "--scenario", scenario, "--method", "stop-line", "--out", part_a,
          "--resume"] + common[:2] + ["--trials", "3", "--progress", "never"]
r = sh(resume, ok=(2,))
if "plugin.file_hash" not in r.stderr:
    failures.append("--resume with a changed plugin: message lacks plugin.file_hash: " + r.stderr)
if len(rows(part_a)) != 2:
    failures.append("the refused --resume changed trials.csv")
sh(resume + ["--force-config"])
if len(rows(part_a)) != 3:
    failures.append("--resume --force-config did not run the third trial")
part_b = os.path.join(o.work_dir, "part-b")
sh([o.spotsim, "run", "--plugin", copy, "--scenario", scenario, "--method", "stop-line", "--out", part_b,
    "--seed", "1"] + common[:2] + ["--trials", "3", "--progress", "never", "--shard", "1/2"])
merged = os.path.join(o.work_dir, "merged")
r = sh([o.spotsim, "merge", os.path.join(o.work_dir, "with-plugin"), part_b, "--out", merged], ok=(2,))
if "plugin.file_hash" not in r.stderr or os.path.exists(merged):
    failures.append("merge of parts with different plugin files: %s (exists: %s)" % (r.stderr, os.path.exists(merged)))

# campaign.plugins: a path relative to the scenario file, run from another folder; its rows equal
# those of the --plugin run.
elsewhere = os.path.join(o.work_dir, "elsewhere")
os.makedirs(os.path.join(elsewhere, "lib"))
shutil.copy(plugin, os.path.join(elsewhere, "lib", "libstop_line.so"))
text_file, n = re.subn(r"(?m)^  methods: \[.*\]$", "  methods: [straight, stop-line]\n  plugins: [lib/libstop_line.so]", paper)
assert n == 1
with open(os.path.join(elsewhere, "paper-file-plugin.yaml"), "w") as f:
    f.write(text_file)
file_out = os.path.join(o.work_dir, "file-plugin")
sh([o.spotsim, "run", "--scenario", "paper-file-plugin.yaml", "--out", file_out] + common, cwd=elsewhere)
want = sorted(str(strip(r)) for r in got if r["method"] in ("straight", "stop-line"))
if sorted(str(strip(r)) for r in rows(file_out)) != want:
    failures.append("campaign.plugins rows differ from the --plugin rows")

# submit: the plugin path travels to every task (local scheduler, 2 shards); the merged rows equal
# the single run's.
sub = os.path.join(o.work_dir, "submitted")
r = sh([o.spotsim, "submit", "--plugin", os.path.relpath(plugin, o.work_dir), "--scenario", scenario, "--shards", "2",
        "--scheduler", "local", "--out", sub] + common[:4], cwd=o.work_dir)
with open(os.path.join(sub, "slurm", "array.sbatch")) as f:
    if "--plugin '%s'" % os.path.realpath(plugin) not in f.read():
        failures.append("the task script lacks --plugin with the absolute path")
if sorted(str(strip(r)) for r in rows(sub)) != sorted(str(strip(r)) for r in got):
    failures.append("submitted rows differ from the single run's")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
