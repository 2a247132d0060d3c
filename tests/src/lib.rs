//! Workspace-level integration tests of appraise (the architecture invariants of
//! docs/ARCHITECTURE.md). The tests live in `tests/tests/`.
#![deny(missing_docs)]

use std::path::{Path, PathBuf};

/// The workspace root, or the tree named by the environment variable `APPRAISE_TREE` when it is
/// set: that runs these checks on another checkout (e.g. a revision before a fix, to show a test
/// failing there; docs/TESTING.md).
pub fn workspace_root() -> PathBuf {
    match std::env::var_os("APPRAISE_TREE") {
        Some(t) => PathBuf::from(t),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join(".."),
    }
}
