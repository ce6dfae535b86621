//! Helpers shared by the CLI's integration tests. Each file in `tests/` is a crate of its
//! own, so each includes this module (`mod common;`) and uses the part it needs.
#![allow(dead_code)] // each test crate uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (the shipped `data/` lives there).
pub(crate) fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `stewart` binary under test.
pub(crate) fn stewart() -> Command {
    Command::new(env!("CARGO_BIN_EXE_stewart"))
}

/// A finished command's stderr as text.
pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that a command exited with code 0, showing its stderr otherwise.
#[track_caller]
pub(crate) fn assert_success(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
}

/// `DIR/summary.json` of a plan or re-timing output directory, parsed.
#[track_caller]
pub(crate) fn summary(dir: &Path) -> serde_json::Value {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parsing {}: {e}", path.display()))
}
