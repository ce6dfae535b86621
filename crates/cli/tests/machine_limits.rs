//! Joint limits and leg interference as a user meets them: reported in `summary.json`,
//! ends that violate them refused with nothing written, and paths through them refused by
//! the dense check.

use std::path::{Path, PathBuf};
use std::process::Command;

use planner::{Problem, Task};

mod common;
use common::{root, stderr, summary};

fn chapter() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(root().join("data/robots/chapter.json")).unwrap())
        .unwrap()
}

/// The shipped force-constant task on robot `robot` (written next to it), small budget.
fn task_on(dir: &Path, robot: &serde_json::Value) -> PathBuf {
    let r = dir.join("robot.json");
    std::fs::write(&r, robot.to_string()).unwrap();
    let mut task: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/tasks/force-constant.json")).unwrap(),
    )
    .unwrap();
    task["robot"] = r.display().to_string().into();
    task["optimizer"] = serde_json::json!({"particles": 10, "max_iterations": 10});
    let t = dir.join("task.json");
    std::fs::write(&t, task.to_string()).unwrap();
    t
}

fn plan(task: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stewart"))
        .args(["plan", "--quiet", "--out"])
        .arg(out)
        .arg(task)
        .output()
        .unwrap()
}

#[test]
fn summary_reports_joint_angles_and_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let task = task_on(dir.path(), &chapter());
    let out = dir.path().join("out");
    let o = plan(&task, &out);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let s = summary(&out);
    let j = &s["check"]["joints"];
    for kind in ["base_bend", "platform_cone"] {
        let w = &j[kind];
        let (v, l, m) = (
            w["value"].as_f64().unwrap(),
            w["limit"].as_f64().unwrap(),
            w["margin"].as_f64().unwrap(),
        );
        assert!((l - v - m).abs() < 1e-12, "{kind}: {w}");
        assert!((1..=6).contains(&w["leg"].as_u64().unwrap()));
        assert!(w["t"].as_f64().unwrap() >= 0.0);
    }
    // No separate U-joint angle limits on the chapter robot: not reported.
    assert!(j.get("base_angle_first").is_none());
    let i = &s["check"]["interference"];
    assert_eq!(i["value"], i["margin"]);
    let pair = i["pair"].as_array().unwrap();
    // Leg 1 carries no radius on the chapter robot (see the README), so never in a pair.
    assert!(
        pair.iter().all(|p| (2..=6).contains(&p.as_u64().unwrap())),
        "{i}"
    );
}

#[test]
fn ends_outside_the_machine_limits_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    // At the start leg 1 is 30.5 deg from its neutral direction; allow 20.
    let mut tight = chapter();
    tight["legs"][0]["base_joint"]["max_bend"] = 0.35.into();
    // Fat legs: legs 4 and 5 are 35 mm apart at the ends (axes); radii of 20 mm overlap.
    let mut fat = chapter();
    for k in 1..6 {
        fat["legs"][k]["lower"]["radius"] = 0.02.into();
        fat["legs"][k]["upper"]["radius"] = 0.02.into();
    }
    let mut no_neutral = chapter();
    no_neutral["legs"][2]["platform_joint"]
        .as_object_mut()
        .unwrap()
        .remove("neutral");
    let cases = [
        (tight, "task field `start`: leg 1: joint angle 0.5"),
        (fat, "interfere: their capsules overlap"),
        (
            no_neutral,
            "legs[2].platform_joint.max_cone: a joint limit needs the joint's `neutral`",
        ),
    ];
    for (k, (robot, expected)) in cases.iter().enumerate() {
        let sub = dir.path().join(format!("c{k}"));
        std::fs::create_dir_all(&sub).unwrap();
        let task = task_on(&sub, robot);
        let out = sub.join("out");
        let o = plan(&task, &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "case {k}: {err}");
        assert!(
            err.contains(expected),
            "case {k}: `{err}` should contain `{expected}`"
        );
        assert!(!out.exists(), "case {k}: nothing may be written");
    }
}

/// A path pushed through a joint limit or through another leg is penalised at the nodes
/// and refused by the dense check, naming the limit.
#[test]
fn paths_through_a_joint_limit_or_a_leg_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut robot = chapter();
    // Every leg with a radius: the straight path makes legs 1 and 3 pass through each
    // other (their lines' orientation flips between the ends).
    robot["legs"][0]["lower"]["radius"] = 0.006.into();
    robot["legs"][0]["upper"]["radius"] = 0.006.into();
    let task = task_on(dir.path(), &robot);
    let t = Task::from_file(&task).unwrap();
    let r = dynamics::Robot::from_file(&t.robot).unwrap();
    let p = Problem::new(t, r).unwrap();
    let straight = p.straight_line_guess();
    let e = p.evaluate(&straight);
    assert!(e.violations.interference > 0 && e.penalty > 0.0, "{e:?}");
    let (rows, failed) = planner::sample(&p, &straight, 2001);
    let c = planner::check(&p, &rows, failed);
    assert!(!c.feasible);
    let i = c.interference.unwrap();
    assert_eq!(i.pair, [1, 3]);
    assert!(i.value < 0.0);
    assert!(
        c.violations
            .iter()
            .any(|v| v.starts_with("legs 1 and 3 interfere")),
        "{:?}",
        c.violations
    );
    // A detour 0.6 m to -y bends leg 1's base joint to 66 deg, past its 55.
    let high: Vec<f64> = straight
        .chunks(3)
        .flat_map(|c| [c[0], c[1] - 0.6, c[2]])
        .collect();
    let e = p.evaluate(&high);
    assert!(e.violations.joints > 0, "{e:?}");
    let (rows, failed) = planner::sample(&p, &high, 2001);
    let c = planner::check(&p, &rows, failed);
    let bend = c.joints.unwrap().base_bend.unwrap();
    assert!(
        bend.margin < 0.0 && bend.value > bend.limit,
        "{:?}",
        c.joints
    );
    assert!(
        c.violations
            .iter()
            .any(|v| v.starts_with("base joint bend")),
        "{:?}",
        c.violations
    );
}

/// The hexapod's shipped tasks plan feasibly at a CI-sized budget (20 × 80 instead of
/// 40 × 350), with the joint limits and the interference check active.
#[test]
fn shipped_hexapod_tasks_are_feasible() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["hexapod-translation", "hexapod-tilt", "hexapod-twist"] {
        let mut task: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(root().join(format!("data/tasks/{name}.json"))).unwrap(),
        )
        .unwrap();
        task["robot"] = root()
            .join("data/robots/hexapod.json")
            .display()
            .to_string()
            .into();
        task["optimizer"] = serde_json::json!({"particles": 20, "max_iterations": 80});
        let path = dir.path().join(format!("{name}.json"));
        std::fs::write(&path, task.to_string()).unwrap();
        let out = dir.path().join(name);
        let o = plan(&path, &out);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let s = summary(&out);
        assert_eq!(s["feasible"], true, "{name}: {s}");
        let j = &s["check"]["joints"];
        for kind in [
            "base_bend",
            "base_angle_first",
            "base_angle_second",
            "platform_cone",
        ] {
            assert!(
                j[kind]["margin"].as_f64().unwrap() >= 0.0,
                "{name} {kind}: {j}"
            );
        }
        assert!(s["check"]["interference"]["value"].as_f64().unwrap() > 0.0);
    }
}
