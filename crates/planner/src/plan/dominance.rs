//! `{"timing": {"time-optimal": {"dominate_uniform": true}}}` (issue 10, mixed tasks): a
//! plan no worse than the uniform-clock plan in both travel time and energy.
//!
//! The mixed cost `μλ·T + (1 − μ)E` weighs time against energy, and under the
//! time-optimal option the swarm buys time with energy wherever the front allows (at
//! μ = 0.6 one second is worth 345 J): the option's plans are faster and cheaper in the
//! mixed cost, but may spend more energy than the uniform clock's. With this key the
//! planner
//! 1. plans the task under the uniform clock (the plan the task gives without the
//!    option, same seed and settings, in the same search box);
//! 2. plans it again under the option from that plan's decision (particle 0), with the
//!    mixed cost plus a graded penalty for a travel time or an energy above the first
//!    plan's (the swarm's estimates of both, [`price`](crate::model::problem::price::price));
//! 3. times the second plan's final path with the candidates of the mixed cost (uniform
//!    clock, slowed optimum, mixed-cost optimum), preferring those no worse than the
//!    first plan on their dense rows; where none is, the mixed-cost programme again with
//!    less weight on time (bisected over [`BISECTION_STEPS`](crate::model::problem::price::BISECTION_STEPS) steps, the cheapest
//!    dominating member kept), as the bound in energy is what a high μ presses against;
//! 4. keeps the second plan if it passes the dense check with a travel time and an energy
//!    no greater than the first plan's; otherwise the first plan.
//!
//! So the result never spends more time or energy than the uniform-clock plan, and is
//! the cheapest in the mixed cost that the search found among the plans that do not.
//! It costs two plans.

use std::sync::atomic::AtomicBool;

use crate::plan::report::DominanceReport;

use crate::model::problem::Bound;
use crate::model::problem::Problem;
use crate::model::problem::price::dominates;
use crate::model::problem::price::energy_of;
use crate::plan::pipeline;
use crate::plan::report::Plan;
use crate::retime::final_plan;
use crate::search::stage::Progress;
use task::TimingSpec;

/// Whether the task asks for it.
pub(crate) fn requested(problem: &Problem) -> bool {
    matches!(problem.task().timing, TimingSpec::TimeOptimal(o) if o.dominate_uniform)
        && problem.dominance().is_none()
}

/// Travel time, energy and mixed cost of a plan on its rows and dense check.
fn measured(problem: &Problem, plan: &Plan) -> (f64, f64, f64) {
    let t = plan.rows.last().map_or(0.0, |r| r.row.t) - plan.rows.first().map_or(0.0, |r| r.row.t);
    let e = final_plan::dense_energy(problem, &plan.rows, &plan.check);
    (
        t,
        e,
        final_plan::dense_cost(problem, &plan.rows, &plan.check),
    )
}

/// The two plans and the choice (module docs). `Ok(None)` when stopped.
pub(crate) fn plan(
    problem: &Problem,
    mut progress: impl FnMut(&Progress),
    stop: &AtomicBool,
) -> Result<Option<Plan>, pso::PsoError> {
    let uniform = problem.with_uniform_clock();
    let Some(first) =
        pipeline::plan_from(&uniform, &mut progress, stop, uniform.straight_line_guess())?
    else {
        return Ok(None);
    };
    let swarm = uniform.evaluate(&first.decision);
    // The dense reference: the uniform clock's rows of the first plan (their energy is the
    // dense check's, the same measure the final timing compares its candidates by).
    let (t_u, e_u, cost_u) = measured(&uniform, &first);
    let bound = Bound {
        swarm_t_f: swarm.travel_time,
        swarm_energy: energy_of(&uniform, &swarm),
        t_f: t_u,
        energy: e_u,
    };
    let option = problem.with_dominance(bound);
    let Some(mut second) =
        pipeline::plan_from(&option, &mut progress, stop, first.decision.clone())?
    else {
        return Ok(None);
    };
    let (t_o, e_o, cost_o) = measured(&option, &second);
    let keep_second = second.check.feasible && dominates(&option, t_o, e_o);
    let mut report = DominanceReport {
        uniform_t_f: t_u,
        uniform_energy_j: e_u,
        uniform_cost: cost_u,
        uniform_feasible: first.check.feasible,
        option_t_f: t_o,
        option_energy_j: e_o,
        option_cost: cost_o,
        option_feasible: second.check.feasible,
        kept: "option plan".into(),
    };
    if keep_second {
        second.dominance = Some(report);
        Ok(Some(second))
    } else {
        report.kept = "uniform-clock plan".into();
        let mut first = first;
        first.dominance = Some(report);
        Ok(Some(first))
    }
}

#[cfg(test)]
mod tests;
