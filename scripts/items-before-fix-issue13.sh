#!/usr/bin/env bash
# Issue 13: show each item test failing on the code before the fix (revision 8157ea3, the main
# branch just before the issue-13 merge 5f323cc), and passing on this checkout.
#
#   scripts/items-before-fix-issue13.sh [WORKTREE_DIR]
#
# (scripts/items-before-fix.sh does the same for the latest round, issue 35.)
#
# Builds the old revision's binaries in a git worktree (about 9 minutes on 2 cores), then runs
# this checkout's item tests against them: APPRAISE_BIN_DIR makes the tests start the old
# binaries, APPRAISE_TREE makes them read the old tree's configs and maps (docs/TESTING.md).
# Items 04 and 12 are tests of library functions; their test functions (and the helpers they
# use) are cut out of this checkout's crates/experiments/tests/reliability.rs into a test file
# of the old tree and run there. Expect FAILED lines for the
# old code; the script exits 0 when every item failed there.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
old=${1:-"$here/target/before-fix"}
rev=8157ea3
if [ ! -d "$old" ]; then
  git -C "$here" worktree add --detach "$old" "$rev" >/dev/null
fi
export CARGO_TARGET_DIR="$old/target"
(cd "$old" && cargo build --release -p appraise-experiments --bins) || exit 1
python3 - "$here/crates/experiments/tests/reliability.rs" \
  "$old/crates/experiments/tests/reliability_old.rs" <<'PY'
import sys
src = open(sys.argv[1]).read()
def function(name):
    """The item from the blank line before `name` (its attributes and docs) to its closing brace."""
    i = src.index(name)
    return src[src.rfind("\n\n", 0, i) + 2:src.index("\n}\n", i) + 3]
parts = ["""//! Issue 13 items 04 and 12, cut out of main's tests/reliability.rs (scripts/items-before-fix-issue13.sh).
mod common;
use appraise_experiments::explore::{ExploreConfig, PlanSource, RunOptions, Shard, load_explore, merge, plan_list, run_study};
use common::repo;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
"""]
parts += [function(n) for n in ["fn tmp(", "fn tiny_explore(", "fn ex_opts(", "fn item_04_", "fn item_12_"]]
open(sys.argv[2], "w").write("\n".join(parts))
PY
log=$(mktemp)
(cd "$old" && cargo test --release -p appraise-experiments --test reliability_old) >>"$log" 2>&1
unset CARGO_TARGET_DIR
(cd "$here" && APPRAISE_BIN_DIR="$old/target/release" APPRAISE_TREE="$old" \
  cargo test -p appraise-experiments --test reliability -- --test-threads 2 --skip item_04 --skip item_12 --skip issue35::) >>"$log" 2>&1
(cd "$here" && APPRAISE_TREE="$old" cargo test -p appraise-tests --test clone_alone item_00_no_file) >>"$log" 2>&1
grep -E '^test item_.* \.\.\. (ok|FAILED)$' "$log" | sort
passed=$(grep -E '^test item_.* ok$' "$log" | wc -l)
echo "item tests passing on the old code: $passed (log: $log)"
[ "$passed" -eq 0 ]
