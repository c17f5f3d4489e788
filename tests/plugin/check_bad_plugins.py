#!/usr/bin/env python3
"""Defective plugins through the real spotsim (test spot_plugin_bad_plugins).

Refused plugins (missing file, not a shared library, missing entry point, ABI version mismatch, a
method name of a built-in, an invalid option table): exit 2, a message naming the defect, and no
output folder. Faulty planners (throw, NaN, segfault, hang): one `error` row per trial and the
campaign goes on (the built-in `straight` of the same run still flies); one climbing out of the
arena's x-y box is `out_of_bounds`.

Usage: check_bad_plugins.py SPOTSIM PLUGIN_DIR SOURCE_DIR WORK_DIR
"""
import csv
import os
import shutil
import subprocess
import sys

spotsim, plugin_dir, source_dir, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
smoke = os.path.join(source_dir, "scenarios", "smoke.yaml")
failures = []


def plugin(name):
    return os.path.join(plugin_dir, "libspot_test_plugin_%s.so" % name)


def run(args):
    return subprocess.run([spotsim] + args, capture_output=True, text=True, timeout=120)


not_a_library = os.path.join(work, "not_a_library.so")
with open(not_a_library, "w") as f:
    f.write("this is text, not ELF\n")
refused = [
    ("missing file", os.path.join(work, "absent.so"), "no such file"),
    ("not a shared library", not_a_library, "not a shared library"),
    ("missing entry point", plugin("no_entry"), "missing entry point spotbench_register"),
    ("ABI mismatch", plugin("abi_mismatch"), "ABI version"),
    ("name clash", plugin("clash"), "'straight' is already registered"),
    ("invalid option table", plugin("bad_options"), "gain"),
]
for what, path, needle in refused:
    for cmd in (["run", "--scenario", smoke, "--trials", "1", "--progress", "never"], ["methods"]):
        out = os.path.join(work, "out-" + what.replace(" ", "_"))
        args = cmd + ["--plugin", path] + (["--out", out] if cmd[0] == "run" else [])
        r = run(args)
        if r.returncode != 2:
            failures.append("%s (%s): exit %d, expected 2; stderr: %s" % (what, cmd[0], r.returncode, r.stderr))
        if needle not in r.stderr or "--plugin" not in r.stderr:
            failures.append("%s (%s): message lacks %r: %s" % (what, cmd[0], needle, r.stderr))
        if os.path.exists(out):
            failures.append("%s: %s was written" % (what, out))
        if cmd[0] == "methods" and r.stdout:
            failures.append("%s: methods printed a listing: %s" % (what, r.stdout[:200]))

# A refused plugin of campaign.plugins is reported at its place in the file (FILE:LINE:COL).
bad_file = os.path.join(work, "bad-plugin.yaml")
with open(smoke) as f:
    text = f.read()
with open(bad_file, "w") as f:
    f.write(text.replace("  methods: [straight]", "  methods: [straight]\n  plugins: [absent.so]"))
line = next(i for i, l in enumerate(open(bad_file).read().split("\n"), 1) if "plugins:" in l)
col = open(bad_file).read().split("\n")[line - 1].index("absent.so") + 1
out = os.path.join(work, "out-file")
r = run(["run", "--scenario", bad_file, "--out", out, "--progress", "never"])
want = "%s:%d:%d: error: campaign.plugins[0]: plugin %s: no such file" % (bad_file, line, col, os.path.join(work, "absent.so"))
if r.returncode != 2 or want not in r.stderr or os.path.exists(out):
    failures.append("campaign.plugins refusal: exit %d, want %r in %r" % (r.returncode, want, r.stderr))

# Faulty planners: error rows, the campaign goes on. A short watchdog for the hang.
out = os.path.join(work, "faulty")
faulty = ["fault-throw", "fault-nan", "fault-segv", "fault-hang"]
r = run(["run", "--plugin", plugin("fault"), "--scenario", smoke, "--method", ",".join(faulty + ["straight"]),
         "--obstacles", "5", "--trials", "2", "--watchdog-s", "2", "--jobs", "2", "--progress", "never", "--out", out])
if r.returncode != 0:
    failures.append("faulty run: exit %d: %s" % (r.returncode, r.stderr))
else:
    with open(os.path.join(out, "trials.csv")) as f:
        rows = list(csv.DictReader(f))
    by = {}
    for row in rows:
        by.setdefault(row["method"], []).append(row)
    for m in faulty:
        got = by.get(m, [])
        if len(got) != 2 or any(x["outcome"] != "error" for x in got):
            failures.append("%s: expected 2 error rows, got %s" % (m, [(x["outcome"], x["message"]) for x in got]))
    if [x["outcome"] for x in by.get("straight", [])] == [] or any(x["outcome"] == "error" for x in by["straight"]):
        failures.append("straight did not fly beside the faulty plugin: %s" % by.get("straight"))
    msgs = {m: " ".join(x["message"] for x in by.get(m, [])) for m in faulty}
    for m, needle in (("fault-throw", "thrown on purpose"), ("fault-nan", "non-finite"), ("fault-segv", "signal"), ("fault-hang", "watchdog")):
        if needle not in msgs[m].lower():
            failures.append("%s: message lacks %r: %s" % (m, needle, msgs[m]))

# The arena holds for a plugin too: flying out of its x-y box is out_of_bounds (no obstacles).
out = os.path.join(work, "escape")
r = run(["run", "--plugin", plugin("fault"), "--scenario", smoke, "--method", "fault-escape", "--obstacles", "0",
         "--trials", "2", "--progress", "never", "--out", out])
with open(os.path.join(out, "trials.csv")) if r.returncode == 0 else open(os.devnull) as f:
    escape = [x["outcome"] for x in csv.DictReader(f)]
if r.returncode != 0 or escape != ["out_of_bounds"] * 2:
    failures.append("fault-escape: exit %d, expected 2 out_of_bounds rows, got %s" % (r.returncode, escape))

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
