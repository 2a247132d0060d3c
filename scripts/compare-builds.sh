#!/usr/bin/env bash
# Compare the decision time of two builds of the `timing` binary on one goal-search config:
# the two are run one after the other N times (40 decisions each, one thread), and each pair's
# ratio of whole-decision medians (B / A) is printed; on a machine whose speed drifts, the median
# of the pairs is what carries. For code changes that leave the runs the same (no config switch
# to put them side by side in one `timing` run). With a fifth argument, build B runs that config
# instead (an old build against a new build with a new config).
#
#   scripts/compare-builds.sh OLD/timing NEW/timing configs/goal_seeking/beyond.json 6
#   scripts/compare-builds.sh OLD/timing NEW/timing configs/goal_seeking/beyond.json 6 \
#     configs/goal_seeking/beyond-approx.json
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 TIMING_A TIMING_B GOAL_SEARCH_CONFIG [PAIRS] [GOAL_SEARCH_CONFIG_B]" >&2
  exit 2
fi
a=$1 b=$2 config_a=$3 pairs=${4:-6} config_b=${5:-$3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
median() {
  "$1" --goal-search "$3" --decisions 40 --threads 1 --out "$tmp/$2" 2>&1 |
    awk -F'|' '$2 == " whole decision " {print $3; exit}' | awk '{print $1}'
}
echo "A_ms B_ms B/A"
for _ in $(seq "$pairs"); do
  ma=$(median "$a" a "$config_a")
  mb=$(median "$b" b "$config_b")
  echo "$ma $mb $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.3f", y / x}')"
done
