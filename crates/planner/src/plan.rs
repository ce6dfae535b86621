//! The plan of a problem: the stages in order (`pipeline`), under `dominate_uniform`
//! twice (`dominance`), and what a plan reports (`report`).

use std::sync::atomic::AtomicBool;

use crate::model::problem::Problem;

pub(crate) mod dominance;
pub(crate) mod pipeline;
pub(crate) mod report;

use crate::search::stage::Progress;
use dominance::requested;
use pipeline::plan_from;
use report::Plan;

/// Optimise the problem with its task's settings and seed; `progress` is called once per
/// iteration.
///
/// # Errors
/// [`pso::PsoError`] for invalid optimiser settings (already validated with the task, so
/// in practice unreachable).
pub fn plan(problem: &Problem, progress: impl FnMut(&Progress)) -> Result<Plan, pso::PsoError> {
    let never = AtomicBool::new(false);
    Ok(plan_with_stop(problem, progress, &never)?.expect("the stop flag is never set"))
}

/// [`plan`] that gives up when `stop` is set (by another thread, a signal handler or the
/// `progress` callback): the swarm ends after the iteration in which it sees the flag, and
/// the stages after it (refinement, constraint-point rounds, final timing) are skipped.
/// Returns `Ok(None)` when stopped: a plan cut short is not a plan (its limits were never
/// dense-checked), so nothing is returned to be written. With `stop` never set it is
/// [`plan`], bit for bit.
///
/// # Errors
/// As [`plan`].
pub fn plan_with_stop(
    problem: &Problem,
    progress: impl FnMut(&Progress),
    stop: &AtomicBool,
) -> Result<Option<Plan>, pso::PsoError> {
    if requested(problem) {
        return dominance::plan(problem, progress, stop);
    }
    plan_from(problem, progress, stop, problem.straight_line_guess())
}
