//! Tests of the time-optimal timing: the evaluation of a candidate under it (this module)
//! and the final timing it leads to (`retime/final_plan.rs`). One file of ~620 lines because
//! every test runs on the same fixture task and planned path (`problem`, `time_plan_path`).

use super::*;
use crate::retime::final_plan::{
    Clock, DENSE_SLOWDOWN_AIM, dense_cost, dense_energy, final_rows, mixed_timing, rate_overshoot,
    rounds_check,
};
use crate::retime::mixed;
use task::{Task, TimingSpec};

/// A task on the chapter's no-spin robot (no joint limits, no capsules): the robot the
/// fixture path below was planned on.
fn task_json(extra: &str) -> String {
    task_json_on("chapter-no-spin.json", extra)
}

fn task_json_on(robot_file: &str, extra: &str) -> String {
    let robot = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/robots")
        .join(robot_file);
    format!(
        r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
            "time": {{"free": {{"min": 1.0, "max": 30.0}}}}{extra}}}"#,
        robot.display()
    )
}

pub(crate) fn problem(extra: &str) -> Problem {
    problem_from(&task_json(extra))
}

fn problem_from(json: &str) -> Problem {
    let task: Task = serde_json::from_str(json).unwrap();
    let robot = dynamics::Robot::from_file(&task.robot).unwrap();
    Problem::new(task, robot).unwrap()
}

/// The shipped `time` plan's path (seed 1) with a given `t_f`.
pub(crate) fn time_plan_path(t_f: f64) -> Vec<f64> {
    vec![
        0.9981470646960399,
        0.7949785912251642,
        0.3583821123972552,
        0.47849020509944823,
        0.7134076507720981,
        0.47426981873543017,
        t_f,
    ]
}

#[test]
fn timing_option_parses_and_rejects_what_it_cannot_mean() {
    let t: Task =
        serde_json::from_str(&task_json(r#", "cost": "time", "timing": "time-optimal""#)).unwrap();
    assert_eq!(
        t.timing,
        TimingSpec::TimeOptimal(TimeOptimalOptions::default())
    );
    let t: Task = serde_json::from_str(&task_json(
        r#", "cost": "time", "timing": {"time-optimal": {"grid": 60}}"#,
    ))
    .unwrap();
    assert_eq!(
        t.timing,
        TimingSpec::TimeOptimal(TimeOptimalOptions {
            grid: 60,
            ..Default::default()
        })
    );
    let t: Task = serde_json::from_str(&task_json("")).unwrap();
    assert_eq!(t.timing, TimingSpec::Uniform);
    // Round trip through serde.
    let back: TimingSpec = serde_json::from_str(
        &serde_json::to_string(&TimingSpec::TimeOptimal(TimeOptimalOptions {
            grid: 7,
            final_grid: 9,
            smooth: Some(0.05),
            jerk: None,
            mixed_levels: 5,
            mixed_grid: 11,
            ..Default::default()
        }))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(
        back,
        TimingSpec::TimeOptimal(TimeOptimalOptions {
            grid: 7,
            final_grid: 9,
            smooth: Some(0.05),
            jerk: None,
            mixed_levels: 5,
            mixed_grid: 11,
            ..Default::default()
        })
    );
    let e = serde_json::from_str::<Task>(&task_json(r#", "timing": "fast""#)).unwrap_err();
    assert!(e.to_string().contains("timing"), "{e}");
    let e = serde_json::from_str::<Task>(&task_json(r#", "timing": {"time-optimal": {"grd": 3}}"#))
        .unwrap_err();
    assert!(e.to_string().contains("grd"), "{e}");
    let t: Task = serde_json::from_str(&task_json(r#", "timing": "time-optimal""#)).unwrap();
    let e = t.validate().unwrap_err().to_string();
    assert!(e.contains("`timing`") && e.contains("force"), "{e}"); // force cost
    let t: Task = serde_json::from_str(&task_json(
        r#", "cost": "time", "timing": {"time-optimal": {"grid": 1}}"#,
    ))
    .unwrap();
    assert!(
        t.validate()
            .unwrap_err()
            .to_string()
            .contains("timing.time-optimal.grid")
    );
    // The RMS keys: a bad level count and an unknown pricing name each name their key.
    let t: Task = serde_json::from_str(&task_json(
        r#", "cost": "time", "timing": {"time-optimal": {"rms_levels": 1}}"#,
    ))
    .unwrap();
    let e = t.validate().unwrap_err().to_string();
    assert!(e.contains("timing.time-optimal.rms_levels"), "{e}");
    let e = serde_json::from_str::<Task>(&task_json(
        r#", "cost": "time", "timing": {"time-optimal": {"swarm_rms": "dp"}}"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("swarm_rms") && e.contains("force-cap"), "{e}");
    // The jerk limit: parsed, checked (positive, finite, not with smooth), and not
    // written back when absent (task echoes stay as they were).
    let t: Task = serde_json::from_str(&task_json(
        r#", "cost": "time", "timing": {"time-optimal": {"jerk": 20}}"#,
    ))
    .unwrap();
    assert!(t.validate().is_ok());
    assert!(matches!(t.timing, TimingSpec::TimeOptimal(o) if o.jerk == Some(20.0)));
    assert!(
        !serde_json::to_string(&TimingSpec::TimeOptimal(TimeOptimalOptions::default()))
            .unwrap()
            .contains("jerk")
    );
    for bad in [
        r#"{"jerk": 0}"#,
        r#"{"jerk": -3}"#,
        r#"{"jerk": 1e9}"#,
        r#"{"jerk": 5, "smooth": 0.05}"#,
    ] {
        let t: Task = serde_json::from_str(&task_json(&format!(
            r#", "cost": "time", "timing": {{"time-optimal": {bad}}}"#
        )))
        .unwrap();
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("timing.time-optimal.jerk"), "{bad}: {e}");
    }
}

#[test]
fn time_cost_is_the_optimal_time_of_the_path() {
    let p = problem(r#", "cost": "time", "timing": "time-optimal""#);
    // The decision's t_f is unused by the time cost.
    let a = p.evaluate(&time_plan_path(4.376875774199198));
    let b = p.evaluate(&time_plan_path(25.0));
    assert_eq!(a.cost, b.cost);
    assert!(a.violations.is_clean(), "{:?}", a.violations);
    // The uniform clock needed 4.377 s on this path; the optimal timing under the 5 %
    // node margin is far shorter. The 1000-point re-timing at 0.1 % margin gives 3.192 s;
    // 5 % tighter rate limits cost up to 1/0.95 (5.3 %), acceleration limits √(1/0.95)
    // (measured here: 3.348 s, 150 intervals).
    assert!((3.192..3.37).contains(&a.cost), "{}", a.cost);
}

#[test]
fn mixed_cost_slows_the_optimal_timing_to_the_requested_time() {
    let p = problem(r#", "cost": {"mixed": {"mu": 0.5}}, "timing": "time-optimal""#);
    let fast = p.evaluate(&time_plan_path(1.0));
    let slow = p.evaluate(&time_plan_path(8.0));
    let slower = p.evaluate(&time_plan_path(16.0));
    // Below T* the requested time is raised to T*; above it, it is met exactly.
    let t_star = problem(r#", "cost": "time", "timing": "time-optimal""#)
        .evaluate(&time_plan_path(1.0))
        .cost;
    assert_eq!(fast.travel_time, t_star);
    assert_eq!(slow.travel_time, 8.0);
    // Slower uniform scaling: less dynamic force, less actuator energy here.
    assert!(slow.actuator_energy < fast.actuator_energy);
    assert!(slower.actuator_energy < slow.actuator_energy);
    for e in [fast, slow, slower] {
        assert!(e.violations.is_clean());
        let lambda = p.lambda();
        let expected = 0.5 * lambda * e.travel_time + 0.5 * e.actuator_energy;
        // The cost is exactly Eq. 36 of the timing's time and energy (rounding only).
        assert!((e.cost - expected).abs() < 1e-9 * expected);
    }
}

#[test]
fn joint_and_interference_limits_are_priced_under_the_optimal_timing_too() {
    // On the exact machine (chapter.json: 55° joints, leg capsules) the old optimum's path
    // bends leg 4's joints past the limit. The limit is a property of the path, so the
    // time-optimal evaluation must count and price it exactly as the uniform clock does.
    let extra = r#", "cost": "time", "timing": "time-optimal""#;
    let exact = problem_from(&task_json_on("chapter.json", extra));
    let uniform = problem_from(&task_json_on("chapter.json", r#", "cost": "time""#));
    let d = time_plan_path(4.376875774199198);
    let (e, u) = (exact.evaluate(&d), uniform.evaluate(&d));
    assert!(u.violations.joints > 0, "{:?}", u.violations);
    assert!(e.violations.joints > 0, "{:?}", e.violations);
    assert!(e.penalty > 0.0);
    // The same path on the no-spin robot (no joint limits) is clean, so the penalty above
    // comes from the machine limits alone.
    let free = problem(extra).evaluate(&d);
    assert!(free.violations.is_clean(), "{:?}", free.violations);
    assert!(e.pseudo_cost > free.pseudo_cost);
}

#[test]
fn mixed_cost_is_never_worse_than_the_uniform_clock_for_the_same_path() {
    // Under the mixed cost the option scores a path by the better of its slowed optimal
    // timing and the uniform clock at the requested t_f; so, path by path, it never prices
    // above the uniform clock, and it equals one of the two exactly.
    for mu in [0.3, 0.8] {
        let cost = format!(r#", "cost": {{"mixed": {{"mu": {mu}}}}}"#);
        let option = problem(&format!(r#"{cost}, "timing": "time-optimal""#));
        let uniform = problem(&cost);
        let mut uniform_won = 0;
        for t_f in [1.0, 3.0, 4.376875774199198, 8.0, 16.0, 29.0] {
            let d = time_plan_path(t_f);
            let (e, u) = (option.evaluate(&d), uniform.evaluate(&d));
            let o = evaluate_optimal(&option, &d, &TimeOptimalOptions::default());
            assert!(e.pseudo_cost <= u.pseudo_cost, "mu {mu}, t_f {t_f}");
            assert_eq!(e.pseudo_cost, u.pseudo_cost.min(o.pseudo_cost));
            if e.pseudo_cost == u.pseudo_cost && u.pseudo_cost < o.pseudo_cost {
                uniform_won += 1;
            }
        }
        // Measured: the slowed optimum wins up to t_f = 8 s, the uniform clock at 16 and
        // 29 s (its smooth profile spends less energy there), for both mu.
        assert_eq!(uniform_won, 2, "mu {mu}");
    }
}

#[test]
fn constraint_points_merge_into_the_timing_grid() {
    let g = timing_grid(4, &[0.1, 0.5 + 1e-12, 1.2, 0.1]);
    let s: Vec<f64> = g.iter().map(|p| p.0).collect();
    // 0.5 + 1e-12 is the grid point 0.5; 1.2 is clamped onto the end; 0.1 once.
    assert_eq!(s, [0.0, 0.1, 0.25, 0.5, 0.75, 1.0]);
    assert_eq!(g.iter().filter(|p| p.1).count(), 1);
    assert!(g[1].1);
}

#[test]
fn rounds_under_the_optimal_timing_catch_a_limit_broken_between_the_grid_points() {
    // A coarse timing grid (4 intervals) and l_min between the path's shortest leg at the
    // grid points and its shortest leg anywhere: the swarm's evaluation sees nothing, the
    // final timing's dense check does, and the instants it adds (as path parameters) make
    // the evaluation price it.
    let d = time_plan_path(5.0);
    let probe = problem(r#", "cost": "time", "timing": "time-optimal""#);
    let path = crate::model::problem::path::path_of(&probe, &d);
    let dim = probe.dim();
    let mut buf = [vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]];
    let shortest = |s: f64, buf: &mut [Vec<f64>; 3]| {
        let (x, _, _) = crate::model::problem::path::geometry(&probe, &path, s, buf);
        probe.robot().kinematics(&x).unwrap().lengths().min()
    };
    let at_nodes = (0..=4)
        .map(|j| shortest(j as f64 / 4.0, &mut buf))
        .fold(f64::INFINITY, f64::min);
    let dense = (0..=2000)
        .map(|j| shortest(j as f64 / 2000.0, &mut buf))
        .fold(f64::INFINITY, f64::min);
    assert!(
        dense < at_nodes - 0.01,
        "construction: {dense} m vs {at_nodes} m at the nodes"
    );
    let l_min = 0.5 * (dense + at_nodes);
    let p = problem(&format!(
        r#", "cost": "time", "timing": {{"time-optimal": {{"grid": 4, "final_grid": 200}}}},
            "limits": {{"l_min": {l_min}}},
            "resolution": {{"node_margin": 0.0, "check_samples": 2001}}"#
    ));
    let e = p.evaluate(&d);
    assert_eq!(e.violations.l_min, 0, "{:?}", e.violations);
    let (rows, check, clock) = rounds_check(&p, &d);
    assert!(!check.feasible);
    assert!(
        check.violations.iter().any(|v| v.starts_with("l_min")),
        "{:?}",
        check.violations
    );
    assert!(matches!(clock, Clock::Timed(..)));
    let points = crate::check::instants::violating_instants_with(
        &p,
        &rows,
        &check,
        crate::model::problem::points::PointLimits::Geometric,
        |t| clock.s_at(t),
    );
    assert!(!points.is_empty());
    // The points are path parameters: the worst one is where the path is shortest.
    let worst = points
        .iter()
        .map(|&s| shortest(s, &mut buf))
        .fold(f64::INFINITY, f64::min);
    assert!(worst < l_min, "{worst} vs {l_min}");
    let with = p.with_constraint_points(points, 0.0);
    let e2 = with.evaluate(&d);
    assert!(
        e2.violations.l_min > 0 && e2.penalty > 0.0,
        "{:?}",
        e2.violations
    );
}

#[test]
fn a_path_that_crosses_det_zero_and_back_between_the_grid_points_is_priced_as_a_flip() {
    // The constraints test's construction (`a_path_crossing_det_zero_between_samples_is_refused`):
    // a varied-orientation path that twists out and back, its amplitude bisected until
    // it just crosses the singularity surface, so the stretch of the other sign is far
    // shorter than a grid interval of the swarm's timing.
    let extra =
        r#", "orientation": "varied", "cost": "time", "timing": {"time-optimal": {"grid": 40}}"#;
    let p = crate::model::problem::points::tests::problem_on("chapter.json", extra);
    use crate::model::problem::points::tests::bisect_twist;
    use crate::model::problem::points::tests::twist;
    let crosses = |amp: f64| {
        crate::model::problem::points::refine_det(&p, &twist(amp), 20_001).min_signed_det < 0.0
    };
    let (lo, hi) = bisect_twist(crosses, 30);
    let e = p.evaluate(&twist(hi));
    assert_eq!(
        (e.violations.det_sign_flips, e.violations.singular_nodes),
        (0, 0),
        "construction: no grid point sees the crossing: {:?}",
        e.violations
    );
    // The golden-section search from the grid's local minima finds it, and prices it as
    // a sign flip at a node: no fast time can make up for it.
    assert_eq!(e.violations.det_dips, 1, "{:?}", e.violations);
    assert!(e.penalty >= SIGN_FLIP_NODE_PENALTY, "{}", e.penalty);
    // Half the twist stays well clear of the surface: no dip, no such penalty.
    let clear = twist(0.5 * lo);
    assert!(crate::model::problem::points::refine_det(&p, &clear, 20_001).ok);
    let e = p.evaluate(&clear);
    assert_eq!(e.violations.det_dips, 0, "{:?}", e.violations);
    assert!(e.penalty < SIGN_FLIP_NODE_PENALTY, "{}", e.penalty);
}

/// The timing problem and points of the fixture path on `n` intervals, node margin 1 %.
fn grid_problem(p: &Problem, n: usize) -> (topp::Problem, Vec<crate::base::path_point::PathPoint>) {
    let path = crate::model::problem::path::path_of(p, &time_plan_path(5.0));
    let (grid, points) = crate::model::problem::path::uniform_points(p, &path, n).unwrap();
    let tp = crate::model::problem::path::timing_problem(p, &grid, &points, 0.01).unwrap();
    (tp, points)
}

#[test]
fn the_mixed_timing_with_no_energy_weight_is_the_time_optimal_one_up_to_its_levels() {
    let p = problem_from(&task_json_on(
        "chapter.json",
        r#", "cost": {"mixed": {"mu": 0.5}}, "timing": "time-optimal""#,
    ));
    let (tp, points) = grid_problem(&p, 60);
    let fastest = topp::solve(&tp, &topp::Options::default()).unwrap();
    let levels = mixed::levels(&tp, &fastest, 200, &[]);
    let g = mixed::optimal(&p, &tp, &points, &levels, 1.0, 0.0).unwrap();
    // TOPP-RA is the optimum over all piecewise-constant s̈ with the same interval
    // constraints and end speeds, the programme over a subset: never faster than TOPP-RA
    // with the programme's end speeds (which are free: the path is at rest at its ends
    // whatever ṡ). With 200 levels of ṡ² per point the grid of speeds costs at most a few
    // per cent here.
    let t = g.solution.total_time;
    let n = g.solution.x.len() - 1;
    let same_ends = topp::Options {
        start_speed: g.solution.x[0].sqrt(),
        end_speed: g.solution.x[n].sqrt(),
        ..Default::default()
    };
    let bound = topp::solve(&tp, &same_ends).unwrap().total_time;
    // 1e-9: rounding of the two sums of 60 interval times.
    assert!(t >= bound * (1.0 - 1e-9), "{t} < {bound}");
    assert!(
        t <= fastest.total_time * 1.03,
        "{t} vs {}",
        fastest.total_time
    );
    assert_eq!(g.cost, t);
}

#[test]
fn the_mixed_family_contains_the_uniform_clock_so_it_never_costs_more() {
    let p = problem_from(&task_json_on(
        "chapter.json",
        r#", "cost": {"mixed": {"mu": 0.3}}, "timing": "time-optimal""#,
    ));
    let (tp, points) = grid_problem(&p, 40);
    let s = tp.grid().to_vec();
    let lambda = p.lambda();
    let fastest = topp::solve(&tp, &topp::Options::default()).unwrap();
    for t_f in [4.0, 6.0, 12.0] {
        for (w_t, w_e) in [(0.3 * lambda, 0.7), (0.0, 1.0), (5.0 * lambda, 0.2)] {
            let levels = mixed::levels(&tp, &fastest, 30, &[1.0 / (t_f * t_f)]);
            let best = mixed::optimal(&p, &tp, &points, &levels, w_t, w_e).unwrap();
            let u = mixed::uniform_grid_cost(&p, &s, &points, t_f, w_t, w_e);
            // Both priced by the same grid rule: the optimum over a family with the
            // uniform clock in it is at most its cost (rounding of the sums only).
            assert!(
                best.cost <= u.cost * (1.0 + 1e-12),
                "t_f {t_f}, w {w_t} {w_e}: {} > {}",
                best.cost,
                u.cost
            );
            // And so, for a weight on time, the energy-optimal timing no slower than the
            // uniform clock spends no more energy than it: E* ≤ E_u + w_t/w_e (T_u − T*).
            let slack = w_t / w_e * (t_f - best.solution.total_time);
            assert!(best.energy <= u.energy + slack + 1e-9 * u.energy.abs());
            if best.solution.total_time >= t_f {
                assert!(best.energy <= u.energy * (1.0 + 1e-12));
            }
        }
    }
}

#[test]
fn the_mixed_final_timing_is_never_worse_on_the_dense_check_than_the_uniform_clock() {
    let p = problem_from(&task_json_on(
        "chapter.json",
        r#", "cost": {"mixed": {"mu": 0.3}}, "timing": {"time-optimal": {"mixed_grid": 60, "mixed_levels": 40}},
           "resolution": {"check_samples": 2001}"#,
    ));
    // The fixture path on the exact machine breaks its joint limits; the dense cost rule
    // does not look at them, so compare on the costs the rule uses.
    let d = time_plan_path(5.0);
    let (rows_u, check_u) = crate::check::instants::dense_check(&p, &d);
    let cost_u = dense_cost(&p, &rows_u, &check_u);
    let (t, e) = {
        let (r, _) = mixed_timing(
            &p,
            &d,
            &TimeOptimalOptions {
                mixed_grid: 60,
                mixed_levels: 40,
                ..Default::default()
            },
        )
        .unwrap();
        let t = r.rows.last().unwrap().row.t;
        (t, dense_energy(&p, &r.rows, &r.check))
    };
    let cost_dp = p.task().cost;
    let CostSpec::Mixed { mu, .. } = cost_dp else {
        unreachable!()
    };
    let dp = mu * p.lambda() * t + (1.0 - mu) * e;
    // The programme's grid cost is below the uniform clock's by construction; on the
    // dense rows (20x finer in time) it must still be, by more than the grid's error.
    assert!(dp < cost_u, "{dp} vs {cost_u}");
}

#[test]
fn the_rms_aware_price_meets_the_rating_and_is_never_below_the_pure_optimum() {
    // The exact machine rated at 97 % of the RMS force the fixture path's time optimum
    // needs (so a timing meeting it exists: retime's tests slow that optimum to it).
    let (_, _, _, rating) =
        crate::retime::tests::rated_at(0.97, &crate::retime::tests::small_options());
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("robots/chapter.json")).unwrap())
            .unwrap();
    spec["actuator"]["continuous_force"] = serde_json::json!(rating);
    let on = |mode: &str| {
        let task: Task = serde_json::from_str(&task_json_on(
            "chapter.json",
            &format!(
                r#", "cost": "time", "timing": {{"time-optimal": {{"swarm_rms": "{mode}"}}}}"#
            ),
        ))
        .unwrap();
        let robot = dynamics::Robot::from_json_str(&spec.to_string()).unwrap();
        Problem::new(task, robot).unwrap()
    };
    let (pen, cap) = (on("penalty"), on("force-cap"));
    let TimingSpec::TimeOptimal(o_cap) = cap.task().timing else {
        unreachable!()
    };
    assert_eq!(o_cap.swarm_rms, SwarmRms::ForceCap);
    let d = time_plan_path(4.0);
    let e_pen = pen.evaluate(&d);
    let e_cap = cap.evaluate(&d);
    assert!(e_pen.violations.thermal > 0, "{:?}", e_pen.violations);
    assert_eq!(e_cap.violations.thermal, 0, "{:?}", e_cap.violations);
    // The family holds no timing faster than the optimum; it must also cost less than
    // the optimum with its RMS excess priced as a violation.
    assert!(e_cap.travel_time >= e_pen.travel_time);
    assert!(e_cap.pseudo_cost < e_pen.pseudo_cost);
    // The same price whatever the evaluation order (no state between evaluations).
    assert_eq!(
        cap.evaluate(&d).pseudo_cost.to_bits(),
        e_cap.pseudo_cost.to_bits()
    );
}

#[test]
fn under_an_energy_bound_the_final_timing_trades_time_for_energy_until_it_meets_it() {
    let p = problem(
        r#", "cost": {"mixed": {"mu": 0.8}}, "timing": {"time-optimal": {"mixed_grid": 60, "mixed_levels": 40, "final_grid": 200}},
           "resolution": {"check_samples": 2001}"#,
    );
    let d = time_plan_path(5.0);
    let (rows, check, _) = final_rows(&p, &d).unwrap();
    assert!(check.feasible, "{:?}", check.violations);
    let (t0, e0) = (rows.last().unwrap().row.t, dense_energy(&p, &rows, &check));
    // A bound 0.3 % below the unbounded choice's energy and 18 % above its time. The
    // requested t_f is 5 s, so the uniform clock and the slowed optimum break the time
    // bound (on this path they take 5 s for 2 % less energy), the mixed-cost optimum
    // (3.39 s) the energy bound: the bisection on the weight must meet both.
    let bound = crate::model::problem::Bound {
        swarm_t_f: 100.0,
        swarm_energy: e0,
        t_f: 1.18 * t0,
        energy: e0 * 0.997,
    };
    let pb = p.with_dominance(bound);
    let (rows, check, report) = final_rows(&pb, &d).unwrap();
    let report = report.expect("a timed plan");
    let bisected: Vec<_> = report
        .candidates
        .iter()
        .filter(|c| c.timing == "mixed-cost optimal (dominance)")
        .collect();
    assert_eq!(
        bisected.len(),
        crate::model::problem::price::BISECTION_STEPS
    );
    let (t, e) = (rows.last().unwrap().row.t, dense_energy(&pb, &rows, &check));
    assert!(
        check.feasible && e <= bound.energy && t <= bound.t_f,
        "{t} s, {e} J vs {bound:?}"
    );
    // Less weight on time: slower than the unbounded choice.
    assert!(t > t0, "{t} s vs {t0} s");
    // The kept one is the cheapest feasible candidate that meets the bound.
    let cost = dense_cost(&pb, &rows, &check);
    let meets = |c: &&crate::retime::report::TimingCandidate| {
        c.feasible && c.energy_j <= bound.energy && c.t_f <= bound.t_f
    };
    assert!(report.candidates.iter().filter(meets).count() >= 1);
    for c in report.candidates.iter().filter(meets) {
        assert!(cost <= c.cost, "{cost} vs {c:?}");
    }
}

#[test]
fn a_final_timing_that_overshoots_between_its_points_is_slowed_just_enough() {
    // The path `data/tasks/time-optimal.json` seed 8 refined to (10 control points, the
    // chapter machine): its final time-optimal timing, re-timed as the plan re-times it,
    // breaks l̈_max by 0.08 % between its grid points on the 20 001-sample dense check
    // (the interval refinement's three inner samples do not see it), so the refinement's
    // acceptance rule dropped the path. The plan's final timing is that timing slowed
    // uniformly by the ratio the dense check names: it passes, slower by about that ratio.
    let d = vec![
        1.4985693472542372,
        0.571845375832438,
        0.5133429410251918,
        1.2341383632278782,
        0.7842993267226279,
        0.26044172642262975,
        0.9410907958720242,
        0.43101394645700986,
        0.6798270516701252,
        0.7575872446775712,
        0.20669831667905292,
        0.43087423116809587,
        2.6,
    ];
    let p = problem_from(&task_json_on(
        "chapter.json",
        r#", "cost": "time", "timing": "time-optimal", "control_points": 10,
            "limits": {"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0, "f_max": 2500.0}"#,
    ));
    let o = match p.task().timing {
        TimingSpec::TimeOptimal(o) => o,
        _ => unreachable!(),
    };
    // The plan's re-timing without the slow-down: a probe for the time, then the
    // re-timing at the rate that gives `check_samples` rows (as `finish` does).
    let mut options = crate::retime::types::RetimeOptions {
        grid: o.final_grid,
        rate_hz: 1.0,
        margin: crate::retime::types::DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    let probe = crate::retime::solve::retime(&p, &d, &options).unwrap();
    let t_star = probe.solution.total_time * probe.slowdown;
    options.rate_hz = (p.task().resolution.check_samples - 1) as f64 / t_star;
    let raw = crate::retime::solve::retime(&p, &d, &options).unwrap();
    let limits = p.task().limits;
    let over = rate_overshoot(&raw.check, &limits);
    assert!(
        !raw.check.feasible && over > 1.0,
        "construction: {:?}, ratio {over}",
        raw.check.violations
    );
    let (rows, check, report) = final_rows(&p, &d).unwrap();
    assert!(check.feasible, "{:?}", check.violations);
    assert!(check.max_lddot.value <= limits.lddot_max);
    let t_raw = raw.solution.total_time * raw.slowdown;
    let t_final = rows.last().unwrap().row.t;
    // Slower than the raw timing, and by about the named ratio: within 0.1 % of one step
    // of `over · (1 + aim)`, not a blanket slow-down.
    assert!(t_final > t_raw, "{t_final} vs {t_raw}");
    assert!(
        t_final <= t_raw * over * (1.0 + DENSE_SLOWDOWN_AIM) * 1.001,
        "{t_final} vs {t_raw} (ratio {over})"
    );
    assert!(report.unwrap().slowdown > 1.0);
}
