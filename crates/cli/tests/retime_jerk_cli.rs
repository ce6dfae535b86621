//! `stewart retime --jerk J` as a user runs it: a small `time` plan re-timed with a leg
//! jerk limit, checked on the written rows, against the bang-bang re-timing of the same
//! plan, and bad limits refused.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{assert_success, root, stderr, stewart, summary};

/// The leg jerk limit of the test, m/s³ (the documented example's; docs/log/planner.md "Jerk
/// limit" measures its price on the shipped `time` path at +2.5 %).
const J: f64 = 20.0;

/// Re-timing grid: 200 intervals (the default 1000 costs seconds per conic step in the
/// dev profile).
const GRID: &str = "200";

/// The shipped `time` task at a test budget (12 particles × 15 iterations, 401 rows) on
/// the chapter's no-spin robot: it has no actuator data, so no RMS slow-down enters the
/// re-timings (the jerk limit alone is tested) and no joint limits a small swarm cannot
/// keep. Planned into `dir/plan`; returns the task file and the plan directory.
fn plan(dir: &Path) -> (PathBuf, PathBuf) {
    let mut t: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/tasks/time.json")).unwrap(),
    )
    .unwrap();
    t["robot"] = root()
        .join("data/robots/chapter-no-spin.json")
        .to_str()
        .unwrap()
        .into();
    t["optimizer"] = serde_json::json!({"particles": 12, "max_iterations": 15});
    t["resolution"] = serde_json::json!({"check_samples": 401});
    let task = dir.join("time.json");
    std::fs::write(&task, t.to_string()).unwrap();
    let out = dir.join("plan");
    let st = stewart()
        .args([
            "plan",
            task.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--quiet", "--seed", "1"])
        .output()
        .unwrap();
    assert_success(&st);
    (task, out)
}

fn retime(task: &Path, plan: &Path, out: &Path, extra: &[&str]) -> Output {
    stewart()
        .args(["retime", plan.to_str().unwrap(), "--task"])
        .arg(task)
        .args(["--out", out.to_str().unwrap(), "--grid", GRID])
        .args(extra)
        .output()
        .unwrap()
}

/// `(t, [l̈_1..l̈_6])` of every row of `out/trajectory.csv`, by column name.
fn lddot_rows(out: &Path) -> Vec<(f64, [f64; 6])> {
    let mut rdr = csv::Reader::from_path(out.join("trajectory.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (t, l) = (
        col("t"),
        std::array::from_fn::<_, 6, _>(|i| col(&format!("lddot{}", i + 1))),
    );
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            let v = |k: usize| r[k].parse::<f64>().unwrap();
            (v(t), l.map(v))
        })
        .collect()
}

/// Largest `|Δl̈/Δt|` between neighbouring rows over the six legs (the mean jerk between
/// two rows).
fn row_jerk(rows: &[(f64, [f64; 6])]) -> f64 {
    rows.windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .flat_map(|w| (0..6).map(move |i| ((w[1].1[i] - w[0].1[i]) / (w[1].0 - w[0].0)).abs()))
        .fold(0.0, f64::max)
}

fn max_abs(v: &[f64; 6]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn jerk_limited_retime_keeps_the_limit_on_the_written_rows_and_costs_time() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan) = plan(dir.path());

    let bang_dir = dir.path().join("bang");
    let st = retime(&task, &plan, &bang_dir, &[]);
    assert_success(&st);
    let bang = summary(&bang_dir);
    let bang_rows = lddot_rows(&bang_dir);

    let jerk_dir = dir.path().join("jerk");
    let st = retime(&task, &plan, &jerk_dir, &["--jerk", &J.to_string()]);
    assert_success(&st);
    let s = summary(&jerk_dir);
    assert_eq!(s["feasible"], true, "{}", s["violations"]);
    let rows = lddot_rows(&jerk_dir);

    // The re-timing checks these same finite differences of its (exactly round-tripped)
    // rows against J and slows down until they pass; 1e-9 relative covers the rounding
    // of the division only.
    let rj = row_jerk(&rows);
    assert!(rj <= J * (1.0 + 1e-9), "rows' jerk {rj} above {J}");
    // The bang-bang rows jump: their row jerk is far above J (955 m/s³ on the shipped
    // plan at 391 Hz), so the check above can fail.
    let bj = row_jerk(&bang_rows);
    assert!(bj > 5.0 * J, "bang-bang rows' jerk only {bj}");

    // At rest at both ends with s̈ = 0 (constant path jerk in the rest intervals), so
    // l̈ = 0 at the first and last rows (1e-9 m/s², a millionth of lddot_max: rounding of
    // the inverse dynamics), and from there l̈ can only grow at the jerk limit:
    // |l̈(t)| ≤ J·min(t, t_f − t), summing the row steps checked above (same 1e-9
    // relative rounding, and 1e-12 m/s² absolute for l̈ ≈ 0 itself).
    let t_f = s["t_f"].as_f64().unwrap();
    let (first, last) = (rows.first().unwrap(), rows.last().unwrap());
    assert!(
        max_abs(&first.1) < 1e-9 && max_abs(&last.1) < 1e-9,
        "{:?} {:?}",
        first.1,
        last.1
    );
    let ramp_ok = |rows: &[(f64, [f64; 6])], t_f: f64| {
        rows.iter()
            .all(|(t, l)| max_abs(l) <= J * t.min(t_f - t).max(0.0) * (1.0 + 1e-9) + 1e-12)
    };
    assert!(ramp_ok(&rows, t_f));
    // The bang-bang timing leaves rest at its acceleration limit: l̈ reaches 0.44 m/s²
    // by the fourth row (6.5 ms, where J·t is 0.13 m/s²), so this check can fail.
    let t_bang = bang["t_f"].as_f64().unwrap();
    assert!(!ramp_ok(&bang_rows, t_bang));

    // The report.
    let j = &s["timing"]["jerk"];
    assert!(j.is_object(), "no timing.jerk in {s}");
    assert_eq!(j["limit"].as_f64(), Some(J));
    assert_eq!(j["t_f_after"].as_f64(), Some(t_f));
    assert_eq!(j["max_leg_jerk_rows"].as_f64(), Some(rj));
    assert!(j["iterations"].as_u64().unwrap() >= 1);
    assert!(bang["timing"]["jerk"].is_null());
    // The last row is the goal at rest at t_f.
    assert_eq!(last.0, t_f);

    // A jerk limit only removes timings: never faster than the bang-bang re-timing of
    // the same path on the same grid; not a different motion altogether either (+8.8 %
    // measured on this plan at 200 intervals, +2.5 % on the shipped plan's path at 1000).
    assert!(
        t_f >= t_bang,
        "jerk-limited {t_f} s below bang-bang {t_bang} s"
    );
    assert!(
        t_f <= 1.3 * t_bang,
        "jerk-limited {t_f} s against bang-bang {t_bang} s"
    );
}

#[test]
fn bad_jerk_limits_exit_non_zero_naming_jerk_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan) = plan(dir.path());
    // (arguments, the name the error must give). A negative number is a value, not a
    // flag (clap's `allow_negative_numbers`), so it reaches the range check too.
    for (k, (bad, name)) in [
        (vec!["--jerk", "-1"], "jerk"),
        (vec!["--jerk=-1"], "jerk"),
        (vec!["--jerk", "nan"], "jerk"),
        (vec!["--jerk", "NaN"], "jerk"),
        (vec!["--jerk", "0"], "jerk"),
        (vec!["--jerk", "inf"], "jerk"),
        (vec!["--jerk", "x"], "jerk"),
        (vec!["--jerk", "20", "--smooth", "0.05"], "jerk"),
        (vec!["--smooth", "-0.1"], "smooth"),
        (vec!["--rate", "-1"], "rate"),
    ]
    .iter()
    .enumerate()
    {
        let out = dir.path().join(format!("never-{k}"));
        let st = retime(&task, &plan, &out, bad);
        let err = stderr(&st);
        assert!(
            !st.status.success() && st.status.code().is_some(),
            "{bad:?}: exit {:?}",
            st.status
        );
        assert!(err.contains(name), "{bad:?}: {err}");
        assert!(!out.exists(), "{bad:?} wrote output");
    }
}
