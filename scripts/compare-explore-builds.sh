#!/usr/bin/env bash
# Compare the decision time of two `explore` builds over whole runs: one exploration method
# each, on the first N plans of each config, one thread, the two builds alternating plan by plan
# (which goes first alternates too), so that a drift of the machine's speed reaches both alike.
# Prints, from each run's `decision_ms`, the median over all decisions of each side, their ratio
# (B / A), and the median of the per-plan ratios. The runs of the two sides differ where their
# configs or code change the draws, so each side's decisions are its own episodes' situations;
# the medians are over thousands of decisions.
#
# A build of the code issue 15 was filed on reads today's configs (the issue-time `explore`:
# `git worktree add --detach DIR 5e46509 && (cd DIR && cargo build --release --bin explore)`).
#
#   scripts/compare-explore-builds.sh OLD/explore target/release/explore \
#     "configs/exploration/beyond.json:AR informative 200 epochs" \
#     "configs/exploration/beyond-approx-asym-short-reach.json:AR informative 200 epochs short reach" 16
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 EXPLORE_A EXPLORE_B CONFIG_A:METHOD CONFIG_B:METHOD [PLANS]" >&2
  exit 2
fi
a=$1 b=$2 spec_a=$3 spec_b=$4 plans=${5:-16}
case $plans in '' | *[!0-9]* | 0) echo "$0: PLANS must be a whole number above 0: $plans" >&2; exit 2 ;; esac
for f in "$a" "$b" "${spec_a%%:*}" "${spec_b%%:*}"; do
  [ -e "$f" ] || { echo "$0: $f: no such file" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A config of the one method (FILE:METHOD), written to $tmp/NAME.json.
one_method() {
  python3 - "$1" "$tmp/$2.json" <<'EOF'
import json, sys
spec, out = sys.argv[1], sys.argv[2]
path, _, method = spec.partition(":")
cfg = json.load(open(path))
kept = [m for m in cfg["methods"] if m["name"] == method]
if not kept:
    sys.exit(f"{path}: no method named {method!r} (methods: {[m['name'] for m in cfg['methods']]})")
cfg["methods"] = kept
json.dump(cfg, open(out, "w"))
EOF
}
one_method "$spec_a" a
one_method "$spec_b" b
run() { "$1" --config "$tmp/$2.json" --count "$plans" --shard "$3/$plans" --threads 1 \
  --out "$tmp/$2-$3" --quiet > "$tmp/$2-$3.log" 2>&1 || { cat "$tmp/$2-$3.log" >&2; exit 1; }; }
for i in $(seq "$plans"); do
  if [ $((i % 2)) -eq 1 ]; then run "$a" a "$i"; run "$b" b "$i"; else run "$b" b "$i"; run "$a" a "$i"; fi
done
python3 - "$tmp" "$plans" <<'EOF'
import json, statistics, sys
tmp, plans = sys.argv[1], int(sys.argv[2])
side = {"a": [], "b": []}
ratios = []
for i in range(1, plans + 1):
    per = {}
    for s in side:
        ms = [x for line in open(f"{tmp}/{s}-{i}/runs.jsonl") for x in json.loads(line)["decision_ms"]]
        side[s].extend(ms)
        per[s] = statistics.median(ms)
    ratios.append(per["b"] / per["a"])
ma, mb = statistics.median(side["a"]), statistics.median(side["b"])
print(f"A: median {ma:.3f} ms over {len(side['a'])} decisions")
print(f"B: median {mb:.3f} ms over {len(side['b'])} decisions")
print(f"B/A of the medians: {mb / ma:.3f}; median of the {plans} per-plan ratios: {statistics.median(ratios):.3f}")
EOF
