#!/usr/bin/env bash
# Compare the decision time of two builds of the `timing` binary on one goal-search config:
# the two are run one after the other N times (40 decisions each, one thread; which goes first
# alternates), and each pair's ratio of whole-decision medians (B / A) is printed, then the
# median of the ratios; on a machine whose speed drifts, that median is what carries. For code
# changes that leave the runs the same (no config switch to put them side by side in one
# `timing` run). With a fifth argument, build B runs that config instead (an old build against a
# new build with a new config). A build without `--goal-search` (the issue-time one of
# scripts/build-issue-time-timing.sh) gets its config through the environment variable GS.
#
# A config written `explore:FILE:METHOD` times that exploration method on the config's first
# plan instead (the exploration column of `whole decision`). A build without `--explore` gets
# FILE through the environment variable EX and METHOD through a timing config written for it.
#
#   scripts/compare-builds.sh OLD/timing NEW/timing configs/goal_seeking/beyond.json 6
#   scripts/compare-builds.sh OLD/timing NEW/timing configs/goal_seeking/beyond.json 6 \
#     configs/goal_seeking/beyond-approx.json
#   scripts/compare-builds.sh OLD/timing NEW/timing \
#     "explore:configs/exploration/beyond.json:AR small informative 200 epochs" 8 \
#     "explore:configs/exploration/beyond-approx-asym.json:AR small informative 200 epochs approx asym"
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 TIMING_A TIMING_B GOAL_SEARCH_CONFIG [PAIRS] [GOAL_SEARCH_CONFIG_B]" >&2
  exit 2
fi
a=$1 b=$2 config_a=$3 pairs=${4:-6} config_b=${5:-$3}
# The file of a config argument (FILE of `explore:FILE:METHOD`).
file_of() { case $1 in explore:*) local s=${1#explore:}; echo "${s%%:*}" ;; *) echo "$1" ;; esac; }
for f in "$a" "$b" "$(file_of "$config_a")" "$(file_of "$config_b")"; do
  [ -e "$f" ] || { echo "$0: $f: no such file" >&2; exit 2; }
done
for c in "$config_a" "$config_b"; do
  case $c in explore:*:*) ;; explore:*) echo "$0: $c: expected explore:FILE:METHOD" >&2; exit 2 ;; esac
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Whether each build takes `--goal-search` and `--explore` (today's takes both, the issue-time
# one neither; asked once, not at every round).
takes_flag() { "$1" --help 2>&1 | grep -q -- "--goal-search" && echo yes || echo no; }
flag_a=$(takes_flag "$a") flag_b=$(takes_flag "$b")
median() {
  local args=(--decisions 40 --threads 1 --out "$tmp/$2") flag=flag_$2 column=3
  # The column is set here, not in the case below: the parts of a pipeline run in subshells.
  case $3 in explore:*) column=4 ;; esac
  case $3 in
    explore:*)
      local spec=${3#explore:}
      local file=${spec%%:*} method=${spec#*:}
      if [ "${!flag}" = yes ]; then
        "$1" --explore "$spec" "${args[@]}" 2>&1
      else
        printf '{"name": "compare-builds", "about": "scripts/compare-builds.sh", "decisions": 40, "seed": 2023, "goal_seeking_scenario": "C_shape", "exploration_method": %s}\n' \
          "$(printf '%s' "$method" | python3 -c 'import json, sys; print(json.dumps(sys.stdin.read()))')" \
          > "$tmp/timing-$2.json"
        EX=$file "$1" --config "$tmp/timing-$2.json" "${args[@]}" 2>&1
      fi
      ;;
    *)
      if [ "${!flag}" = yes ]; then
        "$1" --goal-search "$3" "${args[@]}" 2>&1
      else
        GS=$3 "$1" "${args[@]}" 2>&1
      fi
      ;;
  esac | awk -F'|' -v c="$column" '$2 == " whole decision " {print $c; exit}' | awk '{print $1}'
}
echo "A_ms B_ms B/A"
for i in $(seq "$pairs"); do
  if [ $((i % 2)) -eq 1 ]; then
    ma=$(median "$a" a "$config_a")
    mb=$(median "$b" b "$config_b")
  else
    mb=$(median "$b" b "$config_b")
    ma=$(median "$a" a "$config_a")
  fi
  echo "$ma $mb $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.3f", y / x}')" | tee -a "$tmp/ratios"
done
sort -n -k3 "$tmp/ratios" | awk '{r[NR] = $3} END {m = (NR % 2) ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2; printf "median of %d ratios: %.3f\n", NR, m}'
