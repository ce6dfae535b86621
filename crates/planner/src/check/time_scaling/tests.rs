use super::*;
use crate::model::problem::points::tests::TIME_PLAN;
use crate::model::problem::points::tests::problem_on;
use crate::retime::solve::retime;
use crate::retime::types::RetimeOptions;

/// The largest `|f|`, `|l̇|` and `|l̈|` of the rows with the clock run `kappa` times slower
/// (`ẋ/κ`, `ẍ/κ²`; `κ < 1` is faster), from the robot's inverse dynamics: an independent
/// computation of what the affine rule predicts.
fn rescaled(p: &crate::model::problem::Problem, rows: &[EvaluatedRow], kappa: f64) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for r in rows {
        let id = p
            .robot()
            .inverse_dynamics(
                &r.row.x,
                &(r.row.xd / kappa),
                &(r.row.xdd / (kappa * kappa)),
            )
            .unwrap();
        for i in 0..6 {
            m[0] = m[0].max(id.forces[i].abs());
            m[1] = m[1].max(id.rates[i].abs());
            m[2] = m[2].max(id.accelerations[i].abs());
        }
    }
    m
}

/// Whether `[f, l̇, l̈]` are within `f_max`, `l̇_max`, `l̈_max`, to a relative 1e-9 (the
/// dense check's tolerance; the recomputed forces differ from the affine ones by
/// round-off, some 1e-10 N on forces of order 1e5 N).
fn within(m: [f64; 3], l: &ScalingLimits) -> bool {
    let ok = |v: f64, lim: f64| v <= lim * (1.0 + 1e-9);
    ok(m[0], l.f_max) && ok(m[1], l.ldot_max) && ok(m[2], l.lddot_max)
}

fn limits_of(p: &crate::model::problem::Problem) -> ScalingLimits {
    let l = p.task().limits;
    ScalingLimits {
        ldot_max: l.ldot_max,
        lddot_max: l.lddot_max,
        f_max: l.f_max,
    }
}

/// The reported speed-up is where a faster clock first breaks a limit: `1e-4` below it
/// every sample is within, `1e-3` above it one is not (step sizes far above round-off,
/// far below the factors measured).
fn assert_speedup_is_tight(
    p: &crate::model::problem::Problem,
    rows: &[EvaluatedRow],
    s: &TimeScaling,
) {
    let l = limits_of(p);
    assert!(within(
        rescaled(p, rows, 1.0 / (s.max_speedup * (1.0 - 1e-4))),
        &l
    ));
    assert!(!within(
        rescaled(p, rows, 1.0 / (s.max_speedup * (1.0 + 1e-3))),
        &l
    ));
}

/// The shipped `time-optimal` task with `limits.clock_tolerance` set to `tol`.
fn time_optimal(tol: f64) -> crate::model::problem::Problem {
    let p = crate::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tasks/time-optimal.json"),
    )
    .unwrap();
    let mut task = p.task().clone();
    task.limits.clock_tolerance = tol;
    task.validate().unwrap();
    crate::model::problem::Problem::new(task, p.robot().clone()).unwrap()
}

/// Seed 1's plan of the shipped `time-optimal` task (2.13 s; its free control points and
/// the unused `t_f`): it passes a pose where |det(Jacob)| is 1.5e-3 of its start value and
/// holding still takes 311 kN (f_max 2500 N); its timing makes the motion's forces cancel
/// that almost exactly.
const FAST_PATH: [f64; 13] = [
    1.3510719824070643,
    0.38263890595497574,
    0.6409947521412612,
    1.2075223608939938,
    0.3273778377727282,
    0.6498580367419194,
    0.9883770716544149,
    0.25074326046158224,
    0.727027313200668,
    0.8671680262862935,
    0.22543186226760992,
    0.4885352686564154,
    15.5,
];

const OPTIONS: RetimeOptions = RetimeOptions {
    grid: 1000,
    rate_hz: 2000.0,
    margin: crate::retime::types::DEFAULT_RETIME_MARGIN,
    slowdown: 1.0,
    smooth: None,
    jerk: None,
};

#[test]
fn a_fast_path_past_a_near_singular_pose_breaks_f_max_on_a_clock_a_hair_slow() {
    let p = time_optimal(0.0);
    let r = retime(&p, &FAST_PATH, &OPTIONS).unwrap();
    assert!(r.check.feasible, "{:?}", r.check.violations);
    let s = r.check.time_scaling.expect("within the limits as timed");
    assert!(!s.holds_at_rest);
    assert!(
        s.static_max_force.value > 10.0 * p.task().limits.f_max,
        "{s:?}"
    );
    let k = s.max_slowdown.expect("a bound on the slow-down");
    // Measured (docs/log/planner.md): 1 % slower gives 4886 N.
    assert!(k > 1.0 && k < 1.01, "{s:?}");
    let b = s.slowdown_bound.expect("where it binds");
    assert!(
        b.value > p.task().limits.f_max,
        "binds where the pose cannot be held: {b:?}"
    );
    let l = limits_of(&p);
    assert!(within(rescaled(&p, &r.rows, k * (1.0 - 1e-4)), &l));
    assert!(!within(rescaled(&p, &r.rows, k * (1.0 + 1e-3)), &l));
    assert_speedup_is_tight(&p, &r.rows, &s);
}

/// The `time` plan's path at `t_f` on the chapter's machine without joint limits, with
/// `f_max` 2500 N and the rate limits given, sampled at 2001 instants (none singular).
fn time_plan_rows(
    t_f: f64,
    ldot_max: f64,
    lddot_max: f64,
) -> (crate::model::problem::Problem, Vec<EvaluatedRow>) {
    let limits = format!(
        r#", "limits": {{"f_max": 2500.0, "ldot_max": {ldot_max}, "lddot_max": {lddot_max}}}"#
    );
    let p = problem_on("chapter-no-spin.json", &limits);
    let mut d = TIME_PLAN.to_vec();
    d.push(t_f);
    let (rows, failed) = crate::check::dense::sample(&p, &d, 2001);
    assert_eq!(failed, 0, "construction: no singular sample");
    (p, rows)
}

#[test]
fn a_path_that_can_be_held_anywhere_may_be_slowed_at_will() {
    // The `time` plan's path at 4 s on the chapter's machine: forces at rest at most
    // 2370 N, as planned at most 2388 N, within f_max 2500 N; l̇ at most 0.72 m/s, l̈ at
    // most 1.14 m/s².
    let (p, rows) = time_plan_rows(4.0, 1.0, 2.0);
    let s = time_scaling(p.robot(), &rows, limits_of(&p)).expect("within the limits");
    assert!(s.holds_at_rest && s.max_slowdown.is_none() && s.slowdown_bound.is_none());
    assert!(s.static_max_force.value < 2500.0);
    // Slower by any factor: within (10 and 1e6 times slower).
    for k in [10.0, 1e6] {
        assert!(within(rescaled(&p, &rows, k), &limits_of(&p)), "{k}");
    }
    assert!(s.max_speedup > 1.0, "{s:?}");
    assert_speedup_is_tight(&p, &rows, &s);
    // A sample beyond f_max as planned: nothing to report.
    let tight = ScalingLimits {
        f_max: 2300.0,
        ..limits_of(&p)
    };
    assert_eq!(time_scaling(p.robot(), &rows, tight), None);
    assert_eq!(time_scaling(p.robot(), &[], limits_of(&p)), None);
}

#[test]
fn the_same_for_any_thread_count() {
    let (p, rows) = time_plan_rows(3.0, 1.5, 3.0);
    let run = |threads| {
        crate::test_pool::in_pool(threads, || time_scaling(p.robot(), &rows, limits_of(&p)))
    };
    let one = run(1);
    assert!(one.is_some());
    for threads in [2, 3] {
        assert_eq!(run(threads), one, "{threads} threads");
    }
}

/// A plan of the shipped `time-optimal` task's seed 1 with `"clock_tolerance": 0.01`,
/// from a build before the interval refinement checked the tolerance (2.35 s; seed 1 now
/// plans 2.28 s): a path that has a timing that keeps the limits on a clock 1 % off.
const ROBUST_PATH: [f64; 13] = [
    1.5484167200506485,
    0.2960754565609022,
    0.6625647170506106,
    1.4200496630156505,
    0.4218912119774838,
    0.6350831184865384,
    0.9984653970186514,
    0.2930385511836584,
    0.8582322189807583,
    0.9017281135306532,
    0.3510284403839813,
    0.5870819275811301,
    15.5,
];

#[test]
fn a_clock_tolerance_is_kept_by_the_time_optimal_timing_and_refused_by_the_check() {
    let p = time_optimal(0.01);
    // The fast path cannot be timed to keep it: holding still near its near-singular pose
    // takes 311 kN, and 1 % off the cancelling timing leaves far more than f_max.
    let e = retime(&p, &FAST_PATH, &OPTIONS).unwrap_err().to_string();
    assert!(
        e.contains("no timing") && e.contains("limits.clock_tolerance"),
        "{e}"
    );
    let loose = retime(&time_optimal(0.0), &ROBUST_PATH, &OPTIONS).unwrap();
    let r = retime(&p, &ROBUST_PATH, &OPTIONS).unwrap();
    assert!(r.check.feasible, "{:?}", r.check.violations);
    let s = r.check.time_scaling.unwrap();
    assert!(
        s.max_slowdown.is_none_or(|k| k >= 1.01) && s.max_speedup >= 1.01,
        "{s:?}"
    );
    // Independently: the rows on clocks 1 % slow and 1 % fast are within the limits.
    for kappa in [1.01, 1.0 / 1.01] {
        assert!(
            within(rescaled(&p, &r.rows, kappa), &limits_of(&p)),
            "{kappa}"
        );
    }
    // It costs time: the same path without the tolerance is faster.
    let (t_loose, t_tol) = (loose.solution.total_time, r.solution.total_time);
    assert!(t_tol > t_loose, "{t_tol} vs {t_loose}");
    // A loose timing checked against the tolerance: refused, naming the limit, the side
    // and the factor. The robust path's at its limits cannot run faster; the fast path's
    // can run neither faster nor slower.
    let c = crate::check::dense::check(&p, &loose.rows, 0);
    assert!(!c.feasible);
    assert!(
        c.violations.iter().any(|v| v.contains("times faster")),
        "{:?}",
        c.violations
    );
    let fast = retime(&time_optimal(0.0), &FAST_PATH, &OPTIONS).unwrap();
    let c = crate::check::dense::check(&p, &fast.rows, 0);
    let k = fast.check.time_scaling.unwrap().max_slowdown.unwrap();
    let slower = c
        .violations
        .iter()
        .find(|v| v.starts_with("clock_tolerance: f_max holds on a clock at most"))
        .unwrap_or_else(|| panic!("{:?}", c.violations));
    assert!(slower.contains(&format!("{k:.6} times slower")), "{slower}");
    assert!(c.violations.iter().any(|v| v.contains("times faster")));
}

#[test]
fn a_clock_tolerance_is_validated_by_name() {
    let robot =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
    let task = |extra: &str| {
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                "time": {{"free": {{"min": 1.0, "max": 30.0}}}}, {extra}}}"#,
            robot.display()
        );
        task::Task::parse(&text).and_then(|t| t.validate().map(|()| t))
    };
    let optimal = r#""cost": "time", "timing": "time-optimal""#;
    let ok = task(&format!(
        r#"{optimal}, "limits": {{"clock_tolerance": 0.05}}"#
    ))
    .unwrap();
    assert_eq!(ok.limits.clock_tolerance, 0.05);
    // Not written when 0, so task echoes stay as they were.
    let echo = serde_json::to_value(task::Limits::default()).unwrap();
    assert!(echo.get("clock_tolerance").is_none(), "{echo}");
    let field = |extra: &str| match task(extra) {
        Err(task::TaskError::Invalid { field, problem }) => (field, problem),
        other => panic!("{extra}: {other:?}"),
    };
    for bad in ["-0.01", "1.5"] {
        let (f, why) = field(&format!(
            r#"{optimal}, "limits": {{"clock_tolerance": {bad}}}"#
        ));
        assert_eq!(f, "limits.clock_tolerance");
        assert!(why.contains("must be in [0, 1]"), "{why}");
    }
    for (other, says) in [
        (r#""cost": "time""#, "time-optimal timing only"),
        (
            r#""cost": {"mixed": {"mu": 0.5}}, "timing": "time-optimal""#,
            "the time cost only",
        ),
        (
            r#""cost": "time", "timing": {"time-optimal": {"smooth": 0.1}}"#,
            "bang-bang",
        ),
    ] {
        let (f, why) = field(&format!(
            r#"{other}, "limits": {{"clock_tolerance": 0.01}}"#
        ));
        assert_eq!(f, "limits.clock_tolerance", "{other}");
        assert!(why.contains(says), "{other}: {why}");
    }
}
