#!/usr/bin/env python3
"""Rewrite shipped configuration files as `extends` + `set` of the nearest other file.

Reads the effective settings of every file from target/effective-configs/ (written by
`cargo test -p appraise-experiments --test effective_configs -- --ignored
write_the_effective_settings_of_every_config`), picks for each file the base (another shipped
file of the same study, earlier in an order from the paper's config outward) whose effective
settings differ from it in the fewest characters, and writes the file as that base plus the
differing fields, when that is shorter than the file is. The embedded defaults (each study's
paper.json) stay whole. Afterwards, `cargo test -p appraise-experiments --test effective_configs`
checks that every file still has its pinned effective settings.

usage: scripts/rewrite-configs-as-extends.py [--dry-run] [FILE.json ...]
"""
import json
import os
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
DUMP = os.path.join(ROOT, "target", "effective-configs")
KEEP_WHOLE = {"configs/goal_seeking/paper.json", "configs/exploration/paper.json"}
# The base each file is documented as (its `about`, README, DEVIATIONS.md): used when the file
# can be written as it; otherwise the base with the smallest difference.
INTENDED = {
    "goal_seeking/beyond.json": "paper.json",
    "goal_seeking/fast.json": "beyond.json",
    "goal_seeking/beyond-approx.json": "beyond.json",
    "goal_seeking/beyond-approx-asym.json": "beyond-approx.json",
    "goal_seeking/beyond-approx-asym-short-reach.json": "beyond-approx-asym.json",
    "goal_seeking/paper-approx.json": "paper.json",
    "goal_seeking/paper-approx-asym.json": "paper-approx.json",
    "goal_seeking/paper-lazy.json": "paper.json",
    "goal_seeking/informative.json": "paper.json",
    "goal_seeking/geodesic.json": "beyond.json",
    "goal_seeking/new-traps.json": "geodesic.json",
    "goal_seeking/geodesic-walls.json": "geodesic.json",
    "goal_seeking/freespace.json": "paper.json",
    "goal_seeking/freespace-0.5.json": "freespace.json",
    "goal_seeking/reference.json": "paper.json",
    "goal_seeking/smoke.json": "paper.json",
    "goal_seeking/comb.json": "paper.json",
    "exploration/best.json": "paper.json",
    "exploration/best-approx-asym.json": "best.json",
    "exploration/efficient.json": "best.json",
    "exploration/fast.json": "paper.json",
    "exploration/beyond-approx-asym.json": "fast.json",
    "exploration/beyond-approx-asym-160.json": "beyond-approx-asym.json",
    "exploration/beyond-approx-asym-short-reach.json": "beyond-approx-asym-160.json",
    "exploration/reference.json": "paper.json",
    "exploration/smoke.json": "paper.json",
}


def diff(b, c, at, out):
    """Append (path, value) pairs turning b into c; False when a field cannot be set."""
    if isinstance(b, dict) and isinstance(c, dict):
        if any(k not in c for k in b):
            if at:
                out.append((at, c))
                return True
            return False
        for k, v in c.items():
            p = f"{at}.{k}" if at else k
            if k in b:
                if not diff(b[k], v, p, out):
                    return False
            else:
                out.append((p, v))
        return True
    if isinstance(b, list) and isinstance(c, list) and len(b) == len(c):
        for i, (x, y) in enumerate(zip(b, c)):
            if not diff(x, y, f"{at}.{i}", out):
                return False
        return True
    if b != c:
        out.append((at, c))
    return True


def cost(sets):
    return sum(len(k) + len(json.dumps(v)) for k, v in sets)


def fmt_value(v, indent):
    one = json.dumps(v, ensure_ascii=False)
    if len(one) + indent <= 100 or not isinstance(v, (dict, list)):
        return one
    text = json.dumps(v, indent=2, ensure_ascii=False)
    return text.replace("\n", "\n" + " " * indent)


def render(base, sets):
    lines = ["{", f'  "extends": {json.dumps(base)},', '  "set": {']
    for i, (k, v) in enumerate(sets):
        sep = "," if i + 1 < len(sets) else ""
        lines.append(f"    {json.dumps(k)}: {fmt_value(v, 4)}{sep}")
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def main():
    args = [a for a in sys.argv[1:] if a != "--dry-run"]
    dry = "--dry-run" in sys.argv
    eff = {}
    for d, _, files in os.walk(DUMP):
        for f in files:
            p = os.path.relpath(os.path.join(d, f), DUMP)
            with open(os.path.join(d, f)) as fh:
                eff[p] = json.load(fh)
    studies = {}
    for p in eff:
        study = p.split("/")[1]
        studies.setdefault(study, []).append(p)
    plan = {}
    for study, files in studies.items():
        paper = f"configs/{study}/paper.json"
        order = sorted(files, key=lambda p: (p != paper, cost_or_inf(eff[paper], eff[p]), p))
        placed = []
        for p in order:
            if p in KEEP_WHOLE or p == paper:
                placed.append(p)
                continue
            best = None
            key = p.split("/", 1)[1]
            want = INTENDED.get(key)
            if want is None and "/variants/" in p:
                want = "../paper.json"
            if want is not None:
                b = os.path.normpath(os.path.join(os.path.dirname(p), want))
                sets = []
                if b in eff and diff(eff[b], eff[p], "", sets):
                    plan[p] = (cost(sets), b, sets)
                    placed.append(p)
                    continue
            for b in placed:
                sets = []
                if not diff(eff[b], eff[p], "", sets):
                    continue
                c = cost(sets)
                if best is None or c < best[0]:
                    best = (c, b, sets)
            placed.append(p)
            if best is not None:
                plan[p] = best
    for p, (c, b, sets) in sorted(plan.items()):
        if args and p not in args:
            continue
        path = os.path.join(ROOT, p)
        rel = os.path.relpath(os.path.join(ROOT, b), os.path.dirname(path))
        text = render(rel, sets)
        with open(path) as fh:
            old = fh.read()
        if old.lstrip().startswith("{") and '"extends"' in old[:200]:
            print(f"{p}: already extends; skipped")
            continue
        if len(text) >= len(old):
            print(f"{p}: {len(old)} bytes, as extends of {rel} {len(text)}: kept whole")
            continue
        print(f"{p}: extends {rel}, {len(sets)} fields, {old.count(chr(10))} -> {text.count(chr(10))} lines")
        if not dry:
            with open(path, "w") as fh:
                fh.write(text)


def cost_or_inf(b, c):
    sets = []
    return cost(sets) if diff(b, c, "", sets) else float("inf")


if __name__ == "__main__":
    main()
