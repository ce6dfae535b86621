//! `stewart view` and `stewart export-mjcf` as a user runs them: output written
//! atomically on success, exit 1 and nothing written on bad input.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{assert_success, root, small_plan, stderr};

fn stewart(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stewart"))
        .args(args)
        .output()
        .unwrap()
}

fn s(p: &Path) -> &std::ffi::OsStr {
    p.as_os_str()
}

fn os(x: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(x)
}

#[test]
fn view_writes_a_page_from_a_task_or_a_robot_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan) = small_plan(dir.path(), "chapter.json", 201);
    let out = dir.path().join("plan.html");
    let o = stewart(&[
        os("view"),
        s(&plan),
        os("--task"),
        s(&task),
        os("--out"),
        s(&out),
    ]);
    assert_success(&o);
    let page = std::fs::read_to_string(&out).unwrap();
    assert!(page.contains(r#""f_max":2500"#) && page.contains(r#""samples_total":201"#));

    // --robot alone: f_max comes from summary.json (max force + its margin).
    let out2 = dir.path().join("robot.html");
    let robot = root().join("data/robots/chapter.json");
    let o = stewart(&[
        os("view"),
        s(&plan),
        os("--robot"),
        s(&robot),
        os("--out"),
        s(&out2),
    ]);
    assert_success(&o);
    let page2 = std::fs::read_to_string(&out2).unwrap();
    let f_max = page2.split(r#""f_max":"#).nth(1).unwrap();
    let f_max: f64 = f_max[..f_max.find(',').unwrap()].parse().unwrap();
    // The summary's numbers are printed to ~17 digits; their sum is 2500 to rounding.
    assert!((f_max - 2500.0).abs() < 1e-9, "{f_max}");

    // Another robot than the plan's: refused, nothing written.
    let bad = dir.path().join("bad.html");
    let printed = root().join("data/robots/chapter-as-printed.json");
    let mut other: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&printed).unwrap()).unwrap();
    other["base_points"][0][0] = 0.7.into();
    let other_path = dir.path().join("other.json");
    std::fs::write(&other_path, other.to_string()).unwrap();
    let o = stewart(&[
        os("view"),
        s(&plan),
        os("--robot"),
        s(&other_path),
        os("--out"),
        s(&bad),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("does not match the plan: leg 1"),
        "{}",
        stderr(&o)
    );
    assert!(!bad.exists());

    // A plan directory without trajectory.csv names the file.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    std::fs::copy(plan.join("summary.json"), empty.join("summary.json")).unwrap();
    let o = stewart(&[
        os("view"),
        s(&empty),
        os("--task"),
        s(&task),
        os("--out"),
        s(&bad),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("trajectory.csv"), "{}", stderr(&o));
    assert!(!bad.exists());

    // A broken CSV cell names row and column (beside a summary written before the
    // trajectory record, so that the cell, not the checksum, is what fails).
    let broken = dir.path().join("broken");
    std::fs::create_dir(&broken).unwrap();
    std::fs::write(broken.join("summary.json"), "{}").unwrap();
    let text = std::fs::read_to_string(plan.join("trajectory.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<&str> = lines[3].split(',').collect();
    cells[2] = "oops";
    lines[3] = cells.join(",");
    std::fs::write(broken.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    let o = stewart(&[
        os("view"),
        s(&broken),
        os("--task"),
        s(&task),
        os("--out"),
        s(&bad),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("row 3, column `py`"), "{}", stderr(&o));

    // Neither --task nor --robot: a usage error.
    let o = stewart(&[os("view"), s(&plan), os("--out"), s(&bad)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.exists());
}

#[test]
fn export_mjcf_writes_xml_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let robot = root().join("data/robots/chapter.json");
    let out = dir.path().join("robot.xml");
    let o = stewart(&[os("export-mjcf"), s(&robot), os("--out"), s(&out)]);
    assert_success(&o);
    let xml = std::fs::read_to_string(&out).unwrap();
    assert!(xml.starts_with("<mujoco") && xml.trim_end().ends_with("</mujoco>"));
    // No task: no stroke or force ranges.
    assert!(!xml.contains("ctrlrange") && !xml.contains("range=\"-0.8"));

    let task = root().join("data/tasks/force-constant.json");
    let o = stewart(&[
        os("export-mjcf"),
        s(&robot),
        os("--task"),
        s(&task),
        os("--out"),
        s(&out),
    ]);
    assert_success(&o);
    let xml = std::fs::read_to_string(&out).unwrap();
    assert!(xml.contains(r#"ctrlrange="-2500 2500""#));
    assert!(xml.contains(r#"<body name="platform" pos="1.6 0.2 0.6""#));

    let o = stewart(&[
        os("export-mjcf"),
        s(&robot),
        os("--pose"),
        os("1.2,0.1,0.5,0.1,-0.05,0"),
        os("--out"),
        s(&out),
    ]);
    assert_success(&o);
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .contains(r#"pos="1.2 0.1 0.5""#)
    );

    // Bad robot: exit 1 naming the field, nothing written.
    let bad_out = dir.path().join("bad.xml");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&robot).unwrap()).unwrap();
    json["platform"]["mass"] = (-1.0).into();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, json.to_string()).unwrap();
    let o = stewart(&[os("export-mjcf"), s(&bad), os("--out"), s(&bad_out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("platform.mass"), "{}", stderr(&o));
    assert!(!bad_out.exists());

    // A pose with a leg along its universal joint's first axis: on the default mounting
    // (vertical first axes, the no-spin robot) leg 1 stands vertical above a_1 here.
    let vertical = root().join("data/robots/chapter-no-spin.json");
    let o = stewart(&[
        os("export-mjcf"),
        s(&vertical),
        os("--pose"),
        os("0.9,-0.2,1.1,0,0,0"),
        os("--out"),
        s(&bad_out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("legs[0]") && stderr(&o).contains("--pose"),
        "{}",
        stderr(&o)
    );
    assert!(!bad_out.exists());

    // Five numbers for --pose.
    let o = stewart(&[
        os("export-mjcf"),
        s(&robot),
        os("--pose"),
        os("1,2,3,4,5"),
        os("--out"),
        s(&bad_out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--pose: expected six"),
        "{}",
        stderr(&o)
    );
    assert!(!bad_out.exists());
}
