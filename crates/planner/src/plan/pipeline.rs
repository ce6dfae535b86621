//! The stages of a plan in order: the global search (`search::global`), the
//! constraint-point rounds and their repairs (global restart, basin fallback, cheaper
//! basin, polish), and the final timing and dense check.

use crate::base::search_settings;
use crate::base::trajectory::EvaluatedRow;
use crate::check::dense;
use crate::check::dense::DenseCheck;
use crate::check::instants;
use crate::model::problem::Problem;
use crate::model::problem::points;
use crate::plan::report::OptimizerReport;
use crate::plan::report::Plan;
use crate::retime::final_plan;
use crate::retime::report::TimingReport;
use crate::search::global::GlobalOutcome;
use crate::search::global::global_stage;
use crate::search::refine;
use crate::search::rounds;
use crate::search::rounds::BasinFallback;
use crate::search::rounds::CheaperBasin;
use crate::search::rounds::GlobalRestart;
use crate::search::rounds::PolishReport;
use crate::search::rounds::RoundsOutcome;
use crate::search::stage::{Progress, Runner, Stage, StageName};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// [`plan_with_stop`](crate::plan::plan_with_stop) with `guess` as the swarm's particle 0 (the straight line, or
/// under `dominate_uniform` the uniform-clock plan's decision).
pub(crate) fn plan_from(
    problem: &Problem,
    mut progress: impl FnMut(&Progress),
    stop: &AtomicBool,
    guess: Vec<f64>,
) -> Result<Option<Plan>, pso::PsoError> {
    let start = Instant::now();
    let mut settings = search_settings::swarm(&problem.task().optimizer);
    settings.seed = problem.task().seed;
    settings.record_history = true;
    let mut runner = Runner::new(stop, &mut progress, settings.max_iterations);
    let Some(GlobalOutcome {
        swarm: result,
        refined,
        refine,
        starts,
        alternatives,
    }) = runner.run(Global {
        problem,
        settings: &settings,
        guess,
    })?
    else {
        return Ok(None);
    };
    // Continuous-feasibility stage (search/rounds.rs): constraint-point rounds from the refined
    // point, then the repairs. `best` is the final decision vector.
    let refined_cost = problem.evaluate(&refined).pseudo_cost;
    let Some(mut rounds) = runner.run(Step(StageName::Rounds, || {
        Ok(rounds::constraint_rounds(problem, refined))
    }))?
    else {
        return Ok(None);
    };
    if restart_needed(&rounds) {
        let Some(r) = runner.run(Step(StageName::GlobalRestart, || {
            global_restart(&settings, rounds)
        }))?
        else {
            return Ok(None);
        };
        rounds = r;
    }
    let Some(rounds) = runner.run(Step(StageName::BasinFallback, || {
        Ok(basin_fallback(problem, rounds, &alternatives))
    }))?
    else {
        return Ok(None);
    };
    let Some(rounds) = runner.run(Step(StageName::CheaperBasin, || {
        Ok(cheaper_basin(problem, rounds, &alternatives, refined_cost))
    }))?
    else {
        return Ok(None);
    };
    let Some(rounds) = runner.run(Step(StageName::Polish, || polish_stage(rounds)))? else {
        return Ok(None);
    };
    let Some((rounds, rows, check, timing, output_samples)) =
        runner.run(Step(StageName::FinalTiming, || Ok(final_timing(rounds))))?
    else {
        return Ok(None);
    };
    let (problem, best) = (&rounds.problem, rounds.decision.clone());
    let evaluation = problem.evaluate(&best);
    let spline = problem.spline(&best);
    let dim = problem.dim();
    let control_points = (-1..=(spline.n_segments() as isize + 1))
        .map(|k| {
            let c = spline.control_point(k).expect("index in range");
            let (x, _, _) = problem.task_state(c, &vec![0.0; dim], &vec![0.0; dim]);
            x.iter().copied().collect()
        })
        .collect();
    Ok(Some(Plan {
        on_bound: problem.on_bound(&best),
        constraint_rounds: rounds.report,
        decision: best,
        evaluation,
        check,
        rows,
        output_samples,
        optimizer: OptimizerReport {
            evaluations: result.evaluations,
            iterations: result.iterations,
            stop_reason: result.stop_reason,
            wall_time_s: start.elapsed().as_secs_f64(),
            restarts: starts,
        },
        history: result
            .history
            .unwrap_or_default()
            .iter()
            .map(|h| h.best_cost)
            .collect(),
        control_points,
        timing,
        refine,
        dominance: None,
    }))
}

/// A stage of the pipeline that is one call, which neither polls the stop flag nor
/// reports progress itself: its name and the call.
struct Step<F>(StageName, F);

impl<T, F: FnOnce() -> Result<T, pso::PsoError>> Stage for Step<F> {
    type Output = T;
    fn name(&self) -> StageName {
        self.0
    }
    fn run(self, _: &mut Runner<'_>) -> Result<T, pso::PsoError> {
        (self.1)()
    }
}

/// The global stage of the plan (`search::global`), its main swarm reported per
/// iteration and stopped by the runner's flag.
struct Global<'p> {
    problem: &'p Problem,
    settings: &'p pso::Settings,
    guess: Vec<f64>,
}

impl Stage for Global<'_> {
    type Output = GlobalOutcome;
    fn name(&self) -> StageName {
        StageName::Global
    }
    fn run(self, runner: &mut Runner<'_>) -> Result<GlobalOutcome, pso::PsoError> {
        let (problem, stop) = (self.problem, runner.stop_flag());
        // The progress report's feasibility flag of the best point, evaluated again only
        // when the best point moved (most iterations keep it): one serial evaluation per
        // iteration otherwise.
        let mut flagged: Option<(Vec<f64>, bool)> = None;
        let observer = pso::ControlFn(|info: &pso::IterationInfo<'_>| {
            let feasible = match &flagged {
                Some((x, f)) if x.as_slice() == info.best_position => *f,
                _ => {
                    let f = problem.evaluate(info.best_position).violations.is_clean();
                    flagged = Some((info.best_position.to_vec(), f));
                    f
                }
            };
            runner.report(|p| {
                p.iteration = info.iteration;
                p.best = info.best_cost;
                p.feasible = feasible;
                p.evaluations = info.evaluations;
            });
            if runner.stopped() {
                pso::Control::Stop
            } else {
                pso::Control::Continue
            }
        });
        global_stage(problem, self.settings, self.guess, observer, stop)
    }
}

/// The final rows of the rounds' decision and their dense check (with the continuous
/// singularity test and the time scaling), the timing report and the samples of the
/// output: the final timing where the task's timing gives one, else the dense check's
/// rows on the uniform clock.
type FinalTiming = (
    RoundsOutcome,
    Vec<EvaluatedRow>,
    DenseCheck,
    Option<TimingReport>,
    usize,
);

fn final_timing(mut rounds: RoundsOutcome) -> FinalTiming {
    let (problem, best) = (&rounds.problem, rounds.decision.clone());
    let (rows, check, timing, output_samples) = match final_plan::final_rows(problem, &best) {
        Some((rows, mut check, timing)) => {
            instants::apply_det_refinement(problem, &best, &mut check);
            dense::fill(problem, &rows, &mut check);
            let n = check.samples;
            (rows, check, timing, n)
        }
        None => {
            // The rounds' last dense check is of this decision: not repeated.
            let (dense_rows, mut check) = match rounds.checked.take() {
                Some(c) => c,
                None => instants::dense_check(problem, &best),
            };
            dense::fill(problem, &dense_rows, &mut check);
            let n = problem.task().resolution.output_samples;
            let rows = if n == check.samples {
                dense_rows // the same instants
            } else {
                dense::sample(problem, &best, n).0
            };
            (rows, check, None, n)
        }
    };
    (rounds, rows, check, timing, output_samples)
}

/// Whether the rounds ended infeasible with constraint points in use, the case for
/// [`global_restart`] (without points the restart would see the same problem).
fn restart_needed(rounds: &RoundsOutcome) -> bool {
    rounds.checked.as_ref().is_some_and(|(_, c)| !c.feasible) && !rounds.report.points.is_empty()
}

/// The global restart after rounds that ended infeasible: that usually means the swarm's
/// basin is on the wrong side of a limit (two legs passing through each other), which a
/// local re-optimisation cannot leave. Run the [`global_stage`] once more on the problem
/// with the constraint points priced (`settings`' seed + 1, the rounds' point as the
/// initial guess), then the rounds; keep its result only if it passes the dense check.
/// Either way `global_restart` of the report says what it did.
fn global_restart(
    settings: &pso::Settings,
    mut rounds: RoundsOutcome,
) -> Result<RoundsOutcome, pso::PsoError> {
    let mut again = settings.clone();
    again.seed = settings.seed.wrapping_add(1);
    again.record_history = false;
    let with_points = &rounds.problem;
    let stage = global_stage(
        with_points,
        &again,
        rounds.decision.clone(),
        pso::NoObserver,
        &AtomicBool::new(false),
    )?;
    let second = rounds::constraint_rounds(with_points, stage.refined);
    let feasible = second.feasible();
    let restart = GlobalRestart {
        feasible,
        evaluations: stage.swarm.evaluations
            + stage.refine.map_or(0, |r| r.evaluations)
            + second.report.evaluations,
    };
    if feasible {
        let mut report = second.report.clone();
        report.after(&rounds.report);
        rounds = RoundsOutcome { report, ..second };
    }
    rounds.report.global_restart = Some(restart);
    Ok(rounds)
}

/// The basin fallback after constraint-point rounds that ended infeasible (after the
/// global restart, if it ran): the rounds are run again from each other candidate of the
/// multi-basin refinement (`alternatives`, cheapest first) on the problem without
/// points, and the first whose rounds end feasible becomes the plan. The rounds repair
/// the point they are given locally; when its basin is on the wrong side of a limit, no
/// local repair leaves it, while another basin the refinement reached may be
/// repairable. A feasible plan is worth more than a cheaper infeasible one. (Measured:
/// `force-constant-step` seed 14 ended with `f_max` broken by 754 N after 8 rounds and
/// the restart; the rounds from its third candidate end feasible at 61 679, 0.97 % above
/// the reference best; docs/log/planner.md.) A plan whose rounds ended feasible and a
/// one-basin plan are untouched, bit for bit. On success the report adds the first
/// rounds' to the fallback's (as the restart does) and keeps `global_restart`;
/// `basin_fallback` says what was done (absent when nothing was).
fn basin_fallback(
    problem: &Problem,
    mut rounds: RoundsOutcome,
    alternatives: &[Vec<f64>],
) -> RoundsOutcome {
    let infeasible = rounds.checked.as_ref().is_some_and(|(_, c)| !c.feasible);
    if !infeasible || alternatives.is_empty() {
        return rounds;
    }
    let mut evaluations = 0;
    for (k, x) in alternatives.iter().enumerate() {
        let mut other = rounds::constraint_rounds(problem, x.clone());
        evaluations += other.report.evaluations;
        if other.feasible() {
            other.report.after(&rounds.report);
            other.report.basin_fallback = Some(BasinFallback {
                tried: k + 1,
                feasible: true,
                evaluations,
            });
            return other;
        }
    }
    rounds.report.basin_fallback = Some(BasinFallback {
        tried: alternatives.len(),
        feasible: false,
        evaluations,
    });
    rounds
}

/// The cheaper-basin repair after constraint-point rounds that ended feasible: the
/// refinement keeps the cheapest refined point that passes the dense check, so a cheaper
/// basin whose refined point breaks a limit between the nodes is dropped although the
/// rounds could often repair it at a small price. When the cheapest other candidate
/// (`alternatives[0]`) is cheaper than the refined point the rounds started from
/// (`refined_cost`), the rounds are run from it too, on the problem without points, and
/// their result replaces the plan's when it ends feasible at a lower pseudo-cost.
/// (Measured: `force-varied-step` seed 8 kept a 45 313 basin over a 42 919 one that
/// failed the dense check; with the repair it plans 43 044; docs/log/planner.md.) At most
/// one extra rounds run, only when such a candidate exists; a one-basin plan is
/// untouched. `cheaper_basin` of the report says what was done (absent when nothing
/// was); when kept, the report adds the first rounds to the new ones.
fn cheaper_basin(
    problem: &Problem,
    rounds: RoundsOutcome,
    alternatives: &[Vec<f64>],
    refined_cost: f64,
) -> RoundsOutcome {
    let Some(cheaper) = alternatives.first() else {
        return rounds;
    };
    if !rounds.feasible() || problem.evaluate(cheaper).pseudo_cost >= refined_cost {
        return rounds;
    }
    let other = rounds::constraint_rounds(problem, cheaper.clone());
    let (mut rounds, repair) = keep_if_cheaper(rounds, other);
    rounds.report.cheaper_basin = Some(repair);
    rounds
}

/// The rounds `other`, run from a repair's candidate (`cheaper_basin`, `polish_stage`),
/// replace `rounds` when they end feasible at a lower pseudo-cost, their report then
/// adding `rounds`' ([`crate::search::rounds::RoundsReport::after`]). Returns the outcome kept
/// and the repair's record.
fn keep_if_cheaper(
    rounds: RoundsOutcome,
    mut other: RoundsOutcome,
) -> (RoundsOutcome, CheaperBasin) {
    let evaluations = other.report.evaluations;
    let kept = other.feasible() && other.final_cost() < rounds.final_cost();
    let outcome = if kept {
        other.report.after(&rounds.report);
        other
    } else {
        rounds
    };
    (outcome, CheaperBasin { kept, evaluations })
}

/// The optional polish (`search.polish`) after the constraint-point rounds, when they
/// ended feasible: the refinement stops on its budget far from converged, and the rounds'
/// repair is a short local swarm, so a CMA-ES from the rounds' point on the problem with
/// the points priced usually goes further. A polished point that passes the dense check
/// is kept. One that breaks a limit between the nodes is polished again
/// (`search.polish_passes` runs in all): its violating instants are added to the
/// constraint points and the next run starts from it, so the run keeps what it gained
/// and only has to step back from the limits it broke. The last pass's point that passes
/// is kept when it is cheaper than the rounds' point. When no pass's point passes, the
/// rounds run again from the last one (on the problem with every point added) and their
/// result is kept when it ends feasible at a lower pseudo-cost. (Measured on
/// `force-varied`: with a larger polish budget seed 1 lost its whole polish to a
/// dense-check failure, "The polish through the rounds"; with the rounds as the only
/// repair the median stayed 0.40 % above the reference, with 4 passes 0.07 %, "Polish
/// passes", docs/log/planner.md.) `polish` of the report says what the passes did and
/// `polish_rounds` whether those rounds ran and were kept.
fn polish_stage(mut rounds: RoundsOutcome) -> Result<RoundsOutcome, pso::PsoError> {
    if !rounds.feasible() {
        return Ok(rounds);
    }
    let passes = rounds.problem.task().search.polish_passes.max(1);
    let mut problem = rounds.problem.clone();
    let mut from = rounds.decision.clone();
    let mut report = PolishReport {
        passes: 0,
        points_added: 0,
        kept: false,
        evaluations: 0,
    };
    let last = loop {
        let Some((x, r)) = refine::polish(&problem, &from)? else {
            return Ok(rounds);
        };
        report.passes += 1;
        report.evaluations += r.evaluations;
        // The polish never ends above its start. On the first pass, at it, the point is
        // the rounds' own; a later pass starts from a point that failed the check.
        if report.passes == 1 && r.cost_after >= r.cost_before {
            return Ok(rounds);
        }
        // The check the rounds use: under the time-optimal timing that of its final
        // timing (the uniform clock's check would not be the plan's), else the uniform
        // clock's.
        let (rows, check, clock) = final_plan::rounds_check(&problem, &x);
        if check.feasible {
            // The first pass's point is cheaper than its start on the same problem.
            report.kept =
                report.passes == 1 || problem.evaluate(&x).pseudo_cost < rounds.final_cost();
            if report.kept {
                rounds.report.points = problem.constraint_points().to_vec();
                rounds.problem = problem;
                rounds.decision = x;
                rounds.checked = Some((rows, check));
            }
            rounds.report.polish = Some(report);
            return Ok(rounds);
        }
        if report.passes >= passes {
            break x;
        }
        let new = rounds::violating_points(&problem, &rows, &check, &clock);
        let before = problem.constraint_points().len();
        let points = points::merge_points(problem.constraint_points(), new);
        if points.len() == before {
            break x; // nothing the penalties could see: the rounds decide
        }
        report.points_added += points.len() - before;
        problem = problem.with_constraint_points(points, problem.point_margin());
        from = x;
    };
    let again = rounds::constraint_rounds(&problem, last);
    let (mut rounds, repair) = keep_if_cheaper(rounds, again);
    rounds.report.polish_rounds = Some(repair);
    rounds.report.polish = Some(report);
    Ok(rounds)
}

#[cfg(test)]
mod repair_tests;
#[cfg(test)]
mod tests;
