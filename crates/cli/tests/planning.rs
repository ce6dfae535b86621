//! The planning problem and `stewart plan` as a user runs them.

use std::path::{Path, PathBuf};
use std::process::Command;

use dynamics::nalgebra::Vector6;
use planner::{CostSpec, EnergyDefinition, Orientation, Task, TimeSpec};

mod common;
use common::{assert_success, root, stderr, stewart, summary};

/// A small task on the printed robot (its static forces need f_max above 7.5 kN).
fn small_task_json(extra: &str) -> String {
    format!(
        r#"{{
  "robot": "{}",
  "start": [1.6, 0.2, 0.6, 0, 0, 0],
  "goal": [0.8, 0.1, 0.4, 0, 0, 0],
  "time": {{"fixed": 20.0}},
  "limits": {{"f_max": 10000}},
  "optimizer": {{"particles": 12, "max_iterations": 15}},
  "seed": 3{extra}
}}"#,
        root().join("data/robots/chapter-as-printed.json").display()
    )
}

/// `stewart plan TASK --out OUT`, for further arguments.
fn plan(task: impl AsRef<Path>, out: impl AsRef<Path>) -> Command {
    let mut c = stewart();
    c.arg("plan")
        .arg(task.as_ref())
        .arg("--out")
        .arg(out.as_ref());
    c
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn literal_energy_is_the_potential_energy_change_for_any_rest_to_rest_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "t.json",
        &small_task_json(r#", "orientation": "varied", "resolution": {"simpson_intervals": 64}"#),
    );
    let problem = planner::load(&path).unwrap();
    let robot = problem.robot();
    let dv = robot
        .potential_energy(&Vector6::from(problem.task().goal))
        .unwrap()
        - robot
            .potential_energy(&Vector6::from(problem.task().start))
            .unwrap();
    let (lo, hi) = (
        problem.bounds().lower().to_vec(),
        problem.bounds().upper().to_vec(),
    );
    let mut spread = 0.0f64;
    for k in 0..6 {
        // Deterministic points spread over the search box.
        let d: Vec<f64> = (0..lo.len())
            .map(|j| lo[j] + (hi[j] - lo[j]) * (0.5 + 0.4 * ((k * 7 + j * 3) as f64).sin()))
            .collect();
        let e = problem.evaluate(&d);
        if e.violations.singular_nodes > 0 {
            continue;
        }
        // 64 Simpson intervals per segment: quadrature error ~1e-7 of the actuator energy.
        assert!(
            (e.literal_energy - dv).abs() <= 1e-5 * e.actuator_energy.max(1.0),
            "literal {} vs ΔV {dv} (actuator energy {})",
            e.literal_energy,
            e.actuator_energy
        );
        spread = spread.max(e.actuator_energy);
    }
    // The actuator energy, by contrast, depends on the path (and is far from ΔV).
    assert!(spread > 10.0 * dv.abs());
}

#[test]
fn mixed_cost_combines_time_and_energy_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "t.json",
        &small_task_json(r#", "cost": {"mixed": {"mu": 0.3, "lambda": 50.0}}"#).replace(
            r#""time": {"fixed": 20.0}"#,
            r#""time": {"free": {"min": 5, "max": 25}}"#,
        ),
    );
    let problem = planner::load(&p).unwrap();
    let d = problem.straight_line_guess();
    let e = problem.evaluate(&d);
    assert_eq!(problem.lambda(), 50.0);
    assert!(
        (e.cost - (0.3 * 50.0 * e.travel_time + 0.7 * e.actuator_energy)).abs() <= 1e-9 * e.cost
    );
    assert_eq!(e.travel_time, 15.0);
}

#[test]
fn plan_writes_outputs_and_is_deterministic_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let task = write(dir.path(), "t.json", &small_task_json(""));
    let run = |threads: &str| {
        let out = dir.path().join(format!("out{threads}"));
        let o = plan(&task, &out)
            .args(["--quiet", "--threads", threads])
            .output()
            .unwrap();
        assert!(
            o.status.code() == Some(0) || o.status.code() == Some(3),
            "{}",
            stderr(&o)
        );
        let mut v = summary(&out);
        // Wall time is the one field that may differ between runs.
        v["optimizer"]["wall_time_s"] = serde_json::Value::Null;
        v["refine"]["wall_time_s"] = serde_json::Value::Null;
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        (v, csv)
    };
    let (s1, c1) = run("1");
    let (s2, c2) = run("2");
    assert_eq!(s1, s2);
    assert_eq!(c1, c2);
    assert_eq!(s1["seed"], 3);
    assert_eq!(s1["optimizer"]["evaluations"], 12 * 16);
    // `resolution.output_samples` defaults to 2001 rows (the check's 20001 samples were
    // written before the key); the summary says how many instants.
    assert_eq!(c1.lines().count(), 2001 + 1);
    assert_eq!(s1["output_samples"], 2001);
    assert_eq!(s1["check"]["samples"], 20001);
    // --seed overrides the task's seed and changes the search.
    let out = dir.path().join("seed9");
    let o = plan(&task, &out)
        .args(["--quiet", "--seed", "9"])
        .output()
        .unwrap();
    assert!(o.status.code() == Some(0) || o.status.code() == Some(3));
    let v = summary(&out);
    assert_eq!(v["seed"], 9);
    assert_ne!(v["control_points"], s1["control_points"]);
}

#[test]
fn terminal_summary_names_the_electrical_energy_when_the_robot_has_actuator_data() {
    let dir = tempfile::tempdir().unwrap();
    let summary_line = |robot: &str| {
        let text =
            small_task_json(r#", "refine": false"#).replace("chapter-as-printed.json", robot);
        let task = write(dir.path(), &format!("{robot}.task.json"), &text);
        let o = stewart()
            .arg("plan")
            .arg(&task)
            .arg("--out")
            .arg(dir.path().join(robot))
            .output()
            .unwrap();
        assert!(o.status.code() == Some(0) || o.status.code() == Some(3));
        let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
        let line = stdout
            .lines()
            .find(|l| l.contains("force integral"))
            .unwrap_or_else(|| panic!("no energy line in {stdout}"))
            .to_owned();
        let v = summary(&dir.path().join(robot));
        (line, v["cost"]["electrical_energy_j"].as_f64())
    };
    // chapter.json carries the servo-drive data: the line shows the summary's number.
    let (line, e) = summary_line("chapter.json");
    let e = e.expect("robot with actuator data reports electrical energy");
    assert!(
        line.contains(&format!("electrical energy {e:.1} J")),
        "{line}"
    );
    assert!(line.contains("mechanical energy"), "{line}");
    // The printed robot has none: no electrical figure, and the summary has none either.
    let (line, e) = summary_line("chapter-as-printed.json");
    assert_eq!(e, None);
    assert!(!line.contains("electrical"), "{line}");
}

#[test]
fn json_flag_prints_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let task = write(dir.path(), "t.json", &small_task_json(""));
    let out = dir.path().join("o");
    let o = plan(&task, &out).args(["--json"]).output().unwrap();
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let written = summary(&out);
    assert_eq!(printed, written);
    assert_eq!(printed["cost"]["kind"], "force");
}

#[test]
fn bad_inputs_fail_clearly_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good = small_task_json("");
    let cases: Vec<(String, &str)> = vec![
        (
            good.replace(r#""seed": 3"#, r#""seed": 3, "sed": 1"#),
            "unknown field `sed`",
        ),
        (
            good.replace(r#""goal": [0.8, 0.1, 0.4, 0, 0, 0],"#, ""),
            "missing field `goal`",
        ),
        (
            good.replace(
                r#""start": [1.6, 0.2, 0.6, 0, 0, 0]"#,
                r#""start": [4.6, 0.2, 0.6, 0, 0, 0]"#,
            ),
            "task field `start`: leg",
        ),
        (
            good.replace(
                r#""start": [1.6, 0.2, 0.6, 0, 0, 0]"#,
                r#""start": [0.3, 0.0, 0.1, 0, 0, 0]"#,
            ),
            "task field `start`",
        ),
        (
            good.replace(r#""f_max": 10000"#, r#""f_max": 2500"#),
            "task field `limits.f_max`: impossible at the start",
        ),
        (
            good.replace(r#""fixed": 20.0"#, r#""fixed": 0.0"#),
            "task field `time.fixed`",
        ),
        (
            good.replace(r#""fixed": 20.0"#, r#""fixed": -3"#),
            "task field `time.fixed`",
        ),
        (
            good.replace("chapter-as-printed.json", "no-such-robot.json"),
            "no-such-robot.json",
        ),
        (
            good.replace(
                r#""start": [1.6, 0.2, 0.6, 0, 0, 0]"#,
                r#""start": [1.6, 0.2, 0.6, 0.1, 0, 0]"#,
            ),
            "task field `orientation`",
        ),
        (
            good.replace(r#""seed": 3"#, r#""seed": 3, "control_points": 5"#),
            "task field `control_points`",
        ),
        (
            good.replace(
                r#""seed": 3"#,
                r#""seed": 3, "resolution": {"simpson_intervals": 7}"#,
            ),
            "resolution.simpson_intervals",
        ),
        (
            good.replace(
                r#""time": {"fixed": 20.0}"#,
                r#""time": {"free": {"min": 9, "max": 3}}"#,
            ),
            "time.free.max",
        ),
        (
            good.replace(r#""seed": 3"#, r#""seed": 3, "cost": "time""#),
            "task field `time`",
        ),
        (
            good.replace(
                r#""seed": 3"#,
                r#""seed": 3, "cost": {"mixed": {"mu": 1.5}}"#,
            ),
            "cost.mixed.mu",
        ),
        (
            good.replace(r#""particles": 12"#, r#""particles": 0"#),
            "task field `optimizer`",
        ),
        ("{ not json".into(), "task JSON"),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let task = write(dir.path(), &format!("bad{k}.json"), text);
        let out = dir.path().join(format!("out{k}"));
        let o = plan(&task, &out).arg("--quiet").output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "case {k}: {err}");
        assert!(
            err.contains(expected),
            "case {k}: stderr `{err}` should contain `{expected}`"
        );
        assert!(!out.exists(), "case {k}: nothing may be written");
    }
    let o = stewart()
        .args(["plan", "/no/such/task.json", "--out"])
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/no/such/task.json"));
}

#[test]
fn task_defaults_are_the_chapters() {
    let t: Task = serde_json::from_str(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0]}"#,
    )
    .unwrap();
    assert_eq!(t.control_points, 8);
    assert_eq!(t.orientation, Orientation::Constant);
    assert_eq!(t.cost, CostSpec::Force);
    // Absent: resolved by the robot (electrical with actuator data, mechanical without).
    assert_eq!(t.energy, None);
    let old: Task = serde_json::from_str(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0], "energy": "actuator"}"#,
    )
    .unwrap();
    assert_eq!(old.energy, Some(EnergyDefinition::Mechanical));
    assert_eq!(t.time, TimeSpec::Fixed(20.0));
    assert_eq!(t.limits.f_max, 2500.0);
    assert_eq!(t.limits.ldot_max, 0.8);
    assert_eq!(t.penalty.weights, [5e5, 5e5, 5e5, 5e4, 5e4]);
    // The chapter's budget as 80 × 174 (docs/log/planner.md, "Measuring plan quality").
    assert_eq!(t.optimizer.particles, 80);
    assert_eq!(t.optimizer.max_iterations, 174);
    assert_eq!(t.optimizer, planner::default_optimizer());
    // 1 % since the constraint-point rounds (5 % before), docs/log/planner.md.
    assert_eq!(t.resolution.node_margin, 0.01);
    assert_eq!(t.resolution.check_samples, 20001);
    assert_eq!(t.search.resolved(&t.timing), planner::SearchBox::Workspace);
}

#[test]
fn partial_optimizer_settings_keep_the_planners_defaults() {
    let t: Task = serde_json::from_str(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0],
            "optimizer": {"particles": 12}}"#,
    )
    .unwrap();
    let want = planner::SwarmSettings {
        particles: 12,
        ..planner::default_optimizer()
    };
    assert_eq!(t.optimizer, want);
    // A key given replaces the default wholesale; unknown keys are still rejected.
    let t: Task = serde_json::from_str(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0],
            "optimizer": {"variant": "chapter", "topology": "global"}}"#,
    )
    .unwrap();
    assert_eq!(t.optimizer.variant, task::Variant::Chapter);
    assert_eq!(t.optimizer.topology, task::Topology::Global);
    let err = serde_json::from_str::<Task>(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0],
            "optimizer": {"particle": 12}}"#,
    )
    .unwrap_err();
    assert!(err.to_string().contains("particle"), "{err}");
    // The default swarm's stagnation stop, and `"stall": null` switching it off.
    assert_eq!(t.optimizer.stall, Some(planner::DEFAULT_STALL));
    let t: Task = serde_json::from_str(
        r#"{"robot": "r.json", "start": [1,0,1,0,0,0], "goal": [0,0,1,0,0,0],
            "optimizer": {"stall": null}}"#,
    )
    .unwrap();
    assert_eq!(t.optimizer.stall, None);
    assert_eq!(t.optimizer.particles, planner::DEFAULT_PARTICLES);
}

/// The chapter's constant-orientation minimum-force task as shipped, at a CI-sized budget
/// (20 particles × 100 iterations instead of 40 × 350): the dense post-check finds the
/// plan feasible and det(Jacob) never changes sign or comes near zero.
#[test]
fn shipped_minimum_force_task_yields_a_feasible_singularity_free_path() {
    let shipped = root().join("data/tasks/force-constant.json");
    let mut task: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&shipped).unwrap()).unwrap();
    task["robot"] = root()
        .join("data/robots/chapter.json")
        .display()
        .to_string()
        .into();
    task["optimizer"] = serde_json::json!({"particles": 20, "max_iterations": 100});
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "task.json", &task.to_string());
    let out = dir.path().join("out");
    let o = stewart()
        .args(["plan", "--quiet", "--json", "--out"])
        .arg(&out)
        .arg(&path)
        .output()
        .unwrap();
    let s = summary(&out);
    assert_success(&o);
    assert_eq!(s["feasible"], true, "{s}");
    let check = &s["check"];
    assert_eq!(check["det_sign_changes"], 0);
    assert_eq!(check["singular_samples"], 0);
    // Off zero: the smallest |det| along the path is the start's (2.5e-5) or close to it,
    // far above the 1e-3 relative near-zero threshold of the post-check.
    let det_start = check["det_start"].as_f64().unwrap().abs();
    assert!(
        check["min_abs_det"]["value"].as_f64().unwrap() > 0.1 * det_start,
        "{check}"
    );
    for (name, margin) in check["margins"].as_object().unwrap() {
        assert!(margin.as_f64().unwrap() >= 0.0, "{name}: {margin}");
    }
    assert!(check["max_force"]["value"].as_f64().unwrap() <= 2500.0);
    assert_eq!(s["t_f"], 20.0);
}

#[test]
fn independent_starts_are_listed_in_the_summary_and_a_bad_count_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let task = write(
        dir.path(),
        "t.json",
        &small_task_json(r#", "search": {"starts": 3}, "refine": {"evaluations": 100}"#),
    );
    let out = dir.path().join("o");
    let o = plan(&task, &out).args(["--quiet"]).output().unwrap();
    assert_success(&o);
    let s = summary(&out);
    let swarms = s["optimizer"]["restarts"]
        .as_array()
        .expect("one row per swarm");
    assert_eq!(swarms.len(), 3, "{swarms:?}");
    // 12 particles × (1 + 15 iterations) each, unless the stall rule ended one early.
    for w in swarms {
        let e = w["evaluations"].as_u64().unwrap();
        assert!(e > 0 && e <= 12 * 16, "{w}");
    }
    let seeds: std::collections::BTreeSet<u64> =
        swarms.iter().map(|w| w["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds.len(), 3, "each swarm its own seed");
    assert_eq!(swarms[0]["seed"], 3, "the first swarm is the task's seed");
    // A bad count names the field and writes nothing.
    let bad = write(
        dir.path(),
        "bad.json",
        &small_task_json(r#", "search": {"starts": 0}"#),
    );
    let out_bad = dir.path().join("bad");
    let o = plan(&bad, &out_bad).output().unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("search.starts"));
    assert!(!out_bad.exists(), "nothing written");
}
