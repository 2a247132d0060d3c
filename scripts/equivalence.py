#!/usr/bin/env python3
"""Compare the behaviour of two goal-search configs from their runs.jsonl files (the same
scenarios and seed, e.g. `goal-search --config A.json --runs 500` and the same for B): per
scenario the success rate, the mean distance of the runs that reached the goal with its standard
error, and the difference of the two means with the standard error of a difference of two
independent means (the runs of two configs part after a few decisions, so they are compared as
independent samples), and a two-sample Kolmogorov-Smirnov test of the two sets of distances
(the largest gap D between their empirical distribution functions, with its asymptotic p-value).
With --first N, the same over each config's first N runs as well, which is how a 100-run study
reads the same runs.

With --blocks N, the test of issue 15 applied block by block: each config's runs are cut into
consecutive blocks of N runs (in run order; the first block is what `--runs N` gives), A's first
block is the reference, and every other block of A and every block of B is tested against it:
every run reached the goal and the block's mean distance is within one standard error of the
reference block's mean, read two ways: the reference's standard error (strict) and that of the
difference of the two means (the block's and the reference's, in quadrature). A's own further
blocks are the same method on other runs, so the share of them that pass is what the test gives
a method whose runs differ but whose behaviour does not.

Usage: scripts/equivalence.py A/runs.jsonl B/runs.jsonl [--first N] [--blocks N]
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


def distances(runs):
    return [r["distance"] for r in runs if r["reached"]]


def stats(runs):
    d = distances(runs)
    if len(d) < 2:
        return len(runs), len(d), float("nan"), float("nan")
    mean = sum(d) / len(d)
    var = sum((x - mean) ** 2 for x in d) / (len(d) - 1)
    return len(runs), len(d), mean, math.sqrt(var / len(d))


def ks_test(x, y):
    """Two-sample Kolmogorov-Smirnov statistic D of two samples, and its asymptotic p-value
    (Kolmogorov's series at (sqrt(n_e) + 0.12 + 0.11 / sqrt(n_e)) D, n_e = n m / (n + m))."""
    x, y = sorted(x), sorted(y)
    n, m = len(x), len(y)
    i = j = 0
    d = 0.0
    while i < n and j < m:
        v = min(x[i], y[j])
        while i < n and x[i] == v:
            i += 1
        while j < m and y[j] == v:
            j += 1
        d = max(d, abs(i / n - j / m))
    ne = n * m / (n + m)
    lam = (math.sqrt(ne) + 0.12 + 0.11 / math.sqrt(ne)) * d
    if lam < 0.2:
        return d, 1.0
    p = 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 101))
    return d, min(max(p, 0.0), 1.0)


def ratio(x, y):
    return f"{x / y:.2f}" if y > 0 else "-"


def table(a, b, first):
    print("| scenario | runs | A success, mean ± SE (m) | B success, mean ± SE (m) "
          "| B − A ± SE (m) | in SE of the difference | in A's SE | KS D, p |")
    print("|---|---|---|---|---|---|---|---|")
    for name in sorted(a.keys() & b.keys()):
        ra, rb = a[name], b[name]
        if first is not None:
            ra, rb = ra[:first], rb[:first]
        na, ka, ma, sa = stats(ra)
        nb, kb, mb, sb = stats(rb)
        diff, se = mb - ma, math.hypot(sa, sb)
        ks = "%.3f, %.2f" % ks_test(distances(ra), distances(rb)) if ka and kb else "-"
        print(f"| {name} | {na} / {nb} | {100 * ka / na:.0f} %, {ma:.2f} ± {sa:.2f} "
              f"| {100 * kb / nb:.0f} %, {mb:.2f} ± {sb:.2f} | {diff:+.2f} ± {se:.2f} "
              f"| {ratio(abs(diff), se)} | {ratio(abs(diff), sa)} | {ks} |")


def blocks(a, b, size):
    print(f"Blocks of {size} runs against A's first block. A block passes when every run reached "
          "the goal and |mean - reference| is at most one standard error: the reference's "
          "(strict) or that of the difference of the two means (difference):")
    print()
    print("| scenario | reference mean ± SE (m) | A's further blocks: mean (|diff| / reference SE, "
          "/ difference SE) | B's blocks: the same | A passes, strict / difference "
          "| B passes, strict / difference |")
    print("|---|---|---|---|---|---|")
    totals = {}
    for name in sorted(a.keys() & b.keys()):
        cut = [[runs[i:i + size] for i in range(0, len(runs) - size + 1, size)]
               for runs in (a[name], b[name])]
        if not cut[0]:
            sys.exit(f"{name}: A has fewer than {size} runs")
        _, _, ref, ref_se = stats(cut[0][0])
        if not ref_se > 0:
            sys.exit(f"{name}: the reference block's standard error is {ref_se} "
                     "(fewer than 2 runs reached the goal, or all distances equal): no test")
        cells, passes = [], []
        for who, own in (("A", cut[0][1:]), ("B", cut[1])):
            text, strict, diff = [], 0, 0
            for block in own:
                runs, reached, mean, se = stats(block)
                d_ref = abs(mean - ref) / ref_se
                d_diff = abs(mean - ref) / math.hypot(ref_se, se)
                all_reached = reached == runs
                strict += all_reached and d_ref <= 1
                diff += all_reached and d_diff <= 1
                text.append(f"{mean:.2f} ({d_ref:.2f}, {d_diff:.2f}"
                            f"{'' if all_reached else ', not all reached'})")
            cells.append(", ".join(text) or "-")
            passes.append(f"{strict} / {diff} of {len(own)}")
            t = totals.setdefault(who, [0, 0, 0])
            t[0] += strict
            t[1] += diff
            t[2] += len(own)
        print(f"| {name} | {ref:.2f} ± {ref_se:.2f} | {cells[0]} | {cells[1]} "
              f"| {passes[0]} | {passes[1]} |")
    print()
    for who, (strict, diff, n) in totals.items():
        print(f"{who}: {strict} of {n} blocks pass strictly, {diff} of {n} by the difference's SE.")


def number_flag(args, flag):
    if flag not in args:
        return None
    i = args.index(flag)
    try:
        n = int(args[i + 1])
    except (IndexError, ValueError):
        sys.exit(f"{flag}: expected a number of runs")
    if n < 2:
        sys.exit(f"{flag}: at least 2 runs")
    del args[i:i + 2]
    return n


def main():
    args = sys.argv[1:]
    first = number_flag(args, "--first")
    size = number_flag(args, "--blocks")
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
    if size is not None:
        print()
        blocks(a, b, size)


if __name__ == "__main__":
    main()
