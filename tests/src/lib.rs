//! Workspace-level integration tests of appraise (the architecture invariants of
//! docs/ARCHITECTURE.md). The tests live in `tests/tests/`.
#![deny(missing_docs)]

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}
