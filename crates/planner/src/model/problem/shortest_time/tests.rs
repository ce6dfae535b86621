//! Tests of the closed-form shortest travel time of a shape.

use super::*;
use crate::model::problem::points::tests::TIME_PLAN;
use crate::model::problem::points::tests::problem_on;

/// The `time-step` task's limits and a time cost on `robot`, plus `extra`.
fn time_problem(robot: &str, extra: &str) -> Problem {
    problem_on(
        robot,
        &format!(
            r#", "limits": {{"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0,
               "f_max": 2500.0}}, "cost": "time"{extra}"#
        ),
    )
}

/// A time plan of `robot`'s: `TIME_PLAN` (planned on `chapter-no-spin.json`), or on
/// `chapter.json` the one `time.json` planned with seed 1 (within its RMS rating).
fn shape(robot: &str) -> Vec<f64> {
    match robot {
        "chapter.json" => vec![0.99637, 0.77055, 0.16721, 0.45217, 0.55212, 0.46498],
        _ => TIME_PLAN.to_vec(),
    }
}

fn with_t_f(t_f: f64) -> Vec<f64> {
    at(&TIME_PLAN, t_f)
}

fn at(shape: &[f64], t_f: f64) -> Vec<f64> {
    let mut d = shape.to_vec();
    d.push(t_f);
    d
}

/// The violations at `t_f` of the limits that depend on it: `[l̇, l̈, f, envelope,
/// RMS]`.
fn timed_violations(p: &Problem, shape: &[f64], t_f: f64) -> [usize; 5] {
    let v = p.evaluate_uniform(&at(shape, t_f)).violations;
    [v.ldot_max, v.lddot_max, v.f_max, v.envelope, v.thermal]
}

/// `t_f` from the projection meets every limit, and 1e-6 shorter breaks one: the
/// bound is the binding one, not a loose one (the slack kept below it is 5e-10 of
/// `t_f`). Returns the limits broken just below it.
fn assert_shortest(p: &Problem, shape: &[f64], label: &str) -> [usize; 5] {
    assert!(p.time_from_shape(), "{label}");
    let t = p.project(&at(shape, 1.0))[6];
    assert!(t > 1.0 && t < 30.0, "{label}: {t} inside the time range");
    assert_eq!(
        timed_violations(p, shape, t),
        [0; 5],
        "{label}: clean at {t}"
    );
    let below = timed_violations(p, shape, t * (1.0 - 1e-6));
    assert_ne!(below, [0; 5], "{label}: {t} is not the shortest");
    // The evaluation prices a decision as its projection, whatever its t_f below.
    let (e, e_proj) = (
        p.evaluate(&at(shape, 1.0)),
        p.evaluate_uniform(&at(shape, t)),
    );
    assert_eq!(e.pseudo_cost, e_proj.pseudo_cost, "{label}");
    assert_eq!(e.travel_time, t, "{label}");
    // Its nodes are scaled from the t_f = 1 samples, not computed at t: the same up
    // to rounding (1e-12 relative: a sum of 45 nodes of terms of order 1e3 N).
    assert_eq!(e.violations, e_proj.violations, "{label}");
    for (a, b) in [
        (e.force_integral, e_proj.force_integral),
        (e.actuator_energy, e_proj.actuator_energy),
        (e.literal_energy, e_proj.literal_energy),
    ] {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "{label}: {a} vs {b}"
        );
    }
    assert_eq!(
        e.electrical_energy.is_some(),
        e_proj.electrical_energy.is_some()
    );
    // Idempotent, and a longer t_f is kept (a subdivided refinement's point).
    assert_eq!(p.project(&at(shape, t))[6], t);
    assert_eq!(p.project(&at(shape, t + 0.5))[6], t + 0.5);
    below
}

#[test]
fn the_projected_time_is_the_shortest_that_meets_every_limit() {
    // Without and with actuator data.
    for robot in ["chapter-no-spin.json", "chapter.json"] {
        let p = time_problem(robot, "");
        let below = assert_shortest(&p, &shape(robot), robot);
        assert!(below[..3].iter().any(|&n| n > 0), "{robot}: {below:?}");
    }
}

#[test]
fn the_drive_limits_bound_the_projected_time_where_they_bind() {
    // Leg limits far away: only the RMS rating and the force envelope can bind.
    let limits =
        r#", "limits": {"ldot_max": 100.0, "lddot_max": 100.0, "f_max": 1e5}, "cost": "time""#;
    let p = problem_on("chapter.json", limits);
    let below = assert_shortest(&p, &shape("chapter.json"), "drive");
    assert_eq!(below, [0, 0, 0, 0, 1], "the RMS rating binds");
    // The same drive with a rating that never binds: the envelope does (its bound is
    // the root search's).
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
    let mut robot: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    robot["actuator"]["continuous_force"] = 1e6.into();
    let file = std::env::temp_dir().join(format!("shortest-time-{}.json", std::process::id()));
    std::fs::write(&file, robot.to_string()).unwrap();
    // An absolute path replaces problem_on's robot directory (Path::join).
    let p = problem_on(file.to_str().unwrap(), limits);
    std::fs::remove_file(&file).unwrap();
    let below = assert_shortest(&p, &shape("chapter.json"), "envelope");
    assert_eq!(below, [0, 0, 0, 1, 0], "the envelope binds");
}

#[test]
fn constraint_points_lengthen_the_projected_time() {
    let p = time_problem("chapter-no-spin.json", "");
    let t = p.project(&with_t_f(1.0))[6];
    // The same points as the nodes, but with a 5 % margin: every bound tightens.
    let nodes: Vec<f64> = (0..=40).map(|k| f64::from(k) / 40.0).collect();
    let tighter = p.with_constraint_points(nodes, 0.05);
    let t_points = tighter.project(&with_t_f(1.0))[6];
    assert!(t_points > t * 1.01, "{t_points} vs {t}");
    assert_eq!(timed_violations(&tighter, &TIME_PLAN, t_points), [0; 5]);
}

#[test]
fn off_or_outside_its_argument_the_decision_is_its_own_time() {
    let off = time_problem(
        "chapter-no-spin.json",
        r#", "search": {"closed_form_time": false}"#,
    );
    let energy = problem_on("chapter-no-spin.json", r#", "cost": "energy""#);
    let timed = time_problem(
        "chapter-no-spin.json",
        r#", "timing": "time-optimal", "orientation": "constant""#,
    );
    for p in [&off, &energy, &timed] {
        assert!(!p.time_from_shape());
        assert_eq!(p.project(&with_t_f(1.0)), with_t_f(1.0));
    }
    assert_eq!(off.evaluate(&with_t_f(1.0)).travel_time, 1.0);
}

fn sample(slope: f64, stat: f64) -> UnitSample {
    UnitSample {
        rate: [0.0; 6],
        acc: [0.0; 6],
        slope: [slope; 6],
        stat: [stat; 6],
        limits: [1.0, 1.0, 100.0],
        margin: 0.0,
    }
}

#[test]
fn a_static_force_over_the_limit_bounds_u_from_below_when_the_motion_unloads_it() {
    // G = 120 N over f_max = 100 N; the motion takes 40 N per unit u off it:
    // feasible for u in [0.5, 5.5] (120 − 40u in [−100, 100]).
    let (lo, hi) = sample(-40.0, 120.0).affine_range();
    assert!(
        (lo - 0.5).abs() < 1e-15 && (hi - 5.5).abs() < 1e-15,
        "{lo} {hi}"
    );
    // Loaded further by the motion: no u at all.
    let (lo, hi) = sample(40.0, 120.0).affine_range();
    assert!(lo > hi, "{lo} {hi}");
    // Within the limit at rest: [0, (100 − 20)/40].
    assert_eq!(sample(40.0, 20.0).affine_range(), (0.0, 2.0));
    assert!(sample(0.0, 120.0).affine_range().0 > 1e300);
}

#[test]
fn the_envelope_search_keeps_its_bracket() {
    // Smooth: u² − 2 on [0, 4], the root √2 to the tolerance, from below.
    let g = |u: f64| u * u - 2.0;
    let u = largest_within(g, (0.0, g(0.0)), (4.0, g(4.0)));
    assert!(g(u) <= 0.0 && u > 2f64.sqrt() * (1.0 - 1e-9), "{u}");
    // A jump (the motor force's η switch): never past it, and close below it.
    let jump = |u: f64| if u < 1.5 { -1.0 } else { 1.0 };
    let u = largest_within(jump, (0.0, -1.0), (4.0, 1.0));
    assert!(u < 1.5 && u > 1.5 * (1.0 - 1e-6), "{u}");
}

#[test]
fn the_rms_quadratic_is_solved_for_its_interval() {
    // (u − 1)(u − 3) = u² − 4u + 3 ≤ 0 on [1, 3].
    assert_eq!(quadratic_below(1.0, -4.0, 3.0), (1.0, 3.0));
    // u² + 1 ≤ 0 nowhere; u² − 4 ≤ 0 for u in [0, 2] (u ≥ 0).
    let (lo, hi) = quadratic_below(1.0, 0.0, 1.0);
    assert!(lo > hi);
    assert_eq!(quadratic_below(1.0, 0.0, -4.0), (0.0, 2.0));
    // No motion: the static RMS alone decides.
    assert_eq!(quadratic_below(0.0, 0.0, -1.0), (0.0, f64::INFINITY));
    let (lo, hi) = quadratic_below(0.0, 0.0, 1.0);
    assert!(lo > hi);
}

#[test]
fn the_time_coordinate_counts_for_basins_only_where_the_cost_uses_it() {
    let time = time_problem("chapter-no-spin.json", "");
    let n = time.bounds().dim();
    // The closed-form time: the shape decides t_f.
    assert_eq!(time.shape_coordinates(), n - 1);
    // The time-optimal timing of the time cost: t_f is unused.
    let topp = time_problem("chapter-no-spin.json", r#", "timing": "time-optimal""#);
    assert_eq!(topp.shape_coordinates(), n - 1);
    // The searched t_f, and a cost that prices t_f (force over a free time).
    let searched = time_problem(
        "chapter-no-spin.json",
        r#", "search": {"closed_form_time": false}"#,
    );
    assert_eq!(searched.shape_coordinates(), n);
    let force = problem_on("chapter-no-spin.json", r#", "cost": "force""#);
    assert_eq!(force.shape_coordinates(), n);
    // A fixed time has no t_f coordinate: every coordinate counts.
    let fixed = crate::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/tasks/force-constant.json"),
    )
    .unwrap();
    assert_eq!(fixed.shape_coordinates(), fixed.bounds().dim());
    assert!(matches!(fixed.task().time, TimeSpec::Fixed(_)));
}
