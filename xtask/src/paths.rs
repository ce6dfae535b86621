//! Where the tasks find the repository: every path is resolved from the workspace root.

use std::path::PathBuf;

/// The workspace root: this crate lives in `<root>/xtask`.
pub(crate) fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map(PathBuf::from).unwrap_or(manifest)
}
