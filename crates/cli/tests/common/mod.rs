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

/// A plan of the shipped minimum-force task (uniform clock, `t_f = 20 s`, seed 1) on
/// `data/robots/ROBOT` at a tiny budget (6 particles × 4 iterations: the tests that use
/// it do not care how good the plan is) with `samples` check and output rows; returns the
/// task file written into `dir` and the plan directory `dir/plan`.
#[track_caller]
pub(crate) fn small_plan(dir: &Path, robot: &str, samples: usize) -> (PathBuf, PathBuf) {
    let mut task: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/tasks/force-constant.json")).unwrap(),
    )
    .unwrap();
    task["robot"] = root()
        .join("data/robots")
        .join(robot)
        .display()
        .to_string()
        .into();
    task["optimizer"] = serde_json::json!({"particles": 6, "max_iterations": 4});
    task["resolution"] = serde_json::json!({"check_samples": samples, "output_samples": samples});
    let task_path = dir.join("task.json");
    std::fs::write(&task_path, task.to_string()).unwrap();
    let plan = dir.join("plan");
    let o = stewart()
        .arg("plan")
        .arg(&task_path)
        .arg("--out")
        .arg(&plan)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(plan.join("trajectory.csv").is_file(), "{}", stderr(&o));
    (task_path, plan)
}
