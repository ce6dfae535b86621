//! `cargo xtask pso-compare [--quick]`: run `stewart-pso`'s `pso_compare` example.

use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail};

use crate::paths::workspace_root;

/// Workspace-relative path of the example's source.
const EXAMPLE: &str = "crates/pso/examples/pso_compare.rs";

/// Run `cargo run --release -p stewart-pso --example pso_compare -- [--quick]` from the
/// workspace root and pass its exit status on.
pub(crate) fn run(quick: bool) -> Result<ExitCode> {
    let root = workspace_root();
    if !root.join(EXAMPLE).is_file() {
        bail!(
            "the PSO comparison example does not exist yet: {} is missing \
             (it belongs to the stewart-pso crate)",
            root.join(EXAMPLE).display()
        );
    }
    // `cargo run` sets CARGO to the cargo that built us; fall back to PATH.
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root).args([
        "run",
        "--release",
        "-p",
        "stewart-pso",
        "--example",
        "pso_compare",
    ]);
    if quick {
        cmd.args(["--", "--quick"]);
    }
    let status = cmd
        .status()
        .context("cannot start cargo for the pso_compare example")?;
    if status.success() {
        Ok(ExitCode::SUCCESS)
    } else {
        bail!("pso_compare example failed ({status})");
    }
}
