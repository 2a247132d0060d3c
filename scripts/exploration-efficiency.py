#!/usr/bin/env python3
"""Step efficiency of an exploration study, from its runs.jsonl.

Usage: scripts/exploration-efficiency.py OUT_DIR [OUT_DIR ...]

Per method: mean explored at decisions 50/100/150/200, metres moved per decision, decisions per
metre, metres moved per explored m^2 (the ideal sweep of a 2 m lidar is about 0.25 m/m^2), the
share of decisions taken by each mechanism, and the share of runs still gaining in their last 50
decisions (time-limited) against those that stalled.
"""
import json
import math
import re
import sys
from collections import defaultdict


def at(explored, t):
    return explored[min(t, len(explored) - 1)]


def main(dirs):
    for d in dirs:
        rows = defaultdict(list)
        with open(f"{d}/runs.jsonl") as f:
            for line in f:
                if line.strip():
                    r = json.loads(line)
                    rows[r["method"]].append(r)
        print(f"# {d}")
        for method, runs in rows.items():
            n = len(runs)
            marks = [50, 100, 150, 200]
            means = [100 * sum(at(r["explored"], t) for r in runs) / n for t in marks]
            path = 0.0
            steps = 0
            gained_m2 = 0.0
            mech = defaultdict(int)
            rising = 0
            for r in runs:
                tr = r["trajectory"]
                path += sum(math.dist(a, b) for a, b in zip(tr, tr[1:]))
                steps += r["steps"]
                e = r["explored"]
                gained_m2 += (e[-1] - e[0]) * r["free_area_m2"]
                for m in r["mechanisms"]:
                    mech[re.sub(r"\[.*\]", "", m)] += 1
                if len(e) > 50 and e[-1] - e[-51] > 0.01 and not r["finished"]:
                    rising += 1
            total = sum(mech.values()) or 1
            mshare = ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in sorted(mech.items()))
            print(
                f"{method}: n {n}; explored at {marks}: "
                + " / ".join(f"{m:.1f}" for m in means)
                + f"; {path / max(steps, 1):.2f} m/decision; "
                + f"{path / max(gained_m2, 1e-9):.2f} m per explored m2; "
                + f"still rising at the end (> 1 point in the last 50): {rising}; mechanisms: {mshare}"
            )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
