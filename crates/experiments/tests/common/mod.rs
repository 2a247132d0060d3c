//! Helpers shared by the integration tests of this crate.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};

/// The workspace root, or the tree named by the environment variable `APPRAISE_TREE` when it is
/// set (the configs and maps of another checkout, e.g. a revision before a fix; docs/TESTING.md).
pub fn repo() -> PathBuf {
    match std::env::var_os("APPRAISE_TREE") {
        Some(t) => PathBuf::from(t),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."),
    }
}

/// The binary `name` of this crate: `built` (its `CARGO_BIN_EXE_<name>`), or
/// `$APPRAISE_BIN_DIR/<name>` when that variable is set, to run a test against the binaries of
/// another revision (e.g. one before a fix, to show the test failing there; docs/TESTING.md).
pub fn exe(name: &str, built: &str) -> PathBuf {
    match std::env::var_os("APPRAISE_BIN_DIR") {
        Some(d) => PathBuf::from(d).join(name),
        None => PathBuf::from(built),
    }
}

/// A fresh, empty scratch directory for one test (`prefix` names the test file, `name` the test).
pub fn tmp(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("appraise-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
