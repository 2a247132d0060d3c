#!/usr/bin/env python3
"""Step efficiency of an exploration study, from its runs.jsonl.

Usage: scripts/exploration-efficiency.py OUT_DIR [OUT_DIR ...]

Per method: mean explored at decisions 50/100/150/200, metres moved per decision, decisions per
metre, metres moved per explored m^2 (the ideal sweep of a 2 m lidar is about 0.25 m/m^2), the
share of decisions taken by each mechanism, and the share of runs still gaining in their last 50
decisions (time-limited) against those that stalled.

Then the metres curve: the mean explored fraction after 20, 40, 60, 80, 100 and 120 m driven (a
run that stopped before is counted at its final fraction), the mean metres per plan, explored m^2
(gained after the first scan) per metre driven, and the decisions that uncovered nothing (wasted),
by mechanism.
"""
import json
import math
import re
import sys
from collections import defaultdict


def at(explored, t):
    return explored[min(t, len(explored) - 1)]


METRES = [20, 40, 60, 80, 100, 120]


def at_metres(run, metres):
    """Explored fraction once `metres` have been driven (the final one if the run stopped)."""
    tr, e = run["trajectory"], run["explored"]
    cum = 0.0
    for i, (a, b) in enumerate(zip(tr, tr[1:])):
        cum += math.dist(a, b)
        if cum >= metres:
            return e[min(i + 1, len(e) - 1)]
    return e[-1]


def metres_curve(runs):
    n = len(runs)
    curve = [100 * sum(at_metres(r, m) for r in runs) / n for m in METRES]
    path = sum(sum(math.dist(a, b) for a, b in zip(r["trajectory"], r["trajectory"][1:])) for r in runs)
    gained = sum((r["explored"][-1] - r["explored"][0]) * r["free_area_m2"] for r in runs)
    wasted = defaultdict(int)
    for r in runs:
        e = r["explored"]
        for k, m in enumerate(r["mechanisms"]):
            if k + 1 < len(e) and e[k + 1] <= e[k]:
                wasted[re.sub(r"\[.*\]", "", m)] += 1
    steps = sum(r["steps"] for r in runs) or 1
    return curve, path / n, gained / max(path, 1e-9), wasted, steps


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
        print()
        print("| method | plans | " + " | ".join(f"{m} m" for m in METRES)
              + " | final | m per plan | explored m2 per m | wasted decisions |")
        print("|---|---|" + "---|" * (len(METRES) + 4))
        for method, runs in rows.items():
            curve, per_plan, m2_per_m, wasted, steps = metres_curve(runs)
            final = 100 * sum(r["explored"][-1] for r in runs) / len(runs)
            w = sum(wasted.values())
            wtext = f"{w} of {steps} ({100 * w / steps:.0f} %)" + (
                ": " + ", ".join(f"{k} {v}" for k, v in sorted(wasted.items())) if w else "")
            print(f"| {method} | {len(runs)} | " + " | ".join(f"{c:.1f} %" for c in curve)
                  + f" | {final:.1f} % | {per_plan:.0f} | {m2_per_m:.2f} | {wtext} |")
        print()


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
