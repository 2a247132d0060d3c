#!/usr/bin/env python3
"""Counts the entries of every entity path of a Rerun recording (.rrd) on the `decision`
timeline, read with Rerun's own reader (the dataframe API of the rerun-sdk Python package, the
version of the Rust crate: pip install rerun-sdk==0.36.3). Prints a JSON object
{entity path: number of decisions with data}; used by crates/experiments/tests/replay.rs.

    python3 scripts/rerun-entries.py run.rrd
"""
import json
import sys

import rerun.dataframe as rd

recording = rd.load_recording(sys.argv[1])
view = recording.view(index="decision", contents="/**")
table = view.select().read_all()
counts = {}
for name in table.column_names:
    if ":" not in name or name.startswith("decision"):
        continue
    entity = name.split(":")[0]
    n = table.column(name).drop_null().length() if hasattr(table.column(name), "drop_null") else None
    if n is None:
        n = sum(1 for v in table.column(name).to_pylist() if v is not None)
    counts[entity] = max(counts.get(entity, 0), n)
json.dump(counts, sys.stdout, sort_keys=True)
print()
