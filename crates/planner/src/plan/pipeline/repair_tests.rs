//! Tests of the stages after the refinement: the global restart, the basin fallback,
//! the cheaper-basin repair and the polish (through the rounds).

use super::*;
use crate::check::instants::dense_check;
use crate::model::problem::points::tests::TIME_PLAN;
use crate::model::problem::points::tests::force_peaks;
use crate::model::problem::points::tests::problem_on;
use crate::search::rounds::RoundsOutcome;
use crate::search::rounds::RoundsReport;

/// The shipped `time` plan's path run in 4 s on the machine without joint limits,
/// rate limits out of the way: its force peaks between two Simpson nodes.
const RATES: &str = r#""ldot_max": 100.0, "lddot_max": 100.0"#;

fn fast_path() -> Vec<f64> {
    let mut d = TIME_PLAN.to_vec();
    d.push(4.0);
    d
}

/// The problem of [`infeasible_rounds`], without its constraint points.
fn small_problem(limits: &str) -> Problem {
    problem_on(
        "chapter-no-spin.json",
        &format!(
            r#", "limits": {{{limits}}}, "resolution": {{"node_margin": 0.0, "constraint_rounds": 2}},
               "optimizer": {{"particles": 10, "max_iterations": 10}}, "refine": {{"evaluations": 200}}"#
        ),
    )
}

/// Rounds that "ended" infeasible, built by hand: the fast path under `limits` it
/// breaks, with the violating instants priced as constraint points. The optimiser
/// budget is tiny (10 particles × 10 iterations, a 200-evaluation refinement, 2
/// rounds) so the test stays fast.
fn infeasible_rounds(limits: &str) -> (pso::Settings, RoundsOutcome) {
    let p = small_problem(limits);
    let d = fast_path();
    let (rows, check) = dense_check(&p, &d);
    assert!(!check.feasible, "construction: the path must break f_max");
    let points = crate::check::instants::violating_instants(&p, &rows, &check, p.travel_time(&d));
    assert!(
        !points.is_empty(),
        "construction: the violation must be seen"
    );
    let with = p.with_constraint_points(points.clone(), 0.0);
    let checked = dense_check(&with, &d);
    let mut settings = crate::base::search_settings::swarm(&p.task().optimizer);
    settings.seed = p.task().seed;
    let outcome = RoundsOutcome {
        problem: with,
        decision: d,
        checked: Some(checked),
        report: RoundsReport {
            rounds: 1,
            points,
            feasible_after: vec![false, false],
            ..RoundsReport::none_yet(2)
        },
    };
    (settings, outcome)
}

#[test]
fn the_global_restart_replaces_infeasible_rounds_by_its_feasible_result() {
    let (node, dense) = force_peaks(
        &problem_on(
            "chapter-no-spin.json",
            &format!(r#", "limits": {{"f_max": 1e5, {RATES}}}"#),
        ),
        &fast_path(),
    );
    assert!(
        dense > node + 1.0,
        "construction: peak {dense} N vs nodes {node} N"
    );
    let f_max = 0.5 * (node + dense);
    let (settings, outcome) = infeasible_rounds(&format!(r#""f_max": {f_max}, {RATES}"#));
    assert!(restart_needed(&outcome));
    let out = global_restart(&settings, outcome).unwrap();
    let r = out.report.global_restart.clone().expect("the restart ran");
    // Travel time is free up to 30 s: a slower path keeps f_max, and the restart's
    // swarm (seed + 1) and rounds find one.
    assert!(r.feasible, "{r:?}");
    assert!(r.evaluations > 0);
    let (_, recheck) = dense_check(&out.problem, &out.decision);
    assert!(recheck.feasible, "{:?}", recheck.violations);
    assert_ne!(out.decision, fast_path(), "the restart's point was kept");
    // The report adds the restart's rounds to the first ones.
    assert_eq!(out.report.feasible_after[..2], [false, false]);
    assert_eq!(out.report.feasible_after.last(), Some(&true));
    assert!(out.report.rounds >= 1);
    assert!(!restart_needed(&out));
}

#[test]
fn an_infeasible_restart_keeps_the_rounds_point() {
    // A leg-speed limit no path can keep: the move changes some leg's length by
    // tens of centimetres, which takes more than 0.001 m/s even over the longest
    // travel time (30 s). The restart must report failure and change nothing.
    let (settings, outcome) = infeasible_rounds(r#""ldot_max": 0.001, "lddot_max": 100.0"#);
    assert!(restart_needed(&outcome));
    let before = outcome.clone();
    let out = global_restart(&settings, outcome).unwrap();
    let r = out.report.global_restart.clone().expect("the restart ran");
    assert!(!r.feasible && r.evaluations > 0, "{r:?}");
    assert_eq!(out.decision, before.decision);
    assert_eq!(out.report.points, before.report.points);
    assert_eq!(out.report.feasible_after, before.report.feasible_after);
}

/// `f_max` halfway between the fast path's largest node force and its peak between the
/// nodes: the fast path breaks it, the same path at 30 s keeps it.
fn f_max_between_the_nodes() -> String {
    let (node, dense) = force_peaks(
        &problem_on(
            "chapter-no-spin.json",
            &format!(r#", "limits": {{"f_max": 1e5, {RATES}}}"#),
        ),
        &fast_path(),
    );
    assert!(dense > node + 1.0, "construction: {dense} N vs {node} N");
    format!(r#""f_max": {}, {RATES}"#, 0.5 * (node + dense))
}

fn slow_path() -> Vec<f64> {
    let mut d = TIME_PLAN.to_vec();
    d.push(30.0);
    d
}

#[test]
fn the_basin_fallback_takes_the_first_candidate_whose_rounds_end_feasible() {
    let limits = f_max_between_the_nodes();
    let p = small_problem(&limits);
    let (_, outcome) = infeasible_rounds(&limits);
    assert!(
        dense_check(&p, &slow_path()).1.feasible,
        "construction: the slow path keeps f_max"
    );
    let out = basin_fallback(&p, outcome.clone(), &[slow_path()]);
    assert_eq!(out.decision, slow_path());
    let (_, recheck) = dense_check(&p, &out.decision);
    assert!(recheck.feasible, "{:?}", recheck.violations);
    assert!(out.checked.as_ref().is_some_and(|(_, c)| c.feasible));
    // Already feasible: its rounds spent nothing; the report keeps the first rounds.
    assert_eq!(
        out.report.basin_fallback,
        Some(crate::search::rounds::BasinFallback {
            tried: 1,
            feasible: true,
            evaluations: 0
        })
    );
    assert_eq!(out.report.rounds, outcome.report.rounds);
    assert_eq!(out.report.feasible_after, vec![false, false, true]);

    // Nothing to fall back on, or rounds that ended feasible: untouched.
    let none = basin_fallback(&p, outcome.clone(), &[]);
    assert_eq!(none.decision, outcome.decision);
    assert_eq!(none.report, outcome.report);
    let feasible = crate::search::rounds::constraint_rounds(&p, slow_path());
    let kept = basin_fallback(&p, feasible.clone(), &[fast_path()]);
    assert_eq!(kept.decision, feasible.decision);
    assert_eq!(kept.report, feasible.report);
}

#[test]
fn a_basin_fallback_without_a_repairable_candidate_keeps_the_rounds_point() {
    // The leg-speed limit no path keeps (as in the restart test above): every
    // candidate's rounds end infeasible.
    let limits = r#""ldot_max": 0.001, "lddot_max": 100.0"#;
    let p = small_problem(limits);
    let (_, outcome) = infeasible_rounds(limits);
    let out = basin_fallback(&p, outcome.clone(), &[slow_path(), fast_path()]);
    assert_eq!(out.decision, outcome.decision);
    assert_eq!(out.report.points, outcome.report.points);
    let f = out.report.basin_fallback.clone().expect("the fallback ran");
    assert_eq!((f.tried, f.feasible), (2, false));
    assert!(f.evaluations > 0, "the candidates' rounds re-optimised");
}

#[test]
fn the_cheaper_basin_repair_keeps_a_repaired_cheaper_candidate_and_only_then() {
    // Rounds that ended feasible at the slow path; the fast path breaks `f_max` between
    // the nodes but is cheaper at them (a candidate the acceptance rule drops).
    let limits = f_max_between_the_nodes();
    let p = small_problem(&limits);
    let feasible = crate::search::rounds::constraint_rounds(&p, slow_path());
    assert!(feasible.checked.as_ref().is_some_and(|(_, c)| c.feasible));
    let slow_cost = p.evaluate(&slow_path()).pseudo_cost;
    let fast_cost = p.evaluate(&fast_path()).pseudo_cost;
    assert!(
        fast_cost < slow_cost,
        "construction: {fast_cost} < {slow_cost}"
    );
    assert!(!dense_check(&p, &fast_path()).1.feasible, "construction");

    let out = cheaper_basin(&p, feasible.clone(), &[fast_path()], slow_cost);
    let c = out.report.cheaper_basin.clone().expect("the repair ran");
    assert!(c.evaluations > 0, "the fast path needed rounds");
    // Its rounds repair it (measured when the test was written) to a cheaper feasible
    // plan, which is kept, and the report adds the first rounds to its own.
    assert!(c.kept, "{c:?}");
    let (_, recheck) = dense_check(&p, &out.decision);
    assert!(recheck.feasible, "{:?}", recheck.violations);
    assert!(out.problem.evaluate(&out.decision).pseudo_cost < slow_cost);
    assert!(out.report.feasible_after[0], "the first rounds' own");
    assert!(out.report.rounds >= 1);

    // Untouched: no candidate, a candidate no cheaper than the refined point, or
    // rounds that ended infeasible (the fallback's case).
    for r in [
        cheaper_basin(&p, feasible.clone(), &[], slow_cost),
        cheaper_basin(&p, feasible.clone(), &[fast_path()], fast_cost),
    ] {
        assert_eq!(r.decision, feasible.decision);
        assert_eq!(r.report, feasible.report);
    }
    let (_, infeasible) = infeasible_rounds(&limits);
    let r = cheaper_basin(&p, infeasible.clone(), &[slow_path()], f64::INFINITY);
    assert_eq!(r.decision, infeasible.decision);
    assert_eq!(r.report, infeasible.report);
}

#[test]
fn the_polish_is_off_by_default_and_never_worse() {
    let on = |extra: &str| {
        problem_on(
            "chapter-no-spin.json",
            &format!(r#", "limits": {{"f_max": 1e5, {RATES}}}{extra}"#),
        )
    };
    let d = fast_path();
    assert!(
        crate::search::refine::polish(&on(""), &d)
            .unwrap()
            .is_none()
    );
    let p = on(r#", "search": {"polish": 120}"#);
    let (x, r) = crate::search::refine::polish(&p, &d)
        .unwrap()
        .expect("polish is on");
    assert!(r.evaluations <= 120 && r.evaluations > 1, "{r:?}");
    assert!(r.cost_after <= r.cost_before, "{r:?}");
    assert_eq!(p.evaluate(&x).pseudo_cost, r.cost_after);
}

/// [`small_problem`] under [`f_max_between_the_nodes`] with a polish of `evaluations`
/// (one pass) and up to `rounds` constraint-point rounds.
fn polish_problem(evaluations: u64, rounds: usize) -> Problem {
    polish_passes_problem(evaluations, 1, rounds)
}

/// [`polish_problem`] with up to `passes` polish runs.
fn polish_passes_problem(evaluations: u64, passes: usize, rounds: usize) -> Problem {
    problem_on(
        "chapter-no-spin.json",
        &format!(
            r#", "limits": {{{}}}, "resolution": {{"node_margin": 0.0, "constraint_rounds": {rounds}}},
               "refine": {{"evaluations": 200}},
               "search": {{"polish": {evaluations}, "polish_passes": {passes}}}"#,
            f_max_between_the_nodes()
        ),
    )
}

#[test]
fn a_polished_point_that_breaks_a_limit_between_the_nodes_goes_through_the_rounds() {
    // The slow path keeps `f_max` everywhere (no rounds needed). The force cost falls
    // with the travel time, so the polish, on the problem without constraint points,
    // speeds the path up (30 s to 2.4 s in its 1000 evaluations, measured when the test
    // was written) until only the nodes keep `f_max`: its point breaks it between them.
    // The plan's polish stage must not drop that point but repair it. Four rounds: the
    // repair needs three here (measured).
    let p = polish_problem(1000, 4);
    let start = crate::search::rounds::constraint_rounds(&p, slow_path());
    assert!(start.checked.as_ref().is_some_and(|(_, c)| c.feasible));
    assert_eq!(
        start.report.rounds, 0,
        "construction: the slow path is clean"
    );
    let start_cost = p.evaluate(&start.decision).pseudo_cost;
    let (x, r) = crate::search::refine::polish(&p, &start.decision)
        .unwrap()
        .expect("polish is on");
    assert!(r.cost_after < r.cost_before, "{r:?}");
    assert!(
        !dense_check(&p, &x).1.feasible,
        "construction: the polished point breaks f_max between the nodes"
    );

    let out = polish_stage(start.clone()).unwrap();
    let extra = out.report.polish_rounds.clone().expect("the rounds ran");
    assert!(extra.evaluations > 0, "{extra:?}");
    assert!(extra.kept, "{extra:?}");
    let (_, recheck) = dense_check(&out.problem, &out.decision);
    assert!(recheck.feasible, "{:?}", recheck.violations);
    assert!(out.checked.as_ref().is_some_and(|(_, c)| c.feasible));
    let cost = out.problem.evaluate(&out.decision).pseudo_cost;
    assert!(cost < start_cost, "{cost} vs {start_cost}");
    assert!(
        !out.report.points.is_empty(),
        "the violating instants are priced"
    );
    assert!(out.report.rounds >= 1);
    // The same stage twice gives the same plan (the task's seed drives both stages).
    let again = polish_stage(start.clone()).unwrap();
    assert_eq!(again.decision, out.decision);

    // No polish, or rounds that ended infeasible: untouched.
    let off = crate::search::rounds::constraint_rounds(&polish_problem(0, 2), slow_path());
    let r = polish_stage(off.clone()).unwrap();
    assert_eq!((r.decision, r.report), (off.decision, off.report));
    let (_, infeasible) = infeasible_rounds(&f_max_between_the_nodes());
    let r = polish_stage(infeasible.clone()).unwrap();
    assert_eq!(
        (r.decision, r.report),
        (infeasible.decision, infeasible.report)
    );
}

#[test]
fn a_polished_point_that_passes_the_dense_check_is_kept_without_rounds() {
    // A short polish moves the slow path only a little: it still keeps `f_max`.
    let p = polish_problem(30, 2);
    let start = crate::search::rounds::constraint_rounds(&p, slow_path());
    let out = polish_stage(start.clone()).unwrap();
    assert_ne!(out.decision, start.decision, "the polish moved the point");
    assert!(out.report.polish_rounds.is_none());
    assert_eq!(out.report.points, start.report.points);
    assert!(
        out.problem.evaluate(&out.decision).pseudo_cost < p.evaluate(&start.decision).pseudo_cost
    );
    let (_, recheck) = dense_check(&p, &out.decision);
    assert!(recheck.feasible && out.checked.is_some_and(|(_, c)| c.feasible));
}

#[test]
fn a_polished_point_that_breaks_a_limit_between_the_nodes_is_polished_again_from_it() {
    // The construction of the test above: one polish from the slow path speeds it up
    // until `f_max` breaks between the nodes. With more passes the next polish starts
    // from that point with its violating instants priced.
    let one = polish_problem(1000, 4);
    let start = crate::search::rounds::constraint_rounds(&one, slow_path());
    let start_cost = one.evaluate(&start.decision).pseudo_cost;
    let through_rounds = polish_stage(start.clone()).unwrap();
    let rounds_cost = through_rounds
        .problem
        .evaluate(&through_rounds.decision)
        .pseudo_cost;
    let one_pass = through_rounds
        .report
        .polish
        .clone()
        .expect("the polish ran");
    assert_eq!((one_pass.passes, one_pass.points_added), (1, 0));
    assert!(!one_pass.kept, "{one_pass:?}");

    let p = polish_passes_problem(1000, 4, 4);
    let start = RoundsOutcome {
        problem: p.clone(),
        ..start
    };
    let out = polish_stage(start.clone()).unwrap();
    let report = out.report.polish.clone().expect("the polish ran");
    assert!(report.passes >= 2 && report.passes <= 4, "{report:?}");
    assert!(report.points_added > 0, "{report:?}");
    assert!(report.kept, "a pass's point passed: {report:?}");
    assert!(
        out.report.polish_rounds.is_none(),
        "no rounds after a pass that passed"
    );
    assert!(report.evaluations > 1000, "{report:?}");
    // The plan's point: within the limits on a fresh dense check, its instants priced,
    // cheaper than the rounds' point it started from and than the repair by the rounds
    // alone (measured when the test was written: 2 passes, 6157 against 7215 N·s).
    let (_, recheck) = dense_check(&p, &out.decision);
    assert!(recheck.feasible, "{:?}", recheck.violations);
    assert_eq!(out.report.points, out.problem.constraint_points());
    assert!(out.report.points.len() >= report.points_added);
    let cost = out.problem.evaluate(&out.decision).pseudo_cost;
    assert!(cost < start_cost, "{cost} vs {start_cost}");
    assert!(cost < rounds_cost, "{cost} vs {rounds_cost}");
    // Deterministic: the same stage twice gives the same point.
    let again = polish_stage(start).unwrap();
    assert_eq!(again.decision, out.decision);
}

#[test]
fn the_polish_passes_are_validated_by_name_and_priced_in_the_work_estimate() {
    let robot = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/robots/chapter-no-spin.json");
    let task = |search: &str| {
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0],
                "goal": [0.8, 0.1, 0.4, 0, 0, 0], "search": {{{search}}}}}"#,
            robot.display()
        );
        task::Task::parse(&text).and_then(|t| t.validate().map(|()| t))
    };
    let default = task(r#""polish": 100"#).unwrap();
    assert_eq!(default.search.polish_passes, task::DEFAULT_POLISH_PASSES);
    assert_eq!(
        task(r#""polish_passes": 64"#).unwrap().search.polish_passes,
        64
    );
    for bad in ["0", "65"] {
        match task(&format!(r#""polish_passes": {bad}"#)) {
            Err(task::TaskError::Invalid { field, problem }) => {
                assert_eq!(field, "search.polish_passes");
                assert!(problem.contains(bad), "{problem}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    // Each pass may spend the whole polish budget: the estimate grows with the passes,
    // and a polish beyond the work limit is refused naming it, not the swarm.
    let estimate = |search: &str| task::SizeEstimate::of(&task(search).unwrap(), 1);
    let (one, four) = (
        estimate(r#""polish": 1000, "polish_passes": 1"#),
        estimate(r#""polish": 1000, "polish_passes": 4"#),
    );
    assert!(one.polish_evaluations > 1000.0, "{one:?}");
    assert_eq!(four.polish_evaluations, 4.0 * one.polish_evaluations);
    assert_eq!(
        four.evaluations - one.evaluations,
        3.0 * one.polish_evaluations
    );
    assert_eq!(estimate("").polish_evaluations, 0.0);
    match task(r#""polish": 100000000000"#) {
        Err(task::TaskError::Invalid { field, problem }) => {
            assert_eq!(field, "search.polish");
            assert!(problem.contains("polish_passes"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
}
