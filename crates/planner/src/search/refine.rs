//! The local refinement stage after the swarm (issue 9): a small-step CMA-ES
//! (`crates/cmaes`) from the swarm's best point over the same search box and the same
//! pseudo-cost. Each run keeps the best point it evaluated (its start is one), but the
//! stage keeps the lowest refined point that passes the dense check, which may cost more
//! than a lower one that fails it, and the continuation's first runs price a relaxed
//! `f_max`: "never worse" holds for one run on its own problem, not for the stage.
//!
//! Task option `refine`: `false` (off), absent or `true` (on with [`default_refine`]), or
//! an object whose keys override those defaults (`{"evaluations": 5000, "sigma": 0.01}`;
//! the keys of [`cmaes::Settings`]; its `seed` is replaced by the task's `seed`).

use std::time::Instant;

use serde::Serialize;
use task::{ContinuationSpec, RefineSpec, default_refine};

use crate::base::search_settings;
use crate::check::dense;
use crate::model::problem::Problem;
use crate::retime::final_plan;

pub(crate) mod continuation;
#[cfg(test)]
mod continuation_tests;
#[cfg(test)]
mod steps_tests;
pub(crate) mod subdivide;

/// What the refinement did, for `summary.json` (`"refine"`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RefineReport {
    /// Objective evaluations (the starts' included; of every basin's run with
    /// `search.basins` > 1).
    pub evaluations: u64,
    /// CMA-ES generations (of every basin's run).
    pub generations: usize,
    /// Pseudo-cost of the swarm's best point.
    pub cost_before: f64,
    /// Pseudo-cost after refinement (`≤ cost_before`).
    pub cost_after: f64,
    /// Which rule stopped the run (the chosen basin's).
    pub stop_reason: cmaes::StopReason,
    /// The refined point failed the dense check where the swarm's passed it, so the
    /// swarm's point was kept (`cost_after = cost_before`).
    pub rejected_infeasible: bool,
    /// Index in [`RefineReport::basins`] of the refined point kept (absent with one
    /// run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basin: Option<usize>,
    /// Every refined basin in order, the swarm's best first, each once per initial step
    /// (`refine.sigma`, then `search.extra_sigmas`) (absent with one run).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub basins: Vec<BasinReport>,
    /// The subdivided refinement (`resolution.refine_subdivision`; search/refine.rs
    /// `subdivide`), run when the refined point above broke a limit between the nodes;
    /// its result is then the stage's. Absent when not run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subdivision: Option<SubdivisionReport>,
    /// Wall time of the stage, s (not deterministic).
    pub wall_time_s: f64,
}

/// One basin's refinement (`refine.basins` of the summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BasinReport {
    /// Pseudo-cost of its start (a personal best of the swarm).
    pub cost_before: f64,
    /// Its refined pseudo-cost.
    pub cost_after: f64,
    /// Its evaluations.
    pub evaluations: u64,
    /// Its initial step, a fraction of each box width: `refine.sigma`, or one of
    /// `search.extra_sigmas` (each basin is refined once per step, in that order), or
    /// `search.continuation.sigma` for a second-stage run.
    pub sigma: f64,
    /// Under `search.continuation`, a first-stage run (refined on the relaxed force
    /// limit): its end point's relaxed pseudo-cost. Its `cost_before` and `cost_after`
    /// are its start's and end point's pseudo-costs on the task itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relaxed_cost: Option<f64>,
    /// Under `search.continuation`, a second-stage run: the index (in this list) of the
    /// first-stage run whose end point it started from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continued_from: Option<usize>,
}

/// [`refine_keeping_alternatives`] without the alternatives: the shape for the tests that
/// only need the kept point.
///
/// # Errors
/// As [`refine_keeping_alternatives`].
#[cfg(test)]
pub(crate) fn refine(
    problem: &Problem,
    starts: &[Vec<f64>],
) -> Result<Option<(Vec<f64>, RefineReport)>, pso::PsoError> {
    Ok(refine_keeping_alternatives(problem, starts)?.map(|(x, r, _)| (x, r)))
}

/// Refine `starts` (the swarm's best decision vector first, then the other distinct
/// optima of `search.basins`, search/basins.rs) each with the CMA-ES, once from `refine.sigma`
/// and once from each of `search.extra_sigmas`, and keep the lowest refined pseudo-cost
/// (ties: the earlier run); `None` when `refine` is off. A refined point
/// that fails the dense check is dropped for the swarm's best when that passes it. With
/// one start this is the single refinement of the swarm's best.
///
/// Also returns the other candidates it had: every basin's refined point and the swarm's
/// best (`starts[0]`) except the one kept, in the order of their pseudo-costs (ties:
/// refined points in basin order, then the swarm's best). They are the fallbacks of a
/// plan whose constraint-point rounds end infeasible (plan/pipeline.rs, `basin_fallback`); empty
/// with one basin refined at one step.
///
/// # Errors
/// [`pso::PsoError::InvalidSetting`] (`"refine"`) if the CMA-ES rejects its settings or
/// start point, which the task validation and the swarm (whose points lie in the box)
/// rule out.
pub(crate) fn refine_keeping_alternatives(
    problem: &Problem,
    starts: &[Vec<f64>],
) -> Result<Option<RefinedWithAlternatives>, pso::PsoError> {
    let RefineSpec::On(settings) = &problem.task().refine else {
        return Ok(None);
    };
    refine_with(
        problem,
        starts,
        search_settings::cmaes(settings),
        &problem.task().search.extra_sigmas,
        problem.task().search.continuation.as_ref(),
        Acceptance::DenseCheck,
    )
    .map(Some)
}

/// The kept point, its report and the other candidates ([`refine_keeping_alternatives`]).
pub(crate) type RefinedWithAlternatives = (Vec<f64>, RefineReport, Vec<Vec<f64>>);

/// The polish after the constraint-point rounds (`search.polish` evaluations, the
/// refinement's other settings, or the default refinement's with `"refine": false`);
/// `None` when `search.polish` is 0. Its point is the lowest the CMA-ES evaluated (never
/// worse than `start`), **not** dense-checked: the plan checks it and, when it breaks a
/// limit between the nodes, runs the rounds from it (plan/pipeline.rs `polish_stage`).
///
/// # Errors
/// As [`refine_keeping_alternatives`].
pub(crate) fn polish(
    problem: &Problem,
    start: &[f64],
) -> Result<Option<(Vec<f64>, RefineReport)>, pso::PsoError> {
    let evaluations = problem.task().search.polish;
    if evaluations == 0 {
        return Ok(None);
    }
    let base = search_settings::cmaes(&match &problem.task().refine {
        RefineSpec::On(s) => s.clone(),
        RefineSpec::Off => default_refine(),
    });
    refine_with(
        problem,
        &[start.to_vec()],
        cmaes::Settings {
            evaluations,
            ..base
        },
        &[],
        None,
        Acceptance::Lowest,
    )
    .map(|(x, r, _)| Some((x, r)))
}

/// One CMA-ES run per start and initial step (each with the task's seed): `settings`
/// from each start, then with each of `extra_sigmas` in its place (`search.extra_sigmas`),
/// in that order. With a `continuation` these runs price the relaxed force limit, their
/// end points are priced again on `problem`, and the `continuation.runs` lowest relaxed
/// ones are refined again on `problem` (appended, lowest first). The best refined kept,
/// then the acceptance rule against `starts[0]`; the other candidates as in
/// [`refine_keeping_alternatives`].
fn refine_with(
    problem: &Problem,
    starts: &[Vec<f64>],
    settings: cmaes::Settings,
    extra_sigmas: &[f64],
    continuation: Option<&ContinuationSpec>,
    accept: Acceptance,
) -> Result<RefinedWithAlternatives, pso::PsoError> {
    let clock = Instant::now();
    let settings = cmaes::Settings {
        seed: problem.task().seed,
        ..settings
    };
    let fail = |e: String| pso::PsoError::InvalidSetting {
        setting: "refine",
        problem: e,
    };
    let b = problem.bounds();
    let bounds = cmaes::Bounds::new(b.lower().to_vec(), b.upper().to_vec())
        .map_err(|e| fail(e.to_string()))?;
    let cost = |x: &[f64]| problem.evaluate(x).pseudo_cost;
    // Every point kept carries the travel time it is priced at (model/problem/shortest_time.rs;
    // the identity unless the time is derived from the shape).
    let starts: Vec<Vec<f64>> = starts.iter().map(|s| problem.project(s)).collect();
    let sigmas: Vec<f64> = std::iter::once(settings.sigma)
        .chain(extra_sigmas.iter().copied())
        .collect();
    // The problem the first runs price: the relaxed one under a continuation.
    let relaxed = continuation.map(|c| problem.with_f_max_factor(c.f_max_factor));
    let first = relaxed.as_ref().unwrap_or(problem);
    let first_cost = |x: &[f64]| first.evaluate(x).pseudo_cost;
    // Run `i` is start `i / sigmas.len()` at step `sigmas[i % sigmas.len()]`.
    let mut runs = Vec::with_capacity(starts.len() * sigmas.len());
    for start in &starts {
        for &sigma in &sigmas {
            let settings = cmaes::Settings {
                sigma,
                ..settings.clone()
            };
            let mut run = cmaes::Solver::new(&settings, &bounds)
                .run(start, &first_cost)
                .map_err(|e| fail(e.to_string()))?;
            run.best_position = problem.project(&run.best_position);
            runs.push(run);
        }
    }
    let mut basins: Vec<BasinReport> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| BasinReport {
            cost_before: r.start_cost,
            cost_after: r.best_cost,
            evaluations: r.evaluations,
            sigma: sigmas[i % sigmas.len()],
            relaxed_cost: None,
            continued_from: None,
        })
        .collect();
    let mut repricing = 0;
    if let Some(c) = continuation {
        let relaxed_costs: Vec<f64> = runs.iter().map(|r| r.best_cost).collect();
        let start_costs: Vec<f64> = starts.iter().map(|s| cost(s)).collect();
        for (i, (r, b)) in runs.iter_mut().zip(basins.iter_mut()).enumerate() {
            r.start_cost = start_costs[i / sigmas.len()];
            r.best_cost = cost(&r.best_position);
            b.relaxed_cost = Some(b.cost_after);
            (b.cost_before, b.cost_after) = (r.start_cost, r.best_cost);
        }
        repricing = (starts.len() + runs.len()) as u64;
        let second = cmaes::Settings {
            sigma: c.sigma,
            evaluations: c.evaluations.unwrap_or(settings.evaluations),
            ..settings.clone()
        };
        for i in continuation::lowest(&relaxed_costs, c.runs) {
            let mut run = cmaes::Solver::new(&second, &bounds)
                .run(&runs[i].best_position, &cost)
                .map_err(|e| fail(e.to_string()))?;
            run.best_position = problem.project(&run.best_position);
            basins.push(BasinReport {
                cost_before: run.start_cost,
                cost_after: run.best_cost,
                evaluations: run.evaluations,
                sigma: c.sigma,
                relaxed_cost: None,
                continued_from: Some(i),
            });
            runs.push(run);
        }
    }
    if runs.len() == 1 {
        basins.clear();
    }
    let start = &starts[0];
    let start_cost = runs[0].start_cost;
    let (evaluations, generations) = runs.iter().fold((repricing, 0), |(e, g), r| {
        (e + r.evaluations, g + r.generations)
    });
    // Acceptance: a lower pseudo-cost can come from the room between the nodes the cost
    // sees; never trade a plan that passes the dense check for one that does not. The
    // refined points below the swarm's best are tried from the lowest (ties: the earlier
    // basin) until one passes the dense check; if none does, the swarm's best when it
    // passes, else the lowest refined point.
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| runs[a].best_cost.total_cmp(&runs[b].best_cost));
    let lowest = order[0];
    let (passing, rejected_infeasible) = match accept {
        Acceptance::DenseCheck => {
            let passing = order
                .iter()
                .copied()
                .take_while(|&i| runs[i].best_cost < start_cost)
                .find(|&i| dense_feasible(problem, &runs[i].best_position));
            let improved = runs[lowest].best_cost < start_cost;
            (
                passing,
                improved && passing.is_none() && dense_feasible(problem, start),
            )
        }
        Acceptance::Lowest => (Some(lowest), false),
    };
    let chosen = passing.unwrap_or(lowest);
    // The candidates not kept, cheapest first (a stable sort: refined points in basin
    // order, then the swarm's best, among equal costs). Only with several runs: one
    // basin at one step is the refinement of before, which had no fallback.
    let alternatives = if runs.len() > 1 {
        let mut others: Vec<(f64, &[f64])> = runs
            .iter()
            .enumerate()
            .filter(|&(i, _)| rejected_infeasible || i != chosen)
            .map(|(_, r)| (r.best_cost, r.best_position.as_slice()))
            .collect();
        if !rejected_infeasible {
            others.push((start_cost, start.as_slice()));
        }
        others.sort_by(|a, b| a.0.total_cmp(&b.0));
        let kept = if rejected_infeasible {
            start.as_slice()
        } else {
            runs[chosen].best_position.as_slice()
        };
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(others.len());
        for (_, x) in others {
            if x != kept && !out.iter().any(|o| o.as_slice() == x) {
                out.push(x.to_vec());
            }
        }
        out
    } else {
        Vec::new()
    };
    let r = runs.swap_remove(chosen);
    let (best, cost_after) = if rejected_infeasible {
        (start.to_vec(), start_cost)
    } else {
        (r.best_position, r.best_cost)
    };
    let report = RefineReport {
        evaluations,
        generations,
        cost_before: start_cost,
        cost_after,
        stop_reason: r.stop_reason,
        rejected_infeasible,
        basin: (!basins.is_empty()).then_some(chosen),
        basins,
        subdivision: None,
        wall_time_s: clock.elapsed().as_secs_f64(),
    };
    Ok((best, report, alternatives))
}

/// How [`refine_with`] chooses among its refined points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Acceptance {
    /// The lowest that passes the dense check (the refinement's rule, above).
    DenseCheck,
    /// The lowest, unchecked: the caller checks it (the polish, plan/pipeline.rs `polish_stage`).
    Lowest,
}

/// The plan's dense check of `x` (the time-optimal one under that timing), as
/// [`crate::plan()`] runs it.
fn dense_feasible(problem: &Problem, x: &[f64]) -> bool {
    match final_plan::final_rows(problem, x) {
        Some((_, check, _)) => check.feasible,
        None => {
            let (rows, failed) = dense::sample(problem, x, problem.task().resolution.check_samples);
            dense::check(problem, &rows, failed).feasible
        }
    }
}

/// `refine.subdivision` of `summary.json`: the second refinement's run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SubdivisionReport {
    /// Constraint points it priced (the problem's own included).
    pub points: usize,
    /// Pseudo-cost of its result on the problem with those points.
    pub cost_after: f64,
    /// Its objective evaluations (every start's).
    pub evaluations: u64,
    /// Whether its result passes the dense check.
    pub feasible: bool,
    /// Wall time, s (not deterministic).
    pub wall_time_s: f64,
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use task::{Task, TaskError};

    pub(in crate::search::refine) fn task_json(extra: &str) -> String {
        let robot = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/robots/chapter-no-spin.json");
        format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                "optimizer": {{"particles": 8, "max_iterations": 6}}{extra}}}"#,
            robot.display()
        )
    }

    pub(in crate::search::refine) fn task(extra: &str) -> Result<Task, TaskError> {
        let t: Task = serde_json::from_str(&task_json(extra)).map_err(TaskError::Parse)?;
        t.validate()?;
        Ok(t)
    }

    /// The problem of [`task`] on its robot.
    pub(in crate::search::refine) fn problem(extra: &str) -> Problem {
        let t = task(extra).unwrap();
        let robot = dynamics::Robot::from_file(&t.robot).unwrap();
        Problem::new(t, robot).unwrap()
    }

    /// Starts inside the box, each the same fraction of the way along every coordinate.
    pub(in crate::search::refine) fn starts_at(p: &Problem, fractions: &[f64]) -> Vec<Vec<f64>> {
        let b = p.bounds();
        let at = |f: f64| -> Vec<f64> {
            b.lower()
                .iter()
                .zip(b.upper())
                .map(|(l, u)| l + f * (u - l))
                .collect()
        };
        fractions.iter().map(|&f| at(f)).collect()
    }

    #[test]
    fn option_parses_off_default_and_overrides() {
        assert_eq!(task("").unwrap().refine, RefineSpec::On(default_refine()));
        assert_eq!(
            task(r#", "refine": true"#).unwrap().refine,
            RefineSpec::On(default_refine())
        );
        assert_eq!(
            task(r#", "refine": false"#).unwrap().refine,
            RefineSpec::Off
        );
        let t = task(r#", "refine": {"evaluations": 500, "sigma": 0.1}"#).unwrap();
        assert_eq!(
            t.refine,
            RefineSpec::On(task::RefineSettings {
                evaluations: 500,
                sigma: 0.1,
                ..default_refine()
            })
        );
        // Round trip through serde, as a task is written back.
        for spec in [RefineSpec::Off, t.refine.clone()] {
            let back: RefineSpec =
                serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
            assert_eq!(back, spec);
        }
    }

    #[test]
    fn bad_options_name_the_field() {
        for (extra, field) in [
            (r#", "refine": {"sigma": 0}"#, "refine.sigma"),
            (r#", "refine": {"sigma": 2}"#, "refine.sigma"),
            (r#", "refine": {"evaluations": 0}"#, "refine.evaluations"),
            (r#", "refine": {"population": 1}"#, "refine.population"),
        ] {
            match task(extra) {
                Err(TaskError::Invalid { field: f, .. }) => assert_eq!(f, field, "{extra}"),
                other => panic!("{extra}: {other:?}"),
            }
        }
        for extra in [
            r#", "refine": {"evaluatons": 10}"#,
            r#", "refine": "yes""#,
            r#", "refine": {"sigma": "big"}"#,
        ] {
            let e = task(extra).unwrap_err().to_string();
            assert!(e.contains("refine"), "{extra}: {e}");
        }
    }

    /// The stage never makes the swarm's point worse, reports what it did, and is off
    /// when asked.
    #[test]
    fn plan_refines_and_reports() {
        let robot = |t: &Task| dynamics::Robot::from_file(&t.robot).unwrap();
        let t = task(r#", "refine": {"evaluations": 300}"#).unwrap();
        let p = Problem::new(t.clone(), robot(&t)).unwrap();
        let plan = crate::plan(&p, |_| {}).unwrap();
        let r = plan.refine.clone().expect("refine is on");
        assert!(r.cost_after <= r.cost_before);
        // 300 per refined basin (`search.basins`, the default's distinct optima).
        assert!(r.evaluations <= 300 * r.basins.len().max(1) as u64 && r.evaluations > 1);
        // The plan is the refined point, unless the rounds repaired a cheaper basin the
        // acceptance rule dropped (plan/pipeline.rs `cheaper_basin`), which is then cheaper.
        if plan
            .constraint_rounds
            .cheaper_basin
            .as_ref()
            .is_some_and(|c| c.kept)
        {
            assert!(plan.evaluation.pseudo_cost < r.cost_after);
        } else {
            assert_eq!(plan.evaluation.pseudo_cost, r.cost_after);
        }
        let json = serde_json::to_value(plan.summary(&p)).unwrap();
        assert_eq!(json["refine"]["cost_after"], r.cost_after);
        assert_eq!(json["refine"]["evaluations"], r.evaluations);
        assert_eq!(json["refine"]["rejected_infeasible"], r.rejected_infeasible);
        if r.rejected_infeasible {
            assert_eq!(r.cost_after, r.cost_before);
        }

        let t = task(r#", "refine": false"#).unwrap();
        let p = Problem::new(t.clone(), robot(&t)).unwrap();
        let off = crate::plan(&p, |_| {}).unwrap();
        assert!(off.refine.is_none());
        assert!(
            serde_json::to_value(off.summary(&p))
                .unwrap()
                .get("refine")
                .is_none()
        );
        // The same swarm (same seed) started both: refinement can only have helped.
        assert_eq!(off.evaluation.pseudo_cost, r.cost_before);
        assert!(plan.evaluation.pseudo_cost <= off.evaluation.pseudo_cost);
    }
}
