//! `stewart export` as a user runs it: each format read back and compared with the plan
//! evaluated at the samples, the last sample at `t_f`, the units, and bad input refused
//! with nothing written.

use std::path::Path;
use std::process::Output;

use planner::retime::PlanSummary;

mod common;
use common::{small_plan, stderr, stewart, summary};

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn run(args: &[&str]) -> Output {
    stewart().args(args).output().unwrap()
}

fn export(
    plan: &Path,
    task: &Path,
    format: &str,
    rate: &str,
    out: &Path,
    extra: &[&str],
) -> Output {
    let mut args = vec![
        "export",
        p(plan),
        "--task",
        p(task),
        "--format",
        format,
        "--rate",
        rate,
        "--out",
        p(out),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// The CSV's header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let header = rdr.headers().unwrap().iter().map(str::to_string).collect();
    let rows = rdr
        .records()
        .map(|r| r.unwrap().iter().map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The plan's own numbers at `t`: the uniform clock's spline and the inverse dynamics,
/// in the CSV's order (t, pose, rates, accelerations, l, ldot, lddot, f).
fn planned_row(problem: &planner::Problem, plan: &PlanSummary, t: f64) -> Vec<f64> {
    let spline = problem.spline(&plan.decision);
    let d = problem.dim();
    let (mut q, mut v, mut a) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
    spline.position(t, &mut q).unwrap();
    spline.velocity(t, &mut v).unwrap();
    spline.acceleration(t, &mut a).unwrap();
    let (x, xd, xdd) = problem.task_state(&q, &v, &a);
    let id = problem.robot().inverse_dynamics(&x, &xd, &xdd).unwrap();
    std::iter::once(t)
        .chain(x.iter().copied())
        .chain(xd.iter().copied())
        .chain(xdd.iter().copied())
        .chain(id.lengths.iter().copied())
        .chain(id.rates.iter().copied())
        .chain(id.accelerations.iter().copied())
        .chain(id.forces.iter().copied())
        .collect()
}

#[test]
fn the_csv_is_the_plan_evaluated_at_its_instants_in_either_units() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan_dir) = small_plan(dir.path(), "chapter-no-spin.json", 201);
    let problem = planner::load(&task).unwrap();
    let s = summary(&plan_dir);
    let plan = PlanSummary::from_json(&problem, &s).unwrap();
    let out = dir.path().join("si.csv");
    let o = export(&plan_dir, &task, "csv", "37", &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("exact: uniform clock"));
    let (header, rows) = read_csv(&out);
    assert_eq!(header.len(), 43);
    assert_eq!(
        header[..8],
        [
            "t_s",
            "px_m",
            "py_m",
            "pz_m",
            "psi_rad",
            "theta_rad",
            "phi_rad",
            "vpx_m_s"
        ]
    );
    assert_eq!(
        [
            &header[13],
            &header[19],
            &header[25],
            &header[31],
            &header[37]
        ],
        ["apx_m_s2", "l1_m", "ldot1_m_s", "lddot1_m_s2", "f1_N"]
    );
    // 20 s at 37 Hz: k/37 for k = 0..740, the last one t_f = 20 s itself (a t_f between
    // two instants is added as a last row: resample.rs's unit test, and the re-timed plan
    // below).
    assert_eq!(rows.len(), 741);
    let t_f = s["t_f"].as_f64().unwrap();
    assert_eq!(rows[740][0], t_f, "the last sample is t_f exactly");
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k as f64 / 37.0);
        // The export evaluates the same spline and model at the same t, and writes
        // shortest round-trip numbers: equal to the bit, no tolerance needed.
        assert_eq!(*row, planned_row(&problem, &plan, row[0]), "row {k}");
    }
    // mm and degrees: the same samples converted (lengths × 1000, angles to degrees; both
    // are one rounding of the SI value, as in the test, so again equal to the bit).
    let mm = dir.path().join("mm.csv");
    let o = export(&plan_dir, &task, "csv", "37", &mm, &["--units", "mm-deg"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (mm_header, mm_rows) = read_csv(&mm);
    assert_eq!(
        [
            &mm_header[1],
            &mm_header[4],
            &mm_header[10],
            &mm_header[16],
            &mm_header[19]
        ],
        ["px_mm", "psi_deg", "vpsi_deg_s", "apsi_deg_s2", "l1_mm"]
    );
    for (si, mm) in rows.iter().zip(&mm_rows) {
        for c in 0..43 {
            let want = match c {
                0 | 37.. => si[c],
                c if (1..19).contains(&c) && (c - 1) % 6 >= 3 => si[c].to_degrees(),
                _ => si[c] * 1e3,
            };
            assert_eq!(mm[c], want, "column {}", mm_header[c]);
        }
    }
}

/// A ROS time as seconds.
fn seconds(t: &serde_json::Value) -> f64 {
    t["sec"].as_f64().unwrap() + 1e-9 * t["nanosec"].as_f64().unwrap()
}

#[test]
fn ros_json_and_yaml_hold_the_legs_and_the_task_coordinates_of_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan_dir) = small_plan(dir.path(), "chapter-no-spin.json", 201);
    let t_f = summary(&plan_dir)["t_f"].as_f64().unwrap();
    let csv_path = dir.path().join("e.csv");
    let o = export(&plan_dir, &task, "csv", "10", &csv_path, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, rows) = read_csv(&csv_path);
    let json_path = dir.path().join("e.json");
    let o = export(&plan_dir, &task, "ros-json", "10", &json_path, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(doc["t_f"].as_f64(), Some(t_f));
    assert_eq!(doc["rate_hz"].as_f64(), Some(10.0));
    let names = |m: &serde_json::Value| -> Vec<String> {
        serde_json::from_value(m["joint_names"].clone()).unwrap()
    };
    assert_eq!(
        names(&doc["legs"]),
        ["leg1", "leg2", "leg3", "leg4", "leg5", "leg6"]
    );
    assert_eq!(
        names(&doc["task"]),
        ["px", "py", "pz", "psi", "theta", "phi"]
    );
    let nums = |v: &serde_json::Value| -> Vec<f64> { serde_json::from_value(v.clone()).unwrap() };
    for (which, cols, effort) in [("legs", 19, Some(37)), ("task", 1, None)] {
        let points = doc[which]["points"].as_array().unwrap();
        assert_eq!(points.len(), rows.len());
        for (pt, row) in points.iter().zip(&rows) {
            assert_eq!(nums(&pt["positions"]), row[cols..cols + 6]);
            assert_eq!(nums(&pt["velocities"]), row[cols + 6..cols + 12]);
            assert_eq!(nums(&pt["accelerations"]), row[cols + 12..cols + 18]);
            let e = nums(&pt["effort"]);
            match effort {
                Some(c) => assert_eq!(e, row[c..c + 6]),
                None => assert!(e.is_empty()),
            }
            // Rounded to the nanosecond: within 0.5 ns plus the sum's rounding (1e-15 s
            // at 20 s).
            assert!((seconds(&pt["time_from_start"]) - row[0]).abs() <= 0.5e-9 + 1e-14);
        }
        let last = &points.last().unwrap()["time_from_start"];
        assert_eq!(
            (last["sec"].as_u64(), last["nanosec"].as_u64()),
            (Some(20), Some(0))
        );
    }
    // YAML: two documents, the same messages.
    let yaml_path = dir.path().join("e.yaml");
    let o = export(&plan_dir, &task, "ros-yaml", "10", &yaml_path, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&yaml_path).unwrap();
    let docs: Vec<serde_json::Value> = serde_norway::Deserializer::from_str(&text)
        .map(|d| serde::Deserialize::deserialize(d).unwrap())
        .collect();
    assert_eq!(docs.len(), 2);
    assert_eq!(docs[0], doc["legs"]);
    assert_eq!(docs[1], doc["task"]);
}

#[test]
fn bad_rates_units_and_damaged_plans_are_refused_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan_dir) = small_plan(dir.path(), "chapter-no-spin.json", 201);
    let out = dir.path().join("never.csv");
    for rate in ["0", "-3", "nan", "inf", "1e12"] {
        let o = export(&plan_dir, &task, "csv", rate, &out, &[]);
        assert_eq!(o.status.code(), Some(1), "{rate}: {}", stderr(&o));
        assert!(stderr(&o).contains("--rate"), "{rate}: {}", stderr(&o));
        assert!(!out.exists());
    }
    let o = export(
        &plan_dir,
        &task,
        "ros-json",
        "10",
        &out,
        &["--units", "mm-deg"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("SI"), "{}", stderr(&o));
    let cut = dir.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    std::fs::copy(plan_dir.join("summary.json"), cut.join("summary.json")).unwrap();
    let csv = std::fs::read(plan_dir.join("trajectory.csv")).unwrap();
    std::fs::write(cut.join("trajectory.csv"), &csv[..5000]).unwrap();
    let o = export(&cut, &task, "csv", "10", &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("possibly truncated"), "{}", stderr(&o));
    assert!(!out.exists());
    // task.json, plan, cut: no temporary file left beside --out.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn a_retimed_plan_is_sampled_at_its_own_timing_exactly_or_else_interpolated() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan_dir) = small_plan(dir.path(), "chapter-no-spin.json", 201);
    let retimed = dir.path().join("retimed");
    let o = run(&[
        "retime",
        p(&plan_dir),
        "--task",
        p(&task),
        "--out",
        p(&retimed),
        "--grid",
        "100",
        "--rate",
        "50",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    // At the re-timing's own rate the samples are its rows, to the bit.
    let out = dir.path().join("own.csv");
    let o = export(&retimed, &task, "csv", "50", &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("re-timing reproduced"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let (_, own) = read_csv(&out);
    let (plan_header, plan_rows) = read_csv(&retimed.join("trajectory.csv"));
    assert_eq!(own.len(), plan_rows.len());
    let col = |name: &str| plan_header.iter().position(|h| h == name).unwrap();
    for (e, r) in own.iter().zip(&plan_rows) {
        let mut want: Vec<f64> = (0..19).map(|c| r[c]).collect();
        for prefix in ["l", "ldot", "lddot", "f"] {
            want.extend((1..=6).map(|i| r[col(&format!("{prefix}{i}"))]));
        }
        assert_eq!(*e, want);
    }
    let t_f = summary(&retimed)["t_f"].as_f64().unwrap();
    let exact_out = dir.path().join("exact.csv");
    let o = export(&retimed, &task, "csv", "1000", &exact_out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, exact) = read_csv(&exact_out);
    assert_eq!(exact.last().unwrap()[0], t_f);

    // Without `source_plan` the timing is not known to be a re-timing's: the rows are
    // interpolated (said on stderr), and close to the exact samples.
    let mut s = summary(&retimed);
    s.as_object_mut().unwrap().remove("source_plan");
    std::fs::write(retimed.join("summary.json"), s.to_string()).unwrap();
    let interp_out = dir.path().join("interp.csv");
    let o = export(&retimed, &task, "csv", "1000", &interp_out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("interpolated"), "{}", stderr(&o));
    let (_, interp) = read_csv(&interp_out);
    assert_eq!(interp.len(), exact.len());
    let worst = |cols: std::ops::Range<usize>| {
        interp
            .iter()
            .zip(&exact)
            .flat_map(|(a, b)| cols.clone().map(move |c| (a[c] - b[c]).abs()))
            .fold(0.0, f64::max)
    };
    let (dx, dl) = (worst(1..4), worst(19..25));
    // Rows h = 20 ms apart: where ẍ is smooth the quintic's error is O(h⁶), far below a
    // micrometre; across a bang-bang switch of s̈ it is of order h²·Δẍ/8 = 5e-5 s²·Δẍ.
    // The bound is that for jumps Δẍ up to 20 m/s² (measured on this plan: 1.8e-6 m in
    // the pose, 2.4e-6 m in the legs; docs/guide.md).
    assert!(
        dx < 1e-3 && dl < 1e-3,
        "position error {dx} m, leg error {dl} m"
    );
    eprintln!(
        "interpolation error: pose {dx:.3e} m, legs {dl:.3e} m, rates {:.3e} m/s, \
         accelerations {:.3e} m/s^2, leg accelerations {:.3e} m/s^2",
        worst(7..10),
        worst(13..16),
        worst(31..37)
    );
}
