#!/usr/bin/env python3
"""Compare the behaviour of two goal-search configs from their runs.jsonl files (the same
scenarios and seed, e.g. `goal-search --config A.json --runs 500` and the same for B): per
scenario the success rate, the mean distance of the runs that reached the goal with its standard
error, and the difference of the two means with the standard error of a difference of two
independent means (the runs of two configs part after a few decisions, so they are compared as
independent samples). With --first N, the same over each config's first N runs as well, which is
how a 100-run study reads the same runs.

Usage: scripts/equivalence.py A/runs.jsonl B/runs.jsonl [--first N]
"""
import json
import math
import sys


def load(path):
    by_scenario = {}
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"{path}: cannot read: {e.strerror}")
    with f:
        for n, line in enumerate(f, 1):
            try:
                r = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{n}: not JSON: {e}")
            if not isinstance(r, dict):
                sys.exit(f"{path}:{n}: not a run (a JSON object)")
            for field in ("scenario", "run", "reached", "distance"):
                if field not in r:
                    sys.exit(f"{path}:{n}: no field `{field}`")
            by_scenario.setdefault(r["scenario"], []).append(r)
    for runs in by_scenario.values():
        runs.sort(key=lambda r: r["run"])
    return by_scenario


def stats(runs):
    d = [r["distance"] for r in runs if r["reached"]]
    if len(d) < 2:
        return len(runs), len(d), float("nan"), float("nan")
    mean = sum(d) / len(d)
    var = sum((x - mean) ** 2 for x in d) / (len(d) - 1)
    return len(runs), len(d), mean, math.sqrt(var / len(d))


def ratio(x, y):
    return f"{x / y:.2f}" if y > 0 else "-"


def table(a, b, first):
    print("| scenario | runs | A success, mean ± SE (m) | B success, mean ± SE (m) "
          "| B − A ± SE (m) | in SE of the difference | in A's SE |")
    print("|---|---|---|---|---|---|---|")
    for name in sorted(a.keys() & b.keys()):
        ra, rb = a[name], b[name]
        if first is not None:
            ra, rb = ra[:first], rb[:first]
        na, ka, ma, sa = stats(ra)
        nb, kb, mb, sb = stats(rb)
        diff, se = mb - ma, math.hypot(sa, sb)
        print(f"| {name} | {na} / {nb} | {100 * ka / na:.0f} %, {ma:.2f} ± {sa:.2f} "
              f"| {100 * kb / nb:.0f} %, {mb:.2f} ± {sb:.2f} | {diff:+.2f} ± {se:.2f} "
              f"| {ratio(abs(diff), se)} | {ratio(abs(diff), sa)} |")


def main():
    args = sys.argv[1:]
    first = None
    if "--first" in args:
        i = args.index("--first")
        try:
            first = int(args[i + 1])
        except (IndexError, ValueError):
            sys.exit("--first: expected a number of runs")
        if first < 2:
            sys.exit("--first: at least 2 runs")
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    a, b = load(args[0]), load(args[1])
    if not a.keys() & b.keys():
        sys.exit("no scenario in common")
    table(a, b, None)
    if first is not None:
        print()
        print(f"First {first} runs of each:")
        print()
        table(a, b, first)


if __name__ == "__main__":
    main()
