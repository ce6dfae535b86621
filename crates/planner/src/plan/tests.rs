use super::*;
use crate::constraints::tests::{TIME_PLAN, force_peaks, problem_on};
use crate::rounds::{RoundsOutcome, RoundsReport, dense_check};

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
    let points = crate::constraints::violating_instants(&p, &rows, &check, p.travel_time(&d));
    assert!(
        !points.is_empty(),
        "construction: the violation must be seen"
    );
    let with = p.with_constraint_points(points.clone(), 0.0);
    let checked = dense_check(&with, &d);
    let mut settings = p.task().optimizer.clone();
    settings.seed = p.task().seed;
    let outcome = RoundsOutcome {
        problem: with,
        decision: d,
        checked: Some(checked),
        report: RoundsReport {
            rounds: 1,
            max_rounds: 2,
            points,
            feasible_after: vec![false, false],
            evaluations: 0,
            skipped: None,
            global_restart: None,
            basin_fallback: None,
            cheaper_basin: None,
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
        Some(crate::rounds::BasinFallback {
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
    let feasible = crate::rounds::constraint_rounds(&p, slow_path());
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
    let feasible = crate::rounds::constraint_rounds(&p, slow_path());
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
    assert!(crate::refine::polish(&on(""), &d).unwrap().is_none());
    let p = on(r#", "search": {"polish": 120}"#);
    let (x, r) = crate::refine::polish(&p, &d)
        .unwrap()
        .expect("polish is on");
    assert!(r.evaluations <= 120 && r.evaluations > 1, "{r:?}");
    assert!(r.cost_after <= r.cost_before, "{r:?}");
    assert_eq!(p.evaluate(&x).pseudo_cost, r.cost_after);
}

use crate::test_pool::in_pool;

#[test]
fn restarts_spend_only_the_saved_budget_off_is_the_single_swarm_and_threads_do_not_matter() {
    // A small swarm (10 × 60) with a loose stall rule (3 iterations below 50 %
    // relative improvement) so that it stops early and leaves iterations for a
    // restart; a 200-evaluation refinement keeps the test fast.
    let task = |restarts: usize| {
        problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "optimizer": {{"particles": 10, "max_iterations": 60,
                      "stall": {{"iterations": 3, "tolerance": 0.5}}}},
                   "refine": {{"evaluations": 200}}, "search": {{"restarts": {restarts}}}"#
            ),
        )
    };
    let off = task(0);
    let single = global_stage_on(&off, 1);
    assert!(single.starts.is_empty(), "off: no per-start report");
    // Off is exactly the stage before restarts existed: one swarm, its best (and its
    // other distinct optima, `search.basins`) refined.
    let mut settings = off.task().optimizer.clone();
    settings.seed = off.task().seed;
    let swarm = pso::Solver::new(&settings, off.bounds())
        .initial_guess(off.straight_line_guess())
        .run(&off)
        .unwrap();
    let basins = crate::basins::distinct_starts(
        &swarm,
        off.bounds(),
        off.task().search.basins,
        off.shape_coordinates(),
    );
    let (want, _) = crate::refine::refine(&off, &basins)
        .unwrap()
        .expect("refine is on");
    assert_eq!(single.refined, want, "bit for bit");
    assert_eq!(
        single.swarm.stop_reason,
        pso::StopReason::Stall,
        "construction"
    );

    let on = task(3);
    let multi = global_stage_on(&on, 1);
    assert!(
        multi.starts.len() >= 2,
        "the saved iterations must buy a restart"
    );
    assert_eq!(multi.starts[0].evaluations, single.swarm.evaluations);
    assert_eq!(
        multi.starts[0].best, single.swarm.best_cost,
        "the first swarm is the same"
    );
    let spent: u64 = multi.starts.iter().map(|s| s.evaluations).sum();
    assert!(
        spent <= 10 * (1 + 60),
        "within the budget of the single swarm: {spent}"
    );
    let seeds: std::collections::BTreeSet<u64> = multi.starts.iter().map(|s| s.seed).collect();
    assert_eq!(
        seeds.len(),
        multi.starts.len(),
        "each start has its own seed"
    );
    let two = refined_from_the_best_swarm_whatever_the_threads(&on, &multi);
    assert_eq!(
        two.alternatives, multi.alternatives,
        "same fallbacks on 2 threads"
    );
}

/// The refinement of a multi-swarm stage starts from the best swarm and is never worse
/// than it, and the stage on 2 threads has the same swarms and refined point; returns
/// the 2-thread stage.
fn refined_from_the_best_swarm_whatever_the_threads(
    on: &Problem,
    multi: &GlobalOutcome,
) -> GlobalOutcome {
    let best = multi
        .starts
        .iter()
        .map(|s| s.best)
        .fold(f64::INFINITY, f64::min);
    assert!(on.evaluate(&multi.refined).pseudo_cost <= best);
    let two = global_stage_on(on, 2);
    assert_eq!(two.starts, multi.starts, "same swarms on 2 threads");
    assert_eq!(
        two.refined, multi.refined,
        "same refined point on 2 threads"
    );
    two
}

#[test]
fn independent_starts_each_spend_the_full_budget_and_threads_do_not_matter() {
    // 10 × 8 swarms without a stall rule, so that every swarm runs its full budget; a
    // 200-evaluation refinement keeps the test fast.
    let task = |starts: usize| {
        problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "optimizer": {{"particles": 10, "max_iterations": 8, "stall": null}},
                   "refine": {{"evaluations": 200}}, "search": {{"starts": {starts}}}"#
            ),
        )
    };
    let single = global_stage_on(&task(1), 1);
    assert!(single.starts.is_empty(), "one start: no per-start report");
    let on = task(3);
    let multi = global_stage_on(&on, 1);
    assert_eq!(multi.starts.len(), 3, "one report per swarm");
    assert_eq!(
        multi.starts[0].best, single.swarm.best_cost,
        "the first swarm is the single swarm"
    );
    for s in &multi.starts {
        assert_eq!(
            s.evaluations,
            10 * (1 + 8),
            "each swarm its full budget: {s:?}"
        );
    }
    let seeds: std::collections::BTreeSet<u64> = multi.starts.iter().map(|s| s.seed).collect();
    assert_eq!(seeds.len(), 3, "each swarm its own seed");
    assert!(
        multi.starts[1..]
            .iter()
            .any(|s| s.best != multi.starts[0].best),
        "the other swarms are not copies of the first"
    );
    let two = refined_from_the_best_swarm_whatever_the_threads(&on, &multi);
    assert_eq!(
        two.alternatives, multi.alternatives,
        "same fallbacks on 2 threads"
    );
}

/// The stop flag, set by the progress callback at iteration 3, ends the swarm after that
/// iteration and skips every later stage; never set, `plan_with_stop` is `plan`.
#[test]
fn a_set_stop_flag_ends_the_plan_after_the_iteration_that_sees_it() {
    let p = problem_on(
        "chapter-no-spin.json",
        r#", "optimizer": {"particles": 10, "max_iterations": 40, "stall": null}, "refine": {"evaluations": 200}"#,
    );
    let stop = AtomicBool::new(false);
    let mut seen = Vec::new();
    let out = plan_with_stop(
        &p,
        |pr| {
            seen.push(pr.iteration);
            if pr.iteration == 3 {
                stop.store(true, Ordering::Relaxed);
            }
        },
        &stop,
    )
    .unwrap();
    assert!(out.is_none(), "a stopped plan returns no plan");
    // Iterations 0 (the initial swarm) to 3, then nothing: the swarm did not go on to 40.
    assert_eq!(seen, vec![0, 1, 2, 3]);

    let never = AtomicBool::new(false);
    let a = plan_with_stop(&p, |_| {}, &never)
        .unwrap()
        .expect("not stopped");
    let b = plan(&p, |_| {}).unwrap();
    assert_eq!(a.decision, b.decision);
    assert_eq!(a.optimizer.evaluations, b.optimizer.evaluations);
    assert_eq!(a.optimizer.iterations, 40);
}

#[test]
fn basins_refine_distinct_personal_bests_keep_the_best_and_threads_do_not_matter() {
    // A small swarm (10 × 20) still spread over the box, so its personal bests are
    // distinct; a 200-evaluation refinement per basin keeps the test fast.
    let task = |basins: usize| {
        problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "optimizer": {{"particles": 10, "max_iterations": 20}},
                   "refine": {{"evaluations": 200}}, "search": {{"basins": {basins}}}"#
            ),
        )
    };
    let one = task(1);
    let single = global_stage_on(&one, 1);
    let r1 = single.refine.clone().expect("refine is on");
    assert!(
        r1.basins.is_empty() && r1.basin.is_none(),
        "one basin: no list"
    );

    let three = task(3);
    let multi = global_stage_on(&three, 1);
    let r3 = multi.refine.clone().expect("refine is on");
    assert_eq!(
        r3.basins.len(),
        3,
        "construction: 3 distinct personal bests"
    );
    // The same swarm; the first basin is its best, refined as with one basin.
    assert_eq!(multi.swarm.best_position, single.swarm.best_position);
    assert_eq!(multi.swarm.personal_bests, single.swarm.personal_bests);
    assert_eq!(r3.basins[0].cost_before, single.swarm.best_cost);
    assert_eq!(r3.basins[0].cost_after, r1.cost_after);
    assert_eq!(r3.cost_before, r1.cost_before);
    assert_eq!(
        r3.evaluations,
        r3.basins.iter().map(|b| b.evaluations).sum::<u64>()
    );
    let others =
        crate::basins::distinct_starts(&multi.swarm, three.bounds(), 3, three.shape_coordinates());
    for (b, start) in r3.basins.iter().zip(&others) {
        assert_eq!(b.cost_before, three.evaluate(start).pseudo_cost);
        assert!(b.cost_after <= b.cost_before, "each refinement never worse");
    }
    let chosen = r3.basin.expect("several basins");
    let lowest = r3
        .basins
        .iter()
        .map(|b| b.cost_after)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r3.basins[chosen].cost_after, lowest, "the best one is kept");
    if !r3.rejected_infeasible {
        assert_eq!(three.evaluate(&multi.refined).pseudo_cost, lowest);
        assert!(lowest <= r1.cost_after, "never worse than one basin");
    }
    // The fallback candidates: the other refined points and the swarm's best, cheapest
    // first, the kept point not among them; none with one basin.
    assert!(single.alternatives.is_empty(), "one basin: no fallback");
    assert!(
        !multi.alternatives.is_empty() && multi.alternatives.len() <= 3,
        "{} candidates",
        multi.alternatives.len()
    );
    assert!(!multi.alternatives.contains(&multi.refined));
    let costs: Vec<f64> = multi
        .alternatives
        .iter()
        .map(|x| three.evaluate(x).pseudo_cost)
        .collect();
    assert!(
        costs.windows(2).all(|w| w[0] <= w[1]),
        "cheapest first: {costs:?}"
    );
    let mut expected: Vec<f64> = r3
        .basins
        .iter()
        .enumerate()
        .filter(|&(i, _)| r3.rejected_infeasible || i != chosen)
        .map(|(_, b)| b.cost_after)
        .chain((!r3.rejected_infeasible).then_some(r3.cost_before))
        .collect();
    expected.sort_by(f64::total_cmp);
    expected.dedup();
    let mut got = costs.clone();
    got.dedup();
    assert_eq!(got, expected, "the refined points and the swarm's best");

    let two = global_stage_on(&three, 2);
    assert_eq!(
        two.refined, multi.refined,
        "same refined point on 2 threads"
    );
    let r3_two = two.refine.expect("refine is on");
    assert_eq!(r3_two.basins, r3.basins, "same basins on 2 threads");
    assert_eq!(r3_two.basin, r3.basin);
    assert_eq!(
        two.alternatives, multi.alternatives,
        "same fallbacks on 2 threads"
    );
}

/// The global stage of `p` with its task's optimizer settings and seed, from the
/// straight-line guess, on a pool of `threads` threads (the restarts and basins tests).
fn global_stage_on(p: &Problem, threads: usize) -> GlobalOutcome {
    let mut settings = p.task().optimizer.clone();
    settings.seed = p.task().seed;
    in_pool(threads, || {
        global_stage(
            p,
            &settings,
            p.straight_line_guess(),
            pso::NoObserver,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap()
    })
}

#[test]
fn with_an_archive_the_basins_start_from_its_members_whatever_the_threads() {
    let p = problem_on(
        "chapter-no-spin.json",
        r#", "optimizer": {"particles": 10, "max_iterations": 20,
                           "archive": {"capacity": 8, "separation": 0.3}},
           "refine": {"evaluations": 200}, "search": {"basins": 3}"#,
    );
    let one = global_stage_on(&p, 1);
    let archive = &one.swarm.archive;
    assert!(archive.len() >= 3, "{} members", archive.len());
    assert_eq!(archive[0].position, one.swarm.best_position);
    // The refinement's starts are the archive's first three (30 % apart, so all distinct
    // at the basins' 5 %), not the final personal bests.
    let r = one.refine.clone().expect("refine is on");
    assert_eq!(r.basins.len(), 3);
    for (b, m) in r.basins.iter().zip(archive) {
        assert_eq!(b.cost_before, m.cost);
        assert_eq!(b.cost_before, p.evaluate(&m.position).pseudo_cost);
    }
    let two = global_stage_on(&p, 2);
    assert_eq!(
        two.swarm.archive, one.swarm.archive,
        "same archive on 2 threads"
    );
    assert_eq!(two.refined, one.refined, "same refined point on 2 threads");
}

#[test]
fn every_independent_swarms_best_is_a_refinement_start_with_or_without_an_archive() {
    // As many basins as the planner accepts, so that every distinct candidate is
    // refined: the other swarms' bests must be among the starts, which they are not when
    // only the best swarm's own list is drawn from.
    for archive in ["", r#", "archive": {"capacity": 8, "separation": 0.3}"#] {
        let p = problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "optimizer": {{"particles": 10, "max_iterations": 8, "stall": null{archive}}},
                   "refine": {{"evaluations": 100}}, "search": {{"starts": 3, "basins": 64}}"#
            ),
        );
        let stage = global_stage_on(&p, 1);
        let r = stage.refine.expect("refine is on");
        assert_eq!(stage.starts.len(), 3);
        for s in &stage.starts {
            assert!(
                r.basins.iter().any(|b| b.cost_before == s.best),
                "archive {archive:?}: swarm {} (best {}) not refined: {:?}",
                s.seed,
                s.best,
                r.basins
            );
        }
    }
}
