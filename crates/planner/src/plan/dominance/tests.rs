use super::*;
use crate::model::problem::price::price;
use task::Task;

fn task_json(extra: &str) -> String {
    let robot =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
    format!(
        r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
            "time": {{"free": {{"min": 1.0, "max": 30.0}}}}{extra}}}"#,
        robot.display()
    )
}

fn problem(extra: &str) -> Problem {
    let task: Task = serde_json::from_str(&task_json(extra)).unwrap();
    let robot = dynamics::Robot::from_file(&task.robot).unwrap();
    Problem::new(task, robot).unwrap()
}

#[test]
fn the_option_is_checked_against_the_cost_and_not_echoed_when_off() {
    let err = |extra: &str| {
        let task: Task = serde_json::from_str(&task_json(extra)).unwrap();
        task.validate().unwrap_err().to_string()
    };
    let on = r#", "timing": {"time-optimal": {"dominate_uniform": true}}"#;
    for cost in [
        r#", "cost": "time""#,
        r#", "cost": {"mixed": {"mu": 1.0}}"#,
        r#", "cost": {"mixed": {"mu": 0.0}}"#,
    ] {
        let e = err(&format!("{cost}{on}"));
        assert!(e.contains("timing.time-optimal.dominate_uniform"), "{e}");
    }
    let p = problem(&format!(r#", "cost": {{"mixed": {{"mu": 0.6}}}}{on}"#));
    assert!(requested(&p));
    // It searches the uniform-clock plan's box (the workspace box), not the margin box
    // the time-optimal option uses by default.
    let plain = problem(r#", "cost": {"mixed": {"mu": 0.6}}, "timing": "time-optimal""#);
    let uniform = problem(r#", "cost": {"mixed": {"mu": 0.6}}"#);
    assert_eq!(p.bounds(), uniform.bounds());
    assert_ne!(p.bounds(), plain.bounds());
    assert!(!requested(&plain));
    // Off: the task echo is what it was without the key.
    let echo = serde_json::to_string(&plain.task().timing).unwrap();
    assert!(!echo.contains("dominate"), "{echo}");
    let echo = serde_json::to_string(&p.task().timing).unwrap();
    assert!(echo.contains("\"dominate_uniform\":true"), "{echo}");
}

#[test]
fn only_a_time_or_an_energy_above_the_bound_is_priced() {
    let p = problem(
        r#", "cost": {"mixed": {"mu": 0.6}}, "timing": {"time-optimal": {"dominate_uniform": true}}"#,
    );
    let d = p.straight_line_guess();
    let e0 = p.evaluate(&d);
    let energy = energy_of(&p, &e0);
    assert!(energy.is_finite() && e0.travel_time > 0.0);
    let bound = |dt: f64, de: f64| Bound {
        swarm_t_f: e0.travel_time + dt,
        swarm_energy: energy + de,
        t_f: f64::NAN,
        energy: f64::NAN,
    };
    // At or below the bound in both: unchanged.
    for b in [bound(0.0, 0.0), bound(0.1, 10.0)] {
        let mut e = e0;
        price(&p, &b, &mut e);
        assert_eq!(e, e0);
    }
    // Above in time, in energy, in both: one count each, graded by the excess.
    let priced = |b: Bound| {
        let mut e = e0;
        price(&p, &b, &mut e);
        assert_eq!(e.cost, e0.cost);
        (e.pseudo_cost - e0.pseudo_cost, e.violations.dominance)
    };
    let (pt, nt) = priced(bound(-0.01 * e0.travel_time, 0.0));
    let (pe, ne) = priced(bound(0.0, -0.01 * energy));
    let (pb, nb) = priced(bound(-0.01 * e0.travel_time, -0.01 * energy));
    let (pe2, _) = priced(bound(0.0, -0.02 * energy));
    assert_eq!((nt, ne, nb), (1, 1, 2));
    assert!(pt > 0.0 && pe > 0.0 && pe2 > pe);
    // A bound 1 % below costs about the force weight (graded like a limit); the excess is
    // 1 % of the evaluation's value, a little more than 1 % of the lower bound's.
    let w = p.task().penalty.weights[4];
    assert!((pe / w - 1.0 / 0.99).abs() < 1e-9, "{pe} vs {w}");
    assert!((pb - pt - pe).abs() <= 1e-9 * pb);
}

#[test]
fn dominates_compares_with_the_dense_bound_and_is_true_without_one() {
    let p = problem(r#", "cost": {"mixed": {"mu": 0.6}}, "timing": "time-optimal""#);
    assert!(dominates(&p, 1e9, 1e9));
    let b = Bound {
        swarm_t_f: 1.0,
        swarm_energy: 1.0,
        t_f: 4.0,
        energy: 2000.0,
    };
    let p = p.with_dominance(b);
    assert!(dominates(&p, 4.0, 2000.0));
    assert!(dominates(&p, 3.0, 1500.0));
    assert!(!dominates(&p, 4.0 + 1e-9, 1000.0));
    assert!(!dominates(&p, 1.0, 2000.0 + 1e-6));
    assert!(!dominates(&p, f64::NAN, 1000.0));
}

/// The whole option at a test budget: its first plan is the uniform-clock plan of the
/// task without the option (bit for bit), and the plan it returns is never slower nor
/// costlier in energy than that one on the dense rows.
#[test]
fn the_plan_is_never_slower_nor_costlier_in_energy_than_the_uniform_clock_plan() {
    let budget = r#", "optimizer": {"particles": 10, "max_iterations": 12},
        "refine": {"evaluations": 60}, "search": {"basins": 1},
        "resolution": {"check_samples": 2001}"#;
    let timing = r#", "timing": {"time-optimal": {"dominate_uniform": true, "grid": 40,
        "final_grid": 150, "mixed_grid": 40, "mixed_levels": 30}}"#;
    for mu in [0.6, 0.8] {
        let cost = format!(r#", "cost": {{"mixed": {{"mu": {mu}}}}}{budget}"#);
        let uniform = problem(&cost);
        let option = problem(&format!("{cost}{timing}"));
        let first = crate::plan(&uniform, |_| {}).unwrap();
        let got = crate::plan(&option, |_| {}).unwrap();
        let r = got.dominance.clone().expect("the report");
        let (t_u, e_u, c_u) = measured(&uniform, &first);
        assert_eq!((r.uniform_t_f, r.uniform_energy_j), (t_u, e_u));
        assert_eq!(r.uniform_cost, c_u);
        assert_eq!(r.uniform_feasible, first.check.feasible);
        let (t, e, _) = measured(&option, &got);
        assert!(
            t <= t_u && e <= e_u,
            "mu {mu}: {t} s, {e} J vs {t_u} s, {e_u} J"
        );
        match r.kept.as_str() {
            "option plan" => {
                assert!(got.check.feasible);
                assert_eq!((r.option_t_f, r.option_energy_j), (t, e));
            }
            "uniform-clock plan" => {
                assert_eq!(got.decision, first.decision);
                assert!(
                    !r.option_feasible || r.option_t_f > t_u || r.option_energy_j > e_u,
                    "{r:?}"
                );
            }
            other => panic!("kept {other}"),
        }
        eprintln!("mu {mu}: {r:?}");
    }
}
