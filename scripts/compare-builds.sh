#!/usr/bin/env bash
# Compare the decision time of two builds of the `timing` binary on one goal-search config:
# the two are run one after the other N times (40 decisions each, one thread), and each pair's
# ratio of whole-decision medians (B / A) is printed; on a machine whose speed drifts, the median
# of the pairs is what carries. For code changes that leave the runs the same (no config switch
# to put them side by side in one `timing` run).
#
#   scripts/compare-builds.sh OLD/timing NEW/timing configs/goal_seeking/beyond.json 6
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 TIMING_A TIMING_B GOAL_SEARCH_CONFIG [PAIRS]" >&2
  exit 2
fi
a=$1 b=$2 config=$3 pairs=${4:-6}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
median() {
  "$1" --goal-search "$config" --decisions 40 --threads 1 --out "$tmp/$2" 2>&1 |
    awk -F'|' '$2 == " whole decision " {print $3; exit}' | awk '{print $1}'
}
echo "A_ms B_ms B/A"
for _ in $(seq "$pairs"); do
  ma=$(median "$a" a)
  mb=$(median "$b" b)
  echo "$ma $mb $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.3f", y / x}')"
done
