#!/usr/bin/env python3
"""Adding a method touches its own folder plus one registration line: no method name may be written
as a string literal in bench/ or scripts/ outside the registry. The names come from the registry
itself (`spotsim methods --format json`); allowed: tests/ and corpus/ folders (tests may name
methods), bench/micro (microbenchmarks of the planners themselves), bench/process (the `process`
method's own folder). Prints every offending
FILE:LINE and exits 1 when there is one.

usage: check_method_names.py SPOTSIM SOURCE_DIR"""
import json
import os
import re
import subprocess
import sys

# bench/process/ is the folder of the `process` method (the base of every process planner).
ALLOWED_PARTS = ("/tests/", "/corpus/", "/bench/micro/", "/bench/process/")
# Known exceptions, each with its reason (to be removed, not extended).
ALLOWED_FILES = {
    # scripts/bench's profile summary reads SPOT's own plan_ms rows (a profile of that planner).
    "scripts/bench_summary.py",
}
SUFFIXES = (".cpp", ".hpp", ".h", ".py", ".cmake", ".txt", ".sh")


def offenders(names, root):
    pattern = re.compile(r"""["'](%s)["']""" % "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True)))
    out = []
    for top in ("bench", "scripts"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                path = os.path.join(d, f)
                rel = "/" + os.path.relpath(path, root)
                if any(p in rel for p in ALLOWED_PARTS) or rel[1:] in ALLOWED_FILES:
                    continue
                if top == "bench" and not f.endswith(SUFFIXES):
                    continue
                try:
                    text = open(path, encoding="utf-8").read()
                except (UnicodeDecodeError, OSError):
                    continue
                for i, line in enumerate(text.splitlines(), 1):
                    m = pattern.search(line)
                    if m:
                        out.append(f"{rel[1:]}:{i}: method name '{m.group(1)}' outside its folder: {line.strip()}")
    return out


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    methods = json.loads(subprocess.run([argv[1], "methods", "--format", "json"], capture_output=True, text=True,
                                        check=True).stdout)
    names = [m["name"] for m in methods]
    if len(names) < 6:
        print(f"check_method_names: only {len(names)} methods registered", file=sys.stderr)
        return 1
    bad = offenders(names, argv[2])
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
