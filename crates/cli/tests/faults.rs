//! Faults a user meets: exit codes, closed pipes, full disks, unwritable or occupied
//! output directories, the planner's own CSV as input, and what the docs promise.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use planner::trajectory::INPUT_COLUMNS;

mod common;
use common::{assert_success, root, stderr, stewart};

fn printed_robot() -> PathBuf {
    root().join("data/robots/chapter-as-printed.json")
}

/// A small task on the printed robot; `limits` replaces its limits object.
fn task(dir: &Path, limits: &str, optimizer: &str) -> PathBuf {
    let text = format!(
        r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
  "time": {{"fixed": 20.0}}, "limits": {limits}, "optimizer": {optimizer}, "seed": 3}}"#,
        printed_robot().display()
    );
    let p = dir.join("task.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn small_task(dir: &Path) -> PathBuf {
    task(
        dir,
        r#"{"f_max": 10000}"#,
        r#"{"particles": 8, "max_iterations": 5}"#,
    )
}

/// `stewart plan TASK --out OUT --quiet`, run to its end.
fn plan_quiet(task: &Path, out: &Path) -> Output {
    stewart()
        .arg("plan")
        .arg(task)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap()
}

/// A trajectory CSV of `rows` rows at rest at a well-conditioned pose.
fn rest_csv(dir: &Path, rows: usize) -> PathBuf {
    let mut text = INPUT_COLUMNS.join(",") + "\n";
    let zeros = ["0"; 12].join(",");
    for k in 0..rows {
        text += &format!("{},1.2,0.15,0.5,0.05,-0.05,0.1,{zeros}\n", k as f64 * 0.01);
    }
    let p = dir.join("rest.csv");
    std::fs::write(&p, text).unwrap();
    p
}

fn inverse_dynamics(csv: &Path) -> Command {
    let mut c = stewart();
    c.args(["inverse-dynamics", "--robot"])
        .arg(printed_robot())
        .arg("--trajectory")
        .arg(csv);
    c
}

#[test]
fn exit_codes_separate_usage_errors_from_infeasible_plans() {
    let dir = tempfile::tempdir().unwrap();
    // A leg-rate limit no 20 s motion over 0.9 m can meet: infeasible, but written.
    let t = task(
        dir.path(),
        r#"{"f_max": 10000, "ldot_max": 0.001}"#,
        r#"{"particles": 8, "max_iterations": 3}"#,
    );
    let out = dir.path().join("out");
    let o = plan_quiet(&t, &out);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("NOT feasible"));
    assert!(out.join("trajectory.csv").is_file() && out.join("summary.json").is_file());
    let o = stewart().args(["plan", "--no-such-flag"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = stewart().arg("plan").output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "missing arguments: {}",
        stderr(&o)
    );
    // The table is in --help.
    let o = stewart().arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    for line in [
        "0  success",
        "1  error",
        "2  usage error",
        "3  `plan` wrote",
    ] {
        assert!(help.contains(line), "--help lacks `{line}`:\n{help}");
    }
}

/// Spawn `cmd` with stdout piped, read one line, close the pipe, and return the output.
fn read_one_line_and_hang_up(mut cmd: Command) -> (String, Output) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    {
        let mut out = BufReader::new(child.stdout.take().unwrap());
        out.read_line(&mut first).unwrap();
    } // The read end is closed here.
    let o = child.wait_with_output().unwrap();
    (first, o)
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    // 20 000 rows, ~7 MB: far more than a pipe holds, so the writer meets the closed end.
    let csv = rest_csv(dir.path(), 20_000);
    let (first, o) = read_one_line_and_hang_up(inverse_dynamics(&csv));
    assert!(first.starts_with("t,px,"), "{first}");
    assert_success(&o);
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert_eq!(stderr(&o), "", "a closed pipe is not an error to report");

    // `plan --json` into a pipe its reader closed before the plan was done (the summary
    // is far smaller than a pipe's buffer, so only an early close makes the write fail):
    // no panic, and the plan is still written.
    let t = small_task(dir.path());
    let out = dir.path().join("out");
    let mut child = stewart()
        .arg("plan")
        .arg(&t)
        .arg("--out")
        .arg(&out)
        .arg("--json")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(out.join("summary.json").is_file());
}

#[test]
fn a_full_disk_on_stdout_is_an_error_and_writes_no_plan() {
    let dir = tempfile::tempdir().unwrap();
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let csv = rest_csv(dir.path(), 10);
    let o = inverse_dynamics(&csv).stdout(full()).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("cannot write to standard output"), "{err}");
    assert!(err.contains("No space left"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    let t = small_task(dir.path());
    let out = dir.path().join("out");
    let o = stewart()
        .arg("plan")
        .arg(&t)
        .arg("--out")
        .arg(&out)
        .arg("--json")
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("No space left"), "{}", stderr(&o));
    assert!(!out.exists(), "exit 1 means nothing written");
}

#[test]
fn an_unwritable_out_fails_before_the_optimisation() {
    let dir = tempfile::tempdir().unwrap();
    // 400 × 1e5 iterations would run for half an hour: the error must come first.
    let t = task(
        dir.path(),
        r#"{"f_max": 10000}"#,
        r#"{"particles": 400, "max_iterations": 100000}"#,
    );
    let mut child = stewart()
        .arg("plan")
        .arg(&t)
        .args(["--out", "/proc/stewart-plan-out", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A liveness bound, not a speed goal: the check takes milliseconds, the plan hours.
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("the unwritable --out was not detected before optimising");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let o = child.wait_with_output().unwrap();
    assert_eq!(status.code(), Some(1));
    assert!(
        stderr(&o).contains("/proc/stewart-plan-out"),
        "{}",
        stderr(&o)
    );

    // inverse-dynamics --out likewise, before reading a row.
    let csv = rest_csv(dir.path(), 3);
    let o = inverse_dynamics(&csv)
        .args(["--out", "/proc/stewart-id-out.csv"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot write in /proc"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_out_directory_with_other_files_is_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let t = small_task(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("summary.json"), "old").unwrap();
    // "a directory in the way" of the summary: refused up front, the old files stay.
    std::fs::create_dir(out.join("trajectory.csv")).unwrap();
    let o = plan_quiet(&t, &out);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`trajectory.csv`"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        "old"
    );
    // A previous plan's directory is replaced, pair and all.
    std::fs::remove_dir(out.join("trajectory.csv")).unwrap();
    std::fs::write(out.join("trajectory.csv"), "old").unwrap();
    let o = plan_quiet(&t, &out);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(summary.contains("\"seed\": 3") && csv.starts_with("t,px,"));
    let beside: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(beside.len(), 2, "task.json and out only: {beside:?}");
}

#[test]
fn inverse_dynamics_reads_the_planners_own_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let t = small_task(dir.path());
    let out = dir.path().join("out");
    let o = plan_quiet(&t, &out);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let planned = out.join("trajectory.csv");
    let again = dir.path().join("again.csv");
    let o = inverse_dynamics(&planned)
        .arg("--out")
        .arg(&again)
        .output()
        .unwrap();
    assert_success(&o);
    // Same robot, same states: the same columns, bit for bit (round-trip formatting).
    assert_eq!(
        std::fs::read_to_string(&planned).unwrap(),
        std::fs::read_to_string(&again).unwrap()
    );
}

#[test]
fn robot_errors_of_inverse_dynamics_name_the_file_and_a_bom_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let csv = rest_csv(dir.path(), 2);
    let bad = dir.path().join("bad-robot.json");
    let text = std::fs::read_to_string(printed_robot()).unwrap();
    std::fs::write(&bad, text.replacen("32.0", "-32.0", 1)).unwrap();
    let o = stewart()
        .args(["inverse-dynamics", "--robot"])
        .arg(&bad)
        .arg("--trajectory")
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("bad-robot.json") && err.contains("platform.mass"),
        "{err}"
    );
    // Files saved by editors that write a UTF-8 byte-order mark.
    let bom_robot = dir.path().join("bom-robot.json");
    std::fs::write(&bom_robot, format!("\u{feff}{text}")).unwrap();
    let bom_csv = dir.path().join("bom.csv");
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&bom_csv, format!("\u{feff}{csv_text}")).unwrap();
    let o = stewart()
        .args(["inverse-dynamics", "--robot"])
        .arg(&bom_robot)
        .arg("--trajectory")
        .arg(&bom_csv)
        .output()
        .unwrap();
    assert_success(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 3);
}

#[test]
fn readme_and_help_agree_with_the_repository() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    // Every shipped task is listed.
    for entry in std::fs::read_dir(root().join("data/tasks")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let stem = name.trim_end_matches(".json");
        assert!(
            readme.contains(&format!("`{stem}`")),
            "README's task list lacks `{stem}`"
        );
    }
    // The section `plan --help` points to exists.
    let o = stewart().args(["plan", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    let section = help
        .split("section \"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .expect("plan --help names a README section");
    assert!(
        readme
            .lines()
            .any(|l| l.starts_with('#')
                && l.trim_start_matches('#').trim().replace('`', "") == section),
        "README has no section `{section}`"
    );
    // How to get `stewart` on the PATH, and the exit-code table.
    assert!(readme.contains("cargo install --path crates/cli"));
    for row in ["| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 130 |"] {
        assert!(
            readme.contains(row),
            "README's exit-code table lacks `{row}`"
        );
    }
}

#[test]
fn out_of_range_numbers_are_named_not_blamed_on_the_jacobian() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(printed_robot()).unwrap();
    let mut robot: serde_json::Value = serde_json::from_str(&text).unwrap();
    robot["platform"]["mass"] = 1e308.into();
    let heavy = dir.path().join("heavy.json");
    std::fs::write(&heavy, robot.to_string()).unwrap();
    let cases = [
        (
            r#""time": {"fixed": 1e-300}"#.to_string(),
            printed_robot(),
            "time.fixed",
        ),
        (
            r#""time": {"fixed": 20}"#.to_string(),
            heavy,
            "platform.mass",
        ),
    ];
    for (time, robot, field) in cases {
        let task = dir.path().join("task.json");
        std::fs::write(
            &task,
            format!(
                r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0],
                "goal": [0.8, 0.1, 0.4, 0, 0, 0], {time}, "limits": {{"f_max": 10000}}}}"#,
                robot.display()
            ),
        )
        .unwrap();
        let out = dir.path().join("out");
        let o = stewart()
            .arg("plan")
            .arg(&task)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(field) && err.contains("outside the accepted"),
            "{err}"
        );
        assert!(!err.contains("singular") && !err.contains("inf"), "{err}");
        assert!(!out.exists());
    }
}

/// Ctrl-C (SIGINT) during `stewart plan` stops it: exit 130, a message, and nothing
/// written or left behind (the staging directory beside --out is removed, --out is not
/// created). Without the handler the process would die by the signal (no exit code) and
/// leave the staging directory.
#[test]
fn ctrl_c_stops_the_plan_and_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    // Millions of evaluations: minutes of planning unless the signal stops it.
    let t = task(
        dir.path(),
        r#"{"f_max": 10000}"#,
        r#"{"particles": 80, "max_iterations": 100000, "stall": null}"#,
    );
    let out = dir.path().join("out");
    let child = stewart()
        .arg("plan")
        .arg(&t)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The handler is installed before the staging directory is made, so once that
    // directory exists the signal reaches the handler.
    let start = Instant::now();
    while std::fs::read_dir(dir.path()).unwrap().count() < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the staging directory never appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("interrupted; no plan written"),
        "{}",
        stderr(&o)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("task.json")]);
}
