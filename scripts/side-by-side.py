#!/usr/bin/env python3
"""One markdown table of several exploration summaries side by side (from their summary.json).

Usage: scripts/side-by-side.py LABEL=OUT_DIR [LABEL=OUT_DIR ...]

Rows: every method of every directory; columns: mean explored (with its standard error), plans
not fully explored, plans with collisions / collisions, median decision time, and stuck runs
where the configuration counts them.
"""
import json
import sys


def main(args):
    print("| study | method | plans | mean explored | not fully explored | plans with collisions / collisions | median decision | stuck |")
    print("|---|---|---|---|---|---|---|---|")
    for arg in args:
        label, _, d = arg.partition("=")
        with open(f"{d}/summary.json") as f:
            s = json.load(f)
        for m in s["methods"]:
            se = m.get("std_error_explored")
            mean = m.get("mean_explored")
            explored = "-" if mean is None else f"{mean:.1f} %" + (f" ± {se:.1f}" if se is not None else "")
            ms = m.get("decision_ms_median")
            stuck = m.get("stuck")
            print(
                f"| {label} | {m['name']} | {m['maps']} | {explored} | {m['not_fully_explored']} | "
                f"{m['maps_with_collisions']} / {m['collisions']} | "
                + ("-" if ms is None else f"{ms:.0f} ms")
                + f" | {'-' if stuck is None else stuck} |"
            )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
