//! `stewart fk` as a user runs it: the pose of the lengths of a known pose, in text and
//! JSON; exit 1 naming the option for bad values and unreachable lengths, exit 2 for a
//! missing option.

use std::process::Output;

use dynamics::nalgebra::Vector6;

mod common;
use common::{assert_success, root, stderr, stewart};

fn hexapod() -> String {
    root()
        .join("data/robots/hexapod.json")
        .display()
        .to_string()
}

/// Comma-separated, each number in the text that reads back to the same f64.
fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn fk(args: &[&str]) -> Output {
    stewart()
        .arg("fk")
        .arg(hexapod())
        .args(args)
        .output()
        .unwrap()
}

/// A pose of the hexapod and its leg lengths (by the library's inverse kinematics).
fn pose_and_lengths() -> (Vector6<f64>, Vector6<f64>) {
    let robot = dynamics::Robot::from_file(hexapod()).unwrap();
    let x = Vector6::new(0.01, -0.02, 0.98, 0.05, -0.03, 0.02);
    (x, robot.kinematics(&x).unwrap().lengths())
}

const NEAR: &str = "0,0,0.97,0,0,0";

#[test]
fn fk_recovers_the_pose_of_its_lengths() {
    let (x, l) = pose_and_lengths();
    let o = fk(&["--lengths", &list(l.as_slice()), "--near", NEAR, "--json"]);
    assert_success(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pose: Vec<f64> = serde_json::from_value(v["pose"].clone()).unwrap();
    // The JSON numbers read back exactly; the solve is to round-off (1e-10, the
    // library's round-trip bound).
    assert!((Vector6::from_vec(pose) - x).amax() <= 1e-10, "{v}");
    assert!(v["residual"].as_f64().unwrap() <= dynamics::FK_TOLERANCE);
    assert!(v["iterations"].as_u64().unwrap() >= 1);
    assert!(
        v["det_jacobian"].as_f64().unwrap() < 0.0,
        "the hexapod's sign: {v}"
    );

    let o = fk(&["--lengths", &list(l.as_slice()), "--near", NEAR]);
    assert_success(&o);
    let text = String::from_utf8(o.stdout).unwrap();
    for part in [
        "pose: px ",
        " m, ",
        "psi ",
        " rad",
        "residual: ",
        "iterations: ",
        "det(Jacob): ",
    ] {
        assert!(text.contains(part), "{part:?} not in\n{text}");
    }
}

#[test]
fn bad_values_exit_1_naming_the_option_and_the_problem() {
    let (_, l) = pose_and_lengths();
    let good = list(l.as_slice());
    let five = list(&l.as_slice()[..5]);
    let mut negative = l;
    negative[1] = -1.0;
    let negative = list(negative.as_slice());
    let mut nan = l;
    nan[3] = f64::NAN;
    let nan = list(nan.as_slice());
    let cases: [(&[&str], &[&str]); 6] = [
        (
            &["--lengths", &five, "--near", NEAR],
            &["--lengths", "expected 6 leg lengths", "got 5"],
        ),
        (
            &["--lengths", &negative, "--near", NEAR],
            &["--lengths", "leg 2", "must be positive"],
        ),
        (
            &["--lengths", &nan, "--near", NEAR],
            &["--lengths", "leg 4", "not finite"],
        ),
        (
            &["--lengths", &good, "--near", "0,0,0.97,0,NaN,0"],
            &["--near", "theta", "not finite"],
        ),
        (
            &["--lengths", &good, "--near", "0,0,0.97,0,0"],
            &["--near", "expected six numbers", "got 5"],
        ),
        // One leg far shorter than the others: no pose has these lengths.
        (
            &["--lengths", "0.3,1.04,1.04,1.04,1.04,1.04", "--near", NEAR],
            &["--lengths from --near", "did not converge"],
        ),
    ];
    for (args, parts) in cases {
        let o = fk(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
        let err = stderr(&o);
        for part in parts {
            assert!(err.contains(part), "{args:?}: {part:?} not in {err}");
        }
    }
}

#[test]
fn a_missing_option_is_a_usage_error() {
    let (_, l) = pose_and_lengths();
    let o = fk(&["--lengths", &list(l.as_slice())]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--near"));
    let o = fk(&["--near", NEAR]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--lengths"));
}
