//! The swarm's price of `dominate_uniform` (`plan/dominance.rs`): a travel time or energy
//! above the uniform-clock plan's bound is penalised like a limit, and a final timing
//! must dominate the bound.

use task::EnergyDefinition;

use super::Problem;
use crate::base::penalty::{Evaluation, penalty, pseudo_cost_of};
use crate::model::problem::Bound;

/// Bisection steps of the final timing's weight on time where no candidate dominates
/// (`retime/final_plan.rs`): each one dynamic programme and a dense check.
pub(crate) const BISECTION_STEPS: usize = 4;

/// The energy of the task's definition in an evaluation.
pub(crate) fn energy_of(problem: &Problem, e: &Evaluation) -> f64 {
    match problem.energy_definition() {
        EnergyDefinition::Mechanical => e.actuator_energy,
        EnergyDefinition::Literal => e.literal_energy,
        EnergyDefinition::Electrical => e.electrical_energy.unwrap_or(f64::NAN),
    }
}

/// Add the penalty for a travel time or an energy above the bound's swarm estimates
/// (graded like a limit: 1 % above costs the force weight), counted in
/// `violations.dominance`.
pub(crate) fn price(problem: &Problem, bound: &Bound, e: &mut Evaluation) {
    let task = problem.task();
    let (style, w) = (task.penalty.style, task.penalty.weights[4]);
    let mut count = 0;
    let p = penalty(
        style,
        w,
        e.travel_time - bound.swarm_t_f,
        bound.swarm_t_f,
        &mut count,
    ) + penalty(
        style,
        w,
        energy_of(problem, e) - bound.swarm_energy,
        bound.swarm_energy.abs(),
        &mut count,
    );
    if count > 0 {
        e.violations.dominance += count;
        e.penalty += p;
        e.pseudo_cost = pseudo_cost_of(e.pseudo_cost + p);
    }
}

/// Whether a final timing with this travel time and energy is no worse than the bound.
pub(crate) fn dominates(problem: &Problem, t_f: f64, energy: f64) -> bool {
    problem
        .dominance()
        .is_none_or(|b| t_f <= b.t_f && energy <= b.energy)
}
