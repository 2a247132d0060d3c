#!/usr/bin/env python3
"""Counts the entries (rows) of every entity path of a Rerun recording (.rrd), read with Rerun's
own reader: `rerun rrd print` of the rerun-sdk package, the version of the Rust crate
(`pip install rerun-sdk==0.36.3`). Prints a JSON object {entity path: rows}; used by
crates/experiments/tests/replay.rs (one row a decision on every per-decision path).

    python3 scripts/rerun-entries.py run.rrd
"""
import json
import re
import subprocess
import sys

out = subprocess.run(
    ["rerun", "rrd", "print", sys.argv[1]], capture_output=True, text=True, check=True
).stdout
counts = {}
for m in re.finditer(r"with (\d+) rows \([^)]*\) - (\S+) - data columns", out):
    counts[m.group(2)] = counts.get(m.group(2), 0) + int(m.group(1))
if not counts:
    sys.exit(f"{sys.argv[1]}: no chunk found in `rerun rrd print` output")
json.dump(counts, sys.stdout, sort_keys=True)
print()
