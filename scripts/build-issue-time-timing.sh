#!/usr/bin/env bash
# Build the `timing` binary of the code issue 15 was filed on (commit 5e46509), patched to make
# its decisions without its phase timers (so its `whole decision` row is what a run pays, as
# today's `timing` reports it) and to read the goal-search config named by the environment
# variable GS (default: its embedded paper config), and the explore config named by EX (with the
# method its timing config names). The direct comparisons of docs/DEVIATIONS.md ("Against the
# issue-time code directly") run it against today's `timing` with scripts/compare-builds.sh,
# which passes the config through GS (or EX, and a timing config it writes for
# `explore:FILE:METHOD`) to a binary without `--goal-search`.
#
# The issue-time code builds with its own release profile (four codegen units, no LTO). To build
# it with today's profile instead (one unit, fat LTO), set the profile through the environment:
#
#   CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
#     scripts/build-issue-time-timing.sh DIR
#
#   scripts/build-issue-time-timing.sh [DIR]     (default DIR: ../appraise-issue-time)
#   scripts/compare-builds.sh DIR/target/release/timing target/release/timing \
#     configs/goal_seeking/beyond.json 12 configs/goal_seeking/beyond-approx-asym.json
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$here/../appraise-issue-time}
if [ ! -d "$dir" ]; then
  git -C "$here" worktree add --detach "$dir" 5e46509
  git -C "$dir" apply "$here/scripts/issue-time-timing.patch"
fi
(cd "$dir" && cargo build --release -p appraise-experiments --bin timing)
echo "$dir/target/release/timing"
