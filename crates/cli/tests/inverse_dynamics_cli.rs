//! `stewart inverse-dynamics` as a user runs it.

use std::path::{Path, PathBuf};
use std::process::Output;

use dynamics::Robot;
use dynamics::nalgebra::Vector6;
use planner::trajectory::{INPUT_COLUMNS, output_header};

mod common;
use common::{assert_success, root, stderr, stewart};

fn robot_path() -> PathBuf {
    root().join("data/robots/chapter-as-printed.json")
}

/// `stewart inverse-dynamics --robot <printed robot> --trajectory INPUT --out OUT`.
fn inverse_dynamics(input: &Path, out: &Path) -> Output {
    stewart()
        .args(["inverse-dynamics", "--robot"])
        .arg(robot_path())
        .arg("--trajectory")
        .arg(input)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// A smooth motion around a well-conditioned pose, with exact derivatives.
fn state(t: f64) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    let c = Vector6::new(1.2, 0.15, 0.5, 0.05, -0.05, 0.1);
    let a = Vector6::new(0.1, -0.05, 0.04, 0.05, 0.03, -0.04);
    let w = 1.3;
    (
        c + a * (w * t).sin(),
        a * (w * (w * t).cos()),
        a * (-w * w * (w * t).sin()),
    )
}

fn write_input(dir: &Path, rows: usize) -> PathBuf {
    let mut text = INPUT_COLUMNS.join(",") + "\n";
    for k in 0..rows {
        let t = k as f64 * 0.1;
        let (x, xd, xdd) = state(t);
        let cells: Vec<String> = std::iter::once(t)
            .chain(x.iter().copied())
            .chain(xd.iter().copied())
            .chain(xdd.iter().copied())
            .map(|v| format!("{v}"))
            .collect();
        text += &(cells.join(",") + "\n");
    }
    let p = dir.join("in.csv");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn forces_match_the_library_and_columns_are_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_input(dir.path(), 11);
    let out = dir.path().join("out.csv");
    let o = inverse_dynamics(&input, &out);
    assert_success(&o);
    let robot = Robot::from_file(robot_path()).unwrap();
    let mut rdr = csv::Reader::from_path(&out).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, output_header());
    assert_eq!(header.len(), 19 + 24 + 1);
    let mut n = 0;
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec.unwrap();
        let v: Vec<f64> = rec.iter().map(|c| c.parse().unwrap()).collect();
        let (x, xd, xdd) = state(k as f64 * 0.1);
        let id = robot.inverse_dynamics(&x, &xd, &xdd).unwrap();
        // Written with shortest round-trip formatting: the parsed values are bit-identical.
        for i in 0..6 {
            assert_eq!(v[19 + i], id.lengths[i]);
            assert_eq!(v[25 + i], id.rates[i]);
            assert_eq!(v[31 + i], id.accelerations[i]);
            assert_eq!(v[37 + i], id.forces[i]);
        }
        assert_eq!(v[43], id.det_jacobian);
        n += 1;
    }
    assert_eq!(n, 11);
}

#[test]
fn bad_input_names_the_problem_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(write_input(dir.path(), 3)).unwrap();
    let cases = [
        (good.replacen("vtheta", "vthet", 1), "header"),
        (
            good.replace("\n0.1,", "\n0.1x,"),
            "row 2 (line 3), column `t`",
        ),
        // A pose with a vertical, zero-length leg: platform joint 1 on base joint 1.
        (
            good.clone() + "0.3,0.3,0.2,-0.1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n",
            "row 4",
        ),
        (INPUT_COLUMNS.join(",") + "\n", "no data rows"),
    ];
    for (text, expected) in cases {
        let input = dir.path().join("bad.csv");
        std::fs::write(&input, text).unwrap();
        let out = dir.path().join("never.csv");
        let o = inverse_dynamics(&input, &out);
        let err = stderr(&o);
        assert!(!o.status.success(), "{expected}");
        assert!(
            err.contains(expected),
            "stderr `{err}` should contain `{expected}`"
        );
        assert!(!out.exists(), "nothing may be written on error");
    }
    let o = stewart()
        .args([
            "inverse-dynamics",
            "--robot",
            "/nonexistent.json",
            "--trajectory",
        ])
        .arg(dir.path().join("bad.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("/nonexistent.json"));
}

#[test]
fn a_leg_along_its_joint_axis_names_row_and_leg_once() {
    // Printed robot: a_4 = (0.3, 0.4, 0), b_4 = (0.2, 0.1, 0.1); with p = (0.1, 0.3, 0.5)
    // and zero orientation leg 4 points straight up, along its U-joint's first axis.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    let zeros = ["0"; 12].join(",");
    let text = format!(
        "{}\n0,1.2,0.15,0.5,0,0,0,{zeros}\n0.1,0.1,0.3,0.5,0,0,0,{zeros}\n",
        INPUT_COLUMNS.join(",")
    );
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("out.csv");
    let o = inverse_dynamics(&input, &out);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("row 2"), "{err}");
    assert_eq!(err.matches("leg 4").count(), 1, "{err}");
    assert!(!out.exists());
}
