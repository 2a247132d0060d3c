#!/usr/bin/env python3
"""Compare two goal-search runs.jsonl files run for run (scenario, run, seed): reached, steps,
distance and the whole trajectory must be identical. Exit status 1 on any difference.

Usage: scripts/compare-runs.py BEFORE/runs.jsonl AFTER/runs.jsonl
"""
import json
import sys


def load(path):
    runs = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            try:
                r = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{n}: not JSON: {e}")
            runs[(r["scenario"], r["run"], r["seed"])] = r
    return runs


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    before, after = load(sys.argv[1]), load(sys.argv[2])
    bad = 0
    if before.keys() != after.keys():
        print(f"different runs: only before {sorted(before.keys() - after.keys())}, "
              f"only after {sorted(after.keys() - before.keys())}")
        bad += 1
    for key in sorted(before.keys() & after.keys()):
        b, a = before[key], after[key]
        for field in ("reached", "steps", "distance", "collisions", "trajectory"):
            if b.get(field) != a.get(field):
                print(f"{key}: {field} differs: {str(b.get(field))[:80]} vs {str(a.get(field))[:80]}")
                bad += 1
    same = len(before.keys() & after.keys())
    reached = sum(1 for r in after.values() if r["reached"])
    print(f"{same} runs compared, {reached} reached the goal; {bad} differences")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
