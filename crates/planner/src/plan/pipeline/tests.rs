//! Tests of the global stage: restarts, independent swarms, the stop flag, basins and
//! the archive.

use super::*;
use crate::model::problem::points::tests::problem_on;
use crate::plan::{plan, plan_with_stop};
use std::sync::atomic::Ordering;

use crate::search::stage::StageName;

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
    let mut settings = crate::base::search_settings::swarm(&off.task().optimizer);
    settings.seed = off.task().seed;
    let swarm = pso::Solver::new(&settings, off.bounds())
        .initial_guess(off.straight_line_guess())
        .run(&off)
        .unwrap();
    let basins = crate::search::basins::distinct_starts(
        &swarm,
        off.bounds(),
        off.task().search.basins,
        off.shape_coordinates(),
    );
    let (want, _) = crate::search::refine::refine(&off, &basins)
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
            seen.push((pr.stage, pr.iteration, pr.best.is_finite()));
            if pr.iteration == 3 {
                stop.store(true, Ordering::Relaxed);
            }
        },
        &stop,
    )
    .unwrap();
    assert!(out.is_none(), "a stopped plan returns no plan");
    // The global stage's start (nothing evaluated yet), its iterations 0 (the initial
    // swarm) to 3, then nothing: the swarm did not go on to 40 and no later stage started.
    let g = StageName::Global;
    assert_eq!(
        seen,
        vec![
            (g, 0, false),
            (g, 0, true),
            (g, 1, true),
            (g, 2, true),
            (g, 3, true)
        ]
    );

    // Not stopped, every stage is reported once when it starts, in the pipeline's order
    // (no global restart: that stage runs only after infeasible rounds with points).
    let mut stages: Vec<StageName> = Vec::new();
    let never = AtomicBool::new(false);
    plan_with_stop(
        &p,
        |pr| {
            if stages.last() != Some(&pr.stage) {
                stages.push(pr.stage);
            }
        },
        &never,
    )
    .unwrap()
    .expect("not stopped");
    assert_eq!(
        stages,
        [
            StageName::Global,
            StageName::Rounds,
            StageName::BasinFallback,
            StageName::CheaperBasin,
            StageName::Polish,
            StageName::FinalTiming
        ]
    );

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
    let others = crate::search::basins::distinct_starts(
        &multi.swarm,
        three.bounds(),
        3,
        three.shape_coordinates(),
    );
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
    let mut settings = crate::base::search_settings::swarm(&p.task().optimizer);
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

#[test]
fn relaxed_swarms_are_the_relaxed_task_s_and_the_refinement_prices_the_task_itself() {
    // The time cost with `f_max` 1600 N (the ends need 1503 N at rest), so the limit binds
    // the travel time; two 10 × 8 swarms and a 200-evaluation refinement keep it fast.
    let task = |f_max: f64, swarm_factor: &str| {
        problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "cost": "time",
                   "limits": {{"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0,
                               "f_max": {f_max}}},
                   "optimizer": {{"particles": 10, "max_iterations": 8, "stall": null}},
                   "refine": {{"evaluations": 200}},
                   "search": {{"starts": 2,
                               "continuation": {{"f_max_factor": 1.2{swarm_factor}}}}}"#
            ),
        )
    };
    let relaxed = task(1600.0, r#", "swarm_f_max_factor": 2.0"#);
    let r = global_stage_on(&relaxed, 1);
    // Every swarm is the swarm of the task with `f_max` doubled, bit for bit.
    let doubled = global_stage_on(&task(3200.0, ""), 1);
    assert_eq!(r.starts, doubled.starts);
    assert_eq!(r.swarm.history, doubled.swarm.history);
    assert_eq!(r.swarm.best_position, doubled.swarm.best_position);
    // Construction: the relaxed limit changes what the swarms find.
    let plain = global_stage_on(&task(1600.0, ""), 1);
    assert_ne!(r.starts, plain.starts, "f_max does not bind the swarms");
    // From the basins on, the task itself prices: every refinement run starts from its
    // basin at its price on the task (the first swarm's best is one of the basins), the
    // best swarm's best is dearer there than its relaxed price, and the kept point
    // carries the task's price.
    let rep = r.refine.as_ref().unwrap();
    let first = relaxed
        .evaluate(&relaxed.project(&r.swarm.best_position))
        .pseudo_cost;
    assert!(rep.basins.iter().any(|b| b.cost_before == first), "{first}");
    let best_relaxed = r
        .starts
        .iter()
        .map(|s| s.best)
        .fold(f64::INFINITY, f64::min);
    assert!(rep.cost_before > best_relaxed, "priced on the task");
    assert_eq!(rep.cost_after, relaxed.evaluate(&r.refined).pseudo_cost);
    // The same on 2 threads.
    let two = global_stage_on(&relaxed, 2);
    assert_eq!((two.starts, two.refined), (r.starts, r.refined));
}
