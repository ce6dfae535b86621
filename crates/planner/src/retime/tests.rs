//! Tests of the re-timing on one fixture path (`time_problem`, `curved`): the coefficients,
//! the dense and interval checks, the options, the summaries, the RMS and jerk stages.
//! One file of ~620 lines because they share that fixture; the RMS family's own tests are
//! in `rms_tests.rs`.

use super::*;
use crate::model::problem::Problem;
use crate::model::problem::path::{path_of, path_point};
use crate::retime::sampling::state;
use crate::retime::solve::{RmsStage, retime_with};
use task::Task;

/// The shipped `time` task on the robot the fixture path below was planned on: the
/// chapter's no-spin robot (`chapter-no-spin.json`, no joint limits). On the exact
/// machine of `chapter.json` that path bends leg 4's joints past their 55° limit, which
/// re-timing cannot repair.
fn time_problem() -> Problem {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut task = Task::from_file(root.join("tasks/time.json")).unwrap();
    task.robot = root.join("robots/chapter-no-spin.json");
    let robot = dynamics::Robot::from_file(&task.robot).unwrap();
    Problem::new(task, robot).unwrap()
}

/// The path of the shipped `time` plan (`stewart plan data/tasks/time.json --seed 1`, its
/// free control points and `t_f` from summary.json): a feasible path (the straight line
/// is not: its static forces reach 1e5 N near a singularity).
fn curved(_problem: &Problem) -> Vec<f64> {
    vec![
        0.9981470646960399,
        0.7949785912251642,
        0.3583821123972552,
        0.47849020509944823,
        0.7134076507720981,
        0.47426981873543017,
        4.376875774199198,
    ]
}

#[test]
fn forces_are_affine_in_sddot_and_sdot_squared() {
    let problem = time_problem();
    let decision = curved(&problem);
    let path = path_of(&problem, &decision);
    let mut buf = [vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]];
    for &s in &[0.0, 0.013, 0.31, 0.5, 0.77, 0.999, 1.0] {
        let pt = path_point(&problem, &path, s, &mut buf).unwrap();
        for &(sd, sdd) in &[(0.3, -1.7), (1.9, 0.4), (0.0, 2.5), (2.2, 0.0)] {
            let st = topp::PathState { s, sd, sdd };
            let (x, xd, xdd) = state(&problem, &path, st, &mut buf);
            let id = problem.robot().inverse_dynamics(&x, &xd, &xdd).unwrap();
            let f = pt.a * sdd + pt.b * (sd * sd) + pt.at_rest.forces;
            // 1e-9 of the force scale: the three calls and the direct one differ only by
            // rounding of sums of ~1e3 N terms.
            let scale = id.forces.amax().max(1.0);
            assert!(
                (id.forces - f).amax() < 1e-9 * scale,
                "s {s}: {} vs {}",
                id.forces,
                f
            );
            assert!((id.rates - pt.dl * sd).amax() < 1e-12 * (1.0 + id.rates.amax()));
            let ldd = pt.dl * sdd + pt.ddl * (sd * sd);
            assert!((id.accelerations - ldd).amax() < 1e-10 * (1.0 + ldd.amax()));
        }
    }
}

#[test]
fn retimed_path_passes_the_dense_check_and_its_intervals() {
    let problem = time_problem();
    let decision = curved(&problem);
    let opts = RetimeOptions {
        grid: 400,
        rate_hz: 500.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    let r = retime(&problem, &decision, &opts).unwrap();
    assert!(r.check.feasible, "{:?}", r.check.violations);
    for ratio in [
        r.interval_check.ldot_ratio,
        r.interval_check.lddot_ratio,
        r.interval_check.f_ratio,
    ] {
        assert!(ratio <= 1.0, "{:?}", r.interval_check);
    }
    // Time-optimal: some limit is active (within the margin plus the grid's slack).
    let ic = r.interval_check;
    assert!(
        ic.ldot_ratio.max(ic.lddot_ratio).max(ic.f_ratio) > 0.99,
        "{ic:?}"
    );
    // Rows uniform at the rate, ending at rest at the total time.
    let t = &r.rows;
    assert!((t[1].row.t - t[0].row.t - 1.0 / 500.0).abs() < 1e-12);
    let last = t.last().unwrap();
    assert_eq!(last.row.t, r.solution.total_time);
    assert!(last.row.xd.amax() < 1e-9, "{}", last.row.xd);
}

#[test]
fn refinement_removes_the_overshoot_inside_intervals() {
    // Without a margin the uniform 400-interval grid overshoots l̈ inside the intervals
    // near the rest end (measured 2.1 % at s = 0.991); halving them removes it.
    let problem = time_problem();
    let decision = curved(&problem);
    let opts = RetimeOptions {
        grid: 400,
        rate_hz: 500.0,
        margin: 0.0,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    let r = retime(&problem, &decision, &opts).unwrap();
    assert!(r.refinements > 0);
    let ic = r.interval_check;
    let worst = ic.ldot_ratio.max(ic.lddot_ratio).max(ic.f_ratio);
    // From 2 % to below 1e-6: with the nodes exactly at the limit, eight halvings leave
    // curvature errors of (Δ/256)² size (measured 3.2e-7); the default margin absorbs them.
    assert!(worst <= 1.0 + 1e-6, "{ic:?}");
}

#[test]
fn bad_options_are_named() {
    let problem = time_problem();
    let d = problem.straight_line_guess();
    let bad = RetimeOptions {
        grid: 1,
        rate_hz: 100.0,
        margin: 0.0,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    assert!(
        retime(&problem, &d, &bad)
            .unwrap_err()
            .to_string()
            .starts_with("grid")
    );
    let bad = RetimeOptions {
        grid: 10,
        rate_hz: 0.0,
        margin: 0.0,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    assert!(
        retime(&problem, &d, &bad)
            .unwrap_err()
            .to_string()
            .starts_with("rate")
    );
    // Sizes that cannot fit in memory: refused before any allocation (the grid) or before
    // sampling (the rows: the travel time is known after the solve).
    let huge_grid = RetimeOptions {
        grid: MAX_RETIME_GRID + 1,
        rate_hz: 100.0,
        ..bad
    };
    let e = retime(&problem, &d, &huge_grid).unwrap_err().to_string();
    assert!(e.starts_with("grid: at most 1000000"), "{e}");
    let huge_rate = RetimeOptions {
        grid: 50,
        rate_hz: 1e12,
        ..bad
    };
    let e = retime(&problem, &curved(&problem), &huge_rate)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("rate: ") && e.contains("memory limit"), "{e}");
}

#[test]
fn slowed_timing_scales_time_rates_and_accelerations() {
    let problem = time_problem();
    let decision = curved(&problem);
    let opts = |slowdown| RetimeOptions {
        grid: 200,
        rate_hz: 500.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown,
        smooth: None,
        jerk: None,
    };
    let fast = retime(&problem, &decision, &opts(1.0)).unwrap();
    let slow = retime(&problem, &decision, &opts(2.0)).unwrap();
    let t = fast.solution.total_time;
    assert_eq!(slow.rows.last().unwrap().row.t, 2.0 * t);
    assert!(slow.check.feasible);
    // l̇ scales by 1/κ and l̈ by 1/κ² at the same s, and the optimal timing keeps the
    // limits (0.8 m/s, 1 m/s²) everywhere; 1e-6 relative covers the sub-sampling.
    assert!(slow.check.max_ldot.value <= 0.8 / 2.0 * (1.0 + 1e-6));
    assert!(slow.check.max_lddot.value <= 1.0 / 4.0 * (1.0 + 1e-6));
    // And they are not far below: the slowed timing is the same motion, slower.
    assert!(slow.check.max_ldot.value > 0.9 * fast.check.max_ldot.value / 2.0);
    let bad = retime(&problem, &decision, &opts(0.5)).unwrap_err();
    assert!(bad.to_string().starts_with("slowdown"));
}

#[test]
fn smooth_option_is_feasible_slower_and_smoother_inside() {
    let problem = time_problem();
    let decision = curved(&problem);
    let opts = |smooth| RetimeOptions {
        grid: 300,
        rate_hz: 500.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth,
        jerk: None,
    };
    let opt = retime(&problem, &decision, &opts(None)).unwrap();
    let sm = retime(&problem, &decision, &opts(Some(0.05))).unwrap();
    assert!(sm.check.feasible, "{:?}", sm.check.violations);
    let rep = sm.smooth.unwrap();
    assert!(rep.kappa >= 1.0 && rep.t_smooth > opt.solution.total_time);
    assert_eq!(rep.t_optimal, opt.solution.total_time);
    // Largest step of l̈ between output rows in the middle 80 % of the motion: the
    // bang-bang optimum jumps by a good part of l̈_max (measured 0.71 m/s² on 1000
    // intervals), the smoothed timing by a few hundredths.
    let step = |r: &Retimed| {
        let t_end = r.rows.last().unwrap().row.t;
        r.rows
            .windows(2)
            .filter(|w| w[0].row.t > 0.1 * t_end && w[0].row.t < 0.9 * t_end)
            .map(|w| (w[1].id.accelerations - w[0].id.accelerations).amax())
            .fold(0.0, f64::max)
    };
    assert!(step(&opt) > 0.3, "{}", step(&opt));
    assert!(
        step(&sm) < 0.1 * step(&opt),
        "{} vs {}",
        step(&sm),
        step(&opt)
    );
    let bad = retime(&problem, &decision, &opts(Some(0.0))).unwrap_err();
    assert!(bad.to_string().starts_with("smooth"));
}

/// The `time` plan's summary (the fields a re-timing reads): its control points are the
/// task's start and goal, three times each, around the free points of [`curved`].
fn time_summary() -> serde_json::Value {
    serde_json::json!({
        "t_f": 4.376875774199198,
        "check": {"samples": 2001},
        "control_points": [
            [1.6, 0.2, 0.6, 0.0, 0.0, 0.0], [1.6, 0.2, 0.6, 0.0, 0.0, 0.0],
            [1.6, 0.2, 0.6, 0.0, 0.0, 0.0],
            [0.9981470646960399, 0.7949785912251642, 0.3583821123972552, 0.0, 0.0, 0.0],
            [0.47849020509944823, 0.7134076507720981, 0.47426981873543017, 0.0, 0.0, 0.0],
            [0.8, 0.1, 0.4, 0.0, 0.0, 0.0], [0.8, 0.1, 0.4, 0.0, 0.0, 0.0],
            [0.8, 0.1, 0.4, 0.0, 0.0, 0.0]
        ]
    })
}

#[test]
fn plan_summary_gives_the_decision_and_the_plans_rate() {
    let problem = time_problem();
    let plan = PlanSummary::from_json(&problem, &time_summary()).unwrap();
    // Free time: the free points' positions (the problem's dimension 3), then t_f.
    assert_eq!(plan.decision, curved(&problem));
    assert_eq!(plan.samples, 2001);
    assert_eq!(plan.rate_hz(), 2000.0 / 4.376875774199198);
    let options = plan.options(300, None, Some(0.1));
    assert_eq!(options.rate_hz, plan.rate_hz());
    assert_eq!((options.grid, options.smooth), (300, Some(0.1)));
    assert_eq!(plan.options(300, Some(250.0), None).rate_hz, 250.0);
    // A summary with `output_samples` (the rows written, since the key exists): the rate
    // follows the written rows, not the check's density.
    let mut s = time_summary();
    s["output_samples"] = serde_json::json!(501);
    let plan = PlanSummary::from_json(&problem, &s).unwrap();
    assert_eq!(plan.samples, 501);
    assert_eq!(plan.rate_hz(), 500.0 / 4.376875774199198);
    assert_eq!(plan.options(300, None, None).rate_hz, plan.rate_hz());
    s["output_samples"] = serde_json::json!("many");
    let e = PlanSummary::from_json(&problem, &s).unwrap_err();
    assert_eq!(e.field, "output_samples");
    // Without either: the task's written rows.
    let mut s = time_summary();
    s.as_object_mut().unwrap().remove("check");
    let plan = PlanSummary::from_json(&problem, &s).unwrap();
    assert_eq!(
        plan.samples,
        problem.task().resolution.output_samples as u64
    );
    assert_eq!(plan.samples, 2001);
}

#[test]
fn plan_summary_errors_name_the_field() {
    let problem = time_problem();
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 7] = [
        (|s| s["t_f"] = "long".into(), "t_f"),
        (|s| s["t_f"] = 0.0.into(), "t_f"),
        (
            |s| {
                s.as_object_mut().unwrap().remove("control_points");
            },
            "control_points",
        ),
        (
            |s| {
                s["control_points"].as_array_mut().unwrap().pop();
            },
            "control_points",
        ),
        (|s| s["control_points"][3][5] = "x".into(), "control_points"),
        (
            |s| s["control_points"][6][2] = 0.5.into(),
            "control_points[6]",
        ),
        (|s| s["check"]["samples"] = (-1).into(), "check.samples"),
    ];
    for (edit, field) in cases {
        let mut s = time_summary();
        edit(&mut s);
        let e = PlanSummary::from_json(&problem, &s).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(
            e.to_string()
                .starts_with(&format!("summary.json `{field}`: "))
        );
    }
}

#[test]
fn retime_summary_reports_the_plan_and_the_new_timing() {
    let problem = time_problem();
    let plan = PlanSummary::from_json(&problem, &time_summary()).unwrap();
    let options = plan.options(200, None, None);
    let retimed = retime(&problem, &plan.decision, &options).unwrap();
    let s = RetimeSummary::new(Some("out/time".into()), &plan, &options, &retimed);
    assert_eq!(s.source_plan.as_deref(), Some("out/time"));
    assert_eq!(s.timing.t_f_before, plan.t_f);
    assert_eq!(s.t_f, s.timing.t_f_after);
    assert!(s.t_f < plan.t_f, "{} vs {}", s.t_f, plan.t_f);
    assert_eq!(s.control_points, plan.control_points);
    assert_eq!(s.feasible, retimed.check.feasible);
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["timing"]["grid"], 200);
    let none = RetimeSummary::new(None, &plan, &options, &retimed);
    assert!(serde_json::to_value(&none).unwrap()["source_plan"].is_null());
}

#[test]
fn a_timing_above_the_rms_rating_is_slowed_just_enough_to_meet_it() {
    let options = RetimeOptions {
        grid: 300,
        rate_hz: 2000.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    // The exact machine (chapter.json, with actuator data) rated 3 % below the worst RMS
    // force of the path's time-optimal timing; its joint limits do not matter here (the
    // fixture path breaks them, so the check is not asserted feasible). A requested
    // slow-down (any, here a hair) keeps the RMS DP out: the uniform slow-down alone.
    let (rated, decision, _, rating) = rated_at(0.97, &options);
    let asked = RetimeOptions {
        slowdown: 1.0 + 1e-9,
        ..options
    };
    let slowed = retime(&rated, &decision, &asked).unwrap();
    assert!(slowed.thermal_slowdown > 1.0, "{}", slowed.thermal_slowdown);
    assert!(slowed.thermal.is_none());
    let a = slowed.check.actuator.as_ref().unwrap();
    // Met on the dense rows (the grid's trapezoid and the margin of 0.1 % differ from the
    // rows' trapezoid by far less than the margin), and not by a wide berth: 1 % of the
    // rating, the quadratic in 1/K² being solved exactly.
    let worst_slowed = a.rms_force_n.iter().copied().fold(0.0, f64::max);
    assert!(worst_slowed <= rating, "{worst_slowed} > {rating}");
    assert!(worst_slowed > 0.99 * rating, "{worst_slowed} vs {rating}");
    assert!(
        !slowed
            .check
            .violations
            .iter()
            .any(|v| v.starts_with("continuous_force")),
        "{:?}",
        slowed.check.violations
    );
    let t = slowed.rows.last().unwrap().row.t;
    assert!((t - slowed.solution.total_time * slowed.slowdown).abs() < 1e-9);
}

/// The fixture path on the exact machine (`chapter.json`) with its actuators rated at
/// `factor` times the worst leg RMS force of the path's time-optimal timing; returns the
/// rated problem, the decision, the time-optimal `t_f` and the rating.
pub(crate) fn rated_at(factor: f64, options: &RetimeOptions) -> (Problem, Vec<f64>, f64, f64) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut task = Task::from_file(root.join("tasks/time.json")).unwrap();
    task.robot = root.join("robots/chapter.json");
    let mut spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("robots/chapter.json")).unwrap())
            .unwrap();
    // Rated far above any force first: the unconstrained time optimum and its RMS.
    spec["actuator"]["continuous_force"] = serde_json::json!(1e6);
    let free = Problem::new(
        task.clone(),
        dynamics::Robot::from_json_str(&spec.to_string()).unwrap(),
    )
    .unwrap();
    let decision = curved(&free);
    let r = retime(&free, &decision, options).unwrap();
    let t_opt = r.solution.total_time;
    let worst = r
        .check
        .actuator
        .as_ref()
        .unwrap()
        .rms_force_n
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let rating = factor * worst;
    spec["actuator"]["continuous_force"] = serde_json::json!(rating);
    let robot = dynamics::Robot::from_json_str(&spec.to_string()).unwrap();
    (Problem::new(task, robot).unwrap(), decision, t_opt, rating)
}

pub(crate) fn small_options() -> RetimeOptions {
    RetimeOptions {
        grid: 200,
        rate_hz: 2000.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    }
}

#[test]
fn the_rms_dp_meets_a_binding_rating_and_beats_the_uniform_slow_down() {
    let options = small_options();
    let (problem, decision, _, rating) = rated_at(0.97, &options);
    let r = retime(&problem, &decision, &options).unwrap();
    let th = r.thermal.as_ref().expect("the rating binds");
    let t_dp = th.t_f_dp.expect("the DP found a timing");
    let t_cap = th.t_f_force_cap.expect("a force-capped timing meets 0.97");
    // The DP's family holds timings that are not uniform slow-downs: strictly faster.
    let t_slow = th.t_f_slowdown.expect("a uniform slow-down meets 0.97");
    assert!(t_dp < t_slow, "{t_dp} vs {t_slow}");
    // The faster of the DP and the force-capped family is kept (both pass the check).
    let (method, t_kept) = if t_dp <= t_cap {
        ("rms-constrained dynamic programming", t_dp)
    } else {
        ("force cap", t_cap)
    };
    assert_eq!(th.method, method);
    let t = r.rows.last().unwrap().row.t;
    assert!((t - t_kept).abs() < 1e-9, "{t} vs {t_kept}");
    // Met on the dense rows: the grid's trapezoid and the rows' differ by far less than
    // the 0.1 % margin the DP's rating is tightened by.
    let a = r.check.actuator.as_ref().unwrap();
    let worst = a.rms_force_n.iter().copied().fold(0.0, f64::max);
    assert!(worst <= rating, "{worst} > {rating}");
    assert!(
        !r.check
            .violations
            .iter()
            .any(|v| v.starts_with("continuous_force")),
        "{:?}",
        r.check.violations
    );
    let kept_feasible = if t_dp <= t_cap {
        th.dp_feasible
    } else {
        th.force_cap_feasible
    };
    assert_eq!(kept_feasible, Some(r.check.feasible));
}

#[test]
fn with_a_rating_that_barely_binds_the_rms_dp_is_the_time_optimum_up_to_its_levels() {
    let options = small_options();
    let (problem, decision, t_opt, _) = rated_at(0.999, &options);
    let r = retime(&problem, &decision, &options).unwrap();
    let th = r.thermal.as_ref().expect("the rating binds, by 0.1 %");
    let t_dp = th.t_f_dp.unwrap();
    // The optimum moves by about the binding amount (0.1 % RMS → well under 1 % in t);
    // the DP's 320 levels of ṡ² on this 200-interval grid quantise s̈ (rms_dp.rs), which
    // costs it a few per cent at 1000 intervals and 1.6 levels per interval on this path's
    // binding case (the last doubling there moved it 1.6 %); 3 % leaves room for both.
    assert!(t_dp < 1.03 * t_opt, "{t_dp} vs {t_opt}");
    assert!(
        t_dp >= t_opt * (1.0 - 1e-9),
        "{t_dp} faster than TOPP {t_opt}"
    );
}

#[test]
fn a_lower_rms_rating_never_gives_a_shorter_re_timing() {
    let options = small_options();
    let mut last = 0.0;
    for factor in [0.99, 0.97, 0.95] {
        let (problem, decision, _, rating) = rated_at(factor, &options);
        let r = retime(&problem, &decision, &options).unwrap();
        let t = r.solution.total_time * r.slowdown;
        let worst = r.check.actuator.as_ref().unwrap().rms_force_n;
        let worst = worst.iter().copied().fold(0.0, f64::max);
        assert!(worst <= rating, "{factor}: {worst} > {rating}");
        // The bisection stops ν within 2⁻¹⁰ of its range and the levels are discrete, so
        // the computed optimum may wobble by ~0.1 %; the steps of 3 % in the rating move
        // the time by several per cent, so 0.2 % cannot hide a reversal.
        assert!(t >= last * (1.0 - 2e-3), "{factor}: {t} < {last}");
        last = t;
    }
}

#[test]
fn jerk_limited_retiming_passes_the_dense_check_within_its_jerk_limit() {
    let problem = time_problem();
    let decision = curved(&problem);
    // 120 intervals keep the conic steps fast in a test build; 500 Hz rows.
    let opts = |jerk| RetimeOptions {
        grid: 120,
        rate_hz: 500.0,
        margin: DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: None,
        jerk,
    };
    let bang = retime(&problem, &decision, &opts(None)).unwrap();
    let mut last = bang.solution.total_time;
    for limit in [100.0, 20.0] {
        let r = retime(&problem, &decision, &opts(Some(limit))).unwrap();
        assert!(r.check.feasible, "J = {limit}: {:?}", r.check.violations);
        let rep = r.jerk.unwrap();
        let t = r.solution.total_time * r.slowdown;
        // Never faster than the bang-bang optimum on the same grid, and a tighter limit
        // never faster than a looser one (1e-5: the SCP's stopping tolerance).
        assert!(t >= bang.solution.total_time * (1.0 - 1e-5), "{t}");
        assert!(t >= last * (1.0 - 1e-5), "J = {limit}: {t} < {last}");
        last = t;
        assert!((rep.t_f_after - t).abs() < 1e-12 * t);
        assert!(rep.rows_slowdown >= 1.0 && rep.rows_slowdown < 1.1);
        // The rows' finite-difference jerk is the mean jerk between two rows, so at most
        // the largest jerk in between; the solve bounds it at the interval ends under
        // J·(1 − 2 %), which leaves the variation inside an interval its 2 %.
        let (rows_jerk, step) = jerk::row_jerk(&r.rows);
        assert_eq!(rows_jerk, rep.max_leg_jerk_rows);
        assert!(rows_jerk <= limit, "J = {limit}: rows reach {rows_jerk}");
        assert!(rep.max_leg_jerk_grid <= limit * (1.0 - JERK_MARGIN) * (1.0 + 1e-6));
        // Continuous s̈: a row step of l̈ is at most J·Δt (2 ms rows).
        assert!(step <= limit / 500.0 * (1.0 + 1e-9), "{step}");
        // The sampled trajectory starts and ends at rest with l̈ = 0.
        let (first, end) = (&r.rows[0], r.rows.last().unwrap());
        assert!(first.id.accelerations.amax() < 1e-12 && end.id.accelerations.amax() < 1e-9);
    }
    // The bang-bang optimum jumps by far more than any jerk-limited row step.
    let (_, bang_step) = jerk::row_jerk(&bang.rows);
    assert!(bang_step > 0.3, "{bang_step}");
    let bad = retime(&problem, &decision, &opts(Some(-1.0))).unwrap_err();
    assert!(bad.to_string().starts_with("jerk"), "{bad}");
    let mut both = opts(Some(5.0));
    both.smooth = Some(0.05);
    let bad = retime(&problem, &decision, &both).unwrap_err();
    assert!(bad.to_string().starts_with("jerk"), "{bad}");
}

#[test]
fn under_a_binding_rms_rating_the_jerk_limited_timing_stays_below_the_rms_dp_timing() {
    // 120 intervals keep the conic steps and the DP fast in a test build.
    let base = RetimeOptions {
        grid: 120,
        rate_hz: 500.0,
        ..small_options()
    };
    let (problem, decision, _, rating) = rated_at(0.97, &base);
    let limit = 20.0;
    let opts = RetimeOptions {
        jerk: Some(limit),
        ..base
    };
    let with = retime(&problem, &decision, &opts).unwrap();
    // Without the RMS DP (the final plan's probe): no envelope, so the jerk-limited
    // optimum slowed uniformly until it meets the rating, as before the envelope.
    let without = retime_with(
        &problem,
        &decision,
        &opts,
        RmsStage {
            dp: false,
            levels: None,
        },
    )
    .unwrap();
    assert_eq!(without.jerk.unwrap().rms_envelope_t_f, None);
    let rep = with.jerk.unwrap();
    let t_env = rep
        .rms_envelope_t_f
        .expect("the rating binds the bang-bang optimum");
    let (t, t0) = (
        with.rows.last().unwrap().row.t,
        without.rows.last().unwrap().row.t,
    );
    // Below the envelope at every grid point, so never faster than the DP timing (1e-5:
    // the SCP's stopping tolerance); and faster than the uniformly slowed jerk optimum.
    assert!(t >= t_env * (1.0 - 1e-5), "{t} < {t_env}");
    assert!(t < t0, "{t} vs {t0}");
    for r in [&with, &without] {
        let a = r.check.actuator.as_ref().unwrap();
        let worst = a.rms_force_n.iter().copied().fold(0.0, f64::max);
        assert!(worst <= rating, "{worst} > {rating}");
        let (rows_jerk, _) = jerk::row_jerk(&r.rows);
        assert!(rows_jerk <= limit, "{rows_jerk}");
    }
    eprintln!("envelope {t_env} s, jerk-limited {t} s, slowed {t0} s");
}
