//! `stewart retime` as a user runs it: outputs, exit codes, bad inputs.

use std::path::{Path, PathBuf};

mod common;
use common::{assert_success, root, stderr, stewart, summary};

/// A plan directory holding the summary of the shipped `time` plan
/// (`stewart plan data/tasks/time.json --seed 1`): its control points, `t_f` and sample
/// count, the fields `retime` reads. Its `trajectory.csv` is a stand-in (one row): the
/// summary predates the `trajectory` record, so the file is read unchecked but for a
/// missing final newline, with a warning (integrity_cli.rs tests the records).
fn time_plan(dir: &Path) -> PathBuf {
    let plan = dir.join("plan");
    std::fs::create_dir_all(&plan).unwrap();
    let summary = r#"{
  "t_f": 4.376875774199198,
  "check": {"samples": 2001},
  "control_points": [
    [1.6, 0.2, 0.6, 0.0, 0.0, 0.0], [1.6, 0.2, 0.6, 0.0, 0.0, 0.0], [1.6, 0.2, 0.6, 0.0, 0.0, 0.0],
    [0.9981470646960399, 0.7949785912251642, 0.3583821123972552, 0.0, 0.0, 0.0],
    [0.47849020509944823, 0.7134076507720981, 0.47426981873543017, 0.0, 0.0, 0.0],
    [0.8, 0.1, 0.4, 0.0, 0.0, 0.0], [0.8, 0.1, 0.4, 0.0, 0.0, 0.0], [0.8, 0.1, 0.4, 0.0, 0.0, 0.0]
  ]
}"#;
    std::fs::write(plan.join("summary.json"), summary).unwrap();
    std::fs::write(plan.join("trajectory.csv"), "t,px\n0,1.6\n").unwrap();
    plan
}

/// The shipped `time` task on the robot its fixture plan was made with: the chapter's
/// no-spin robot without joint limits (`chapter-no-spin.json`). On the exact machine of
/// `chapter.json` that old optimum bends leg 4's joints past their 55° limit, which no
/// re-timing can repair (the path is what breaks it).
fn task() -> PathBuf {
    let text = std::fs::read_to_string(root().join("data/tasks/time.json"))
        .unwrap()
        .replace(
            "../robots/chapter.json",
            root()
                .join("data/robots/chapter-no-spin.json")
                .to_str()
                .unwrap(),
        );
    // One file per call: the tests run in parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("stewart-retime-task-{}-{k}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("time.json");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn retime_writes_a_faster_feasible_trajectory_at_the_plans_rate() {
    let dir = tempfile::tempdir().unwrap();
    let plan = time_plan(dir.path());
    let out = dir.path().join("out");
    let st = stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(task())
        .args(["--out", out.to_str().unwrap(), "--grid", "300"])
        .output()
        .unwrap();
    assert_success(&st);
    let s = summary(&out);
    assert_eq!(s["feasible"], true);
    let t = &s["timing"];
    let (before, after) = (
        t["t_f_before"].as_f64().unwrap(),
        t["t_f_after"].as_f64().unwrap(),
    );
    assert_eq!(before, 4.376875774199198);
    // toppra's 3.19 s on 1000 points; a 300-interval grid is within a few tenths of a
    // percent of the 1000-point optimum (measured 3.1923 s there).
    assert!((3.15..3.25).contains(&after), "{after}");
    assert_eq!(s["t_f"].as_f64().unwrap(), after);
    // Rows at the plan's spacing t_f / 2000, the last one at rest at t_f.
    let mut rdr = csv::Reader::from_path(out.join("trajectory.csv")).unwrap();
    assert_eq!(rdr.headers().unwrap().len(), 19 + 24 + 1);
    let rows: Vec<Vec<f64>> = rdr
        .records()
        .map(|r| r.unwrap().iter().map(|c| c.parse().unwrap()).collect())
        .collect();
    let dt = before / 2000.0;
    // 1e-12 s: rounding of k / rate.
    assert!((rows[1][0] - rows[0][0] - dt).abs() < 1e-12);
    let last = rows.last().unwrap();
    assert_eq!(last[0], after);
    assert!(
        last[7..13].iter().all(|v| v.abs() < 1e-9),
        "{:?}",
        &last[7..13]
    );
    // A given rate.
    let out2 = dir.path().join("out2");
    let st = stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(task())
        .args([
            "--out",
            out2.to_str().unwrap(),
            "--grid",
            "300",
            "--rate",
            "100",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(0));
    let n = std::fs::read_to_string(out2.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    // floor(t_f · 100) + 1 samples at k/100 s plus the end itself.
    assert_eq!(n, (after * 100.0).floor() as usize + 2);
}

#[test]
fn a_path_outside_the_length_limits_exits_3_with_outputs() {
    // l_min = 0.4 m: the ends' shortest legs are 0.436 and 0.949 m, but the path dips to
    // 0.362 m, which re-timing cannot change and the dense check must report.
    let dir = tempfile::tempdir().unwrap();
    let plan = time_plan(dir.path());
    let text = std::fs::read_to_string(task())
        .unwrap()
        .replace("\"l_min\": 0.2", "\"l_min\": 0.4");
    let text = text.replace(
        "../robots/chapter.json",
        root().join("data/robots/chapter.json").to_str().unwrap(),
    );
    let t = dir.path().join("task.json");
    std::fs::write(&t, text).unwrap();
    let out = dir.path().join("out");
    let st = stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(&t)
        .args(["--out", out.to_str().unwrap(), "--grid", "200"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(3), "{}", stderr(&st));
    assert!(stderr(&st).contains("l_min"));
    assert!(out.join("trajectory.csv").exists() && out.join("summary.json").exists());
}

#[test]
fn bad_inputs_exit_1_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let plan = time_plan(dir.path());
    let run = |plan: &Path, extra: &[&str]| {
        let out = dir.path().join("never");
        let st = stewart()
            .args(["retime", plan.to_str().unwrap(), "--task"])
            .arg(task())
            .args(["--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        assert!(!out.exists(), "{extra:?} wrote output");
        (st.status.code(), stderr(&st))
    };
    let (code, err) = run(&dir.path().join("missing"), &[]);
    assert_eq!(code, Some(1));
    assert!(err.contains("summary.json"), "{err}");
    let (code, err) = run(&plan, &["--rate", "0"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("--rate"), "{err}");
    let (code, err) = run(&plan, &["--grid", "1"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("--grid"), "{err}");
    // A plan of another task: its first control point is not the task's start.
    let other = dir.path().join("other");
    std::fs::create_dir_all(&other).unwrap();
    let text = std::fs::read_to_string(plan.join("summary.json"))
        .unwrap()
        .replacen("[1.6, 0.2, 0.6,", "[1.5, 0.2, 0.6,", 1);
    std::fs::write(other.join("summary.json"), text).unwrap();
    std::fs::copy(plan.join("trajectory.csv"), other.join("trajectory.csv")).unwrap();
    let (code, err) = run(&other, &[]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("control_points[0]") && err.contains("start"),
        "{err}"
    );
    let (code, err) = run(&plan, &["--smooth", "0.7"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("smooth"), "{err}");
    let (code, _) = run(&plan, &["--grid", "x"]);
    assert_eq!(code, Some(2));
}

#[test]
fn time_optimal_task_plans_the_path_for_its_best_timing() {
    // The shipped time task under "timing": "time-optimal" at a test budget (12 particles
    // × 15 iterations, 40-interval in-swarm grid, 200-interval final grid).
    let dir = tempfile::tempdir().unwrap();
    let mut t: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/tasks/time-optimal.json")).unwrap(),
    )
    .unwrap();
    // The no-spin robot without joint limits: a 12 x 15 swarm is too small to also keep
    // the exact machine's 55° joints (planner::timing's tests cover that pricing).
    t["robot"] = root()
        .join("data/robots/chapter-no-spin.json")
        .to_str()
        .unwrap()
        .into();
    t["timing"] = serde_json::json!({"time-optimal": {"grid": 40, "final_grid": 200}});
    t["optimizer"] = serde_json::json!({"particles": 12, "max_iterations": 15});
    // Two independent swarms and the default 4 basins instead of the shipped file's many
    // swarms and 8 basins: the test's budget, still planning through `search.starts`.
    t["search"] = serde_json::json!({"starts": 2});
    // The default refinement, not the shipped file's longer one.
    t["refine"] = serde_json::json!({"evaluations": 3000});
    t["resolution"] = serde_json::json!({"check_samples": 401});
    let task = dir.path().join("t.json");
    std::fs::write(&task, t.to_string()).unwrap();
    let out = dir.path().join("out");
    let run = |out: &Path, threads: &str| {
        stewart()
            .args([
                "plan",
                task.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .args(["--quiet", "--threads", threads])
            .output()
            .unwrap()
    };
    let st = run(&out, "2");
    assert_success(&st);
    // Same seed, same plan with one thread: identical trajectory.
    let out1 = dir.path().join("out1");
    assert_eq!(run(&out1, "1").status.code(), Some(0));
    assert_eq!(
        std::fs::read(out.join("trajectory.csv")).unwrap(),
        std::fs::read(out1.join("trajectory.csv")).unwrap()
    );
    let s = summary(&out);
    assert_eq!(s["feasible"], true);
    let t_f = s["t_f"].as_f64().unwrap();
    assert_eq!(t_f, s["timing"]["t_f_after"].as_f64().unwrap());
    // The reported cost is the written plan's travel time, not the search's coarse-grid
    // estimate of it (kept beside it as `search_value`).
    assert_eq!(s["cost"]["value"].as_f64().unwrap(), t_f);
    let estimate = s["cost"]["search_value"].as_f64().unwrap();
    assert_ne!(estimate, t_f, "the search's estimate is another number");
    // Even this small swarm beats the uniform clock's best time on the full budget
    // (4.377 s) by far.
    assert!(t_f < 4.0, "{t_f}");
    let rows = std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    // check_samples rows at the rate (check_samples − 1)/t_f; the end row may round to a
    // separate row.
    assert!((401..=402).contains(&rows), "{rows}");
    // How far the clock may be off: in the summary (and on the report, below).
    let ts = &s["check"]["time_scaling"];
    assert!(ts["max_speedup"].as_f64().unwrap() >= 1.0, "{ts}");
    // With a clock tolerance of 1 % the timing keeps the limits on a clock 1 % off, and
    // the plan is slower.
    let mut tol = t.clone();
    tol["limits"]["clock_tolerance"] = 0.01.into();
    let tol_task = dir.path().join("tol.json");
    std::fs::write(&tol_task, tol.to_string()).unwrap();
    let tol_out = dir.path().join("tol-out");
    let st = stewart()
        .args(["plan", tol_task.to_str().unwrap(), "--out"])
        .arg(&tol_out)
        .output()
        .unwrap();
    assert_success(&st);
    let report = String::from_utf8_lossy(&st.stdout);
    assert!(
        report.contains("  clock: within the limits up to"),
        "{report}"
    );
    let s = summary(&tol_out);
    assert_eq!(s["feasible"], true);
    let ts = &s["check"]["time_scaling"];
    assert!(ts["max_speedup"].as_f64().unwrap() >= 1.01, "{ts}");
    assert!(
        ts["max_slowdown"].as_f64().is_none_or(|k| k >= 1.01),
        "{ts}"
    );
}

#[test]
fn smooth_option_costs_time_and_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let plan = time_plan(dir.path());
    let out = dir.path().join("out");
    let st = stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(task())
        .args([
            "--out",
            out.to_str().unwrap(),
            "--grid",
            "300",
            "--smooth",
            "0.05",
        ])
        .output()
        .unwrap();
    assert_success(&st);
    let s = summary(&out);
    let sm = &s["timing"]["smooth"];
    let (t_opt, t_sm) = (
        sm["t_optimal"].as_f64().unwrap(),
        sm["t_smooth"].as_f64().unwrap(),
    );
    assert!(t_sm > t_opt && sm["kappa"].as_f64().unwrap() >= 1.0);
    assert_eq!(s["t_f"].as_f64().unwrap(), t_sm);
    assert!(
        sm["max_sddot_step_smooth"].as_f64().unwrap()
            < sm["max_sddot_step_optimal"].as_f64().unwrap()
    );
}

#[test]
fn default_rate_follows_the_written_rows_not_the_check() {
    let dir = tempfile::tempdir().unwrap();
    let plan = time_plan(dir.path());
    // A plan summary since `resolution.output_samples`: 401 rows written, 20001 checked.
    let path = plan.join("summary.json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    s["output_samples"] = 401.into();
    s["check"]["samples"] = 20001.into();
    std::fs::write(&path, s.to_string()).unwrap();
    let out = dir.path().join("out");
    let st = stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(task())
        .args(["--out", out.to_str().unwrap(), "--grid", "100"])
        .output()
        .unwrap();
    assert!(
        st.status.code() == Some(0) || st.status.code() == Some(3),
        "{}",
        stderr(&st)
    );
    let r = summary(&out);
    assert_eq!(
        r["timing"]["rate_hz"].as_f64().unwrap(),
        400.0 / 4.376875774199198
    );
}
