//! The global stage of a plan: the swarm (and under `search.restarts` the extra swarms on
//! the budget the stall rule saved, under `search.starts` independent full-budget
//! swarms), then the local refinement from the best swarm's best and its other distinct
//! optima.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::model::problem::Problem;
use crate::search::basins;
use crate::search::refine;
use crate::search::refine::RefineReport;
use crate::search::refine::subdivide;
use serde::Serialize;

/// One swarm of a multi-start global stage (`optimizer.restarts` of the summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartReport {
    /// The swarm's seed.
    pub seed: u64,
    /// Its best pseudo-cost (before the refinement; under
    /// `search.continuation.swarm_f_max_factor` priced with the swarms' relaxed `f_max`).
    pub best: f64,
    /// Its objective evaluations.
    pub evaluations: u64,
    /// Its iterations after the initial swarm.
    pub iterations: usize,
    /// Which rule stopped it.
    pub stop_reason: pso::StopReason,
}

/// The seed of extra swarm `k` (1, 2, …) of a multi-start global stage: the task seed
/// plus `k` times the 64-bit golden-ratio constant, a stream unrelated to the global
/// restart's `seed + 1`.
fn restart_seed(seed: u64, k: u64) -> u64 {
    seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The seed of independent swarm `j` (1, 2, …) of `search.starts`: the task seed plus
/// `j` times another odd 64-bit constant (splitmix64's), a stream apart from the
/// restarts' and from the global restart's `seed + 1`.
fn start_seed(seed: u64, j: u64) -> u64 {
    seed.wrapping_add(j.wrapping_mul(0xBF58_476D_1CE4_E5B9))
}

/// The fewest iterations an extra swarm may be given: below twice the stall window the
/// swarm could barely leave its initial spread before the stall rule may end it, so the
/// saved evaluations are not worth a start.
fn min_restart_iterations(settings: &pso::Settings) -> usize {
    2 * settings
        .stall
        .map_or(task::DEFAULT_STALL.iterations, |s| s.iterations)
}

/// What [`global_stage`] found.
pub(crate) struct GlobalOutcome {
    /// The swarm's run.
    pub(crate) swarm: pso::PsoResult,
    /// The refined best point (the swarm's best with `"refine": false`).
    pub(crate) refined: Vec<f64>,
    /// The refinement's report (`None` with `"refine": false`).
    pub(crate) refine: Option<RefineReport>,
    /// Every swarm run, the first included, under `search.restarts` > 0 or
    /// `search.starts` > 1 (empty otherwise).
    pub(crate) starts: Vec<StartReport>,
    /// The refinement's candidates not kept, cheapest first (search/refine.rs,
    /// `refine_keeping_alternatives`; empty with one basin or `"refine": false`).
    pub(crate) alternatives: Vec<Vec<f64>>,
}

/// The global stage, shared by the main run and the global restart: the swarm with
/// `settings` from `guess` (particle 0); under `search.restarts` > 0, while the last
/// swarm stopped on the stall rule and left at least [`min_restart_iterations`]
/// iterations of the budget `particles × (1 + max_iterations)`, another swarm from the
/// same guess with seed [`restart_seed`] and what is left; under `search.starts` = K > 1,
/// K − 1 more swarms with the full budget each (seeds [`start_seed`]), the stop flag
/// ending them early; then the local refinement (search/refine.rs, a small-step CMA-ES) from
/// the best swarm's best, which is never worse than it, and under `search.basins` > 1
/// from its other distinct personal bests (and the other swarms' bests) too
/// (search/basins.rs), the best refined point kept. Under
/// `search.continuation.swarm_f_max_factor` every swarm prices the task with `f_max`
/// multiplied by it, and its costs (the history, the starts' bests) are relaxed prices.
pub(crate) fn global_stage<B: pso::Observer>(
    problem: &Problem,
    settings: &pso::Settings,
    guess: Vec<f64>,
    observer: B,
    stop: &AtomicBool,
) -> Result<GlobalOutcome, pso::PsoError> {
    // Under `search.continuation.swarm_f_max_factor` the swarms price the task with a
    // relaxed force limit (search/refine/continuation.rs); their bests are the refinement's
    // basins, and every point from there on is priced on `problem` itself.
    let relaxed = problem
        .task()
        .search
        .continuation
        .as_ref()
        .and_then(|c| c.swarm_f_max_factor)
        .map(|k| problem.with_f_max_factor(k));
    let swarm_problem = relaxed.as_ref().unwrap_or(problem);
    let swarm = pso::Solver::new(settings, problem.bounds())
        .initial_guess(guess.clone())
        .observer(observer)
        .run(swarm_problem)?;
    let restarts = problem.task().search.restarts;
    let report = |seed: u64, r: &pso::PsoResult| StartReport {
        seed,
        best: r.best_cost,
        evaluations: r.evaluations,
        iterations: r.iterations,
        stop_reason: r.stop_reason,
    };
    let mut starts = Vec::new();
    let mut best_extra: Option<pso::PsoResult> = None;
    if restarts > 0 {
        starts.push(report(settings.seed, &swarm));
        // Iterations used so far, each swarm's initial evaluation counted as one.
        let mut used = 1 + swarm.iterations;
        let mut evaluations = swarm.evaluations;
        let mut last_stop = swarm.stop_reason;
        for k in 1..=restarts as u64 {
            // The new swarm's initial evaluation takes one of the iterations left.
            let left = (settings.max_iterations + 1).saturating_sub(used + 1);
            let evals_left = settings
                .max_evaluations
                .map(|m| m.saturating_sub(evaluations));
            if last_stop != pso::StopReason::Stall
                || left < min_restart_iterations(settings)
                || evals_left.is_some_and(|e| e < settings.particles as u64)
            {
                break;
            }
            let mut again = settings.clone();
            again.seed = restart_seed(settings.seed, k);
            again.max_iterations = left;
            again.max_evaluations = evals_left;
            again.record_history = false;
            let extra = pso::Solver::new(&again, problem.bounds())
                .initial_guess(guess.clone())
                .run(swarm_problem)?;
            starts.push(report(again.seed, &extra));
            used += 1 + extra.iterations;
            evaluations += extra.evaluations;
            last_stop = extra.stop_reason;
            // Strictly better only: ties keep the earlier swarm.
            if extra.best_cost < best_extra.as_ref().map_or(swarm.best_cost, |b| b.best_cost) {
                best_extra = Some(extra);
            }
        }
    }
    // `search.starts` > 1: independent swarms with the full budget each (the first is
    // `swarm`); the best one's point is refined, and every swarm's best joins the
    // candidates of the multi-basin refinement (a basin the best swarm never saw).
    let n_starts = problem.task().search.starts;
    let mut independent = Vec::new();
    for j in 1..n_starts as u64 {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let mut again = settings.clone();
        again.seed = start_seed(settings.seed, j);
        again.record_history = false;
        let stop_check = pso::ControlFn(|_: &pso::IterationInfo<'_>| {
            if stop.load(Ordering::Relaxed) {
                pso::Control::Stop
            } else {
                pso::Control::Continue
            }
        });
        let extra = pso::Solver::new(&again, problem.bounds())
            .initial_guess(guess.clone())
            .observer(stop_check)
            .run(swarm_problem)?;
        independent.push((again.seed, extra));
    }
    if !independent.is_empty() {
        if starts.is_empty() {
            starts.push(report(settings.seed, &swarm));
        }
        for (seed, r) in &independent {
            starts.push(report(*seed, r));
        }
    }
    let mut best = best_extra.as_ref().unwrap_or(&swarm);
    for (_, r) in &independent {
        // Strictly better only: ties keep the earlier swarm.
        if r.best_cost < best.best_cost {
            best = r;
        }
    }
    let pooled;
    if !independent.is_empty() {
        let mut p = best.clone();
        let bests = std::iter::once(&swarm)
            .chain(best_extra.as_ref())
            .chain(independent.iter().map(|(_, r)| r))
            .map(|r| pso::PersonalBest {
                position: r.best_position.clone(),
                cost: r.best_cost,
            });
        // Into the list the basins are drawn from: the archive when the swarm kept one.
        let list = if p.archive.is_empty() {
            &mut p.personal_bests
        } else {
            &mut p.archive
        };
        *list = bests.chain(list.iter().cloned()).collect();
        pooled = p;
        best = &pooled;
    }
    let basins = basins::distinct_starts(
        best,
        problem.bounds(),
        problem.task().search.basins,
        problem.shape_coordinates(),
    );
    let (mut refined, mut refine, mut alternatives) =
        match refine::refine_keeping_alternatives(problem, &basins)? {
            Some((x, report, others)) => (x, Some(report), others),
            None => (problem.project(&best.best_position), None, Vec::new()),
        };
    // A refined point that breaks a limit between the nodes: refine again with the
    // limits priced between them too (search/refine/subdivide.rs); its result replaces the
    // refined point and its candidates the alternatives.
    if let Some(((x, _, others), sub)) = subdivide::refine_subdivided(problem, &basins, &refined)? {
        refined = x;
        alternatives = others;
        if let Some(r) = refine.as_mut() {
            r.subdivision = Some(sub);
        }
    }
    Ok(GlobalOutcome {
        swarm,
        refined,
        refine,
        starts,
        alternatives,
    })
}
