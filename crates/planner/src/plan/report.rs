//! What a plan is and what `summary.json` says of it: [`Plan`], [`Summary`] and their
//! parts.

use serde::Serialize;
use task::{CostSpec, EnergyDefinition};

use crate::base::penalty::Evaluation;
use crate::base::penalty::ViolationCounts;
use crate::base::plan_dir::TrajectoryDigest;
use crate::base::trajectory::EvaluatedRow;
use crate::check::dense::DenseCheck;
use crate::model::problem::Problem;
use crate::retime::final_plan;
use crate::retime::report::TimingReport;
use crate::search::global::StartReport;
use crate::search::refine::RefineReport;
use crate::search::rounds::RoundsReport;

/// A finished plan: the optimiser's result, the best path's evaluation, the dense check
/// and the sampled trajectory.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The best decision vector (free control points, then `t_f` if free).
    pub decision: Vec<f64>,
    /// Its evaluation at the Simpson nodes.
    pub evaluation: Evaluation,
    /// The dense post-check.
    pub check: DenseCheck,
    /// The written trajectory with inverse dynamics: `resolution.output_samples` uniform
    /// instants from 0 to `t_f` (rows where the inverse dynamics fail are left out, as in
    /// the dense check); under the time-optimal timing, the re-timed check's rows.
    pub rows: Vec<EvaluatedRow>,
    /// The uniform instants [`Plan::rows`] were sampled on (`summary.json`'s
    /// `output_samples`, from which `stewart retime` takes its default rate).
    pub output_samples: usize,
    /// Optimiser statistics.
    pub optimizer: OptimizerReport,
    /// Best pseudo-cost per iteration (iteration 0 = initial swarm); under
    /// `search.continuation.swarm_f_max_factor` priced with the swarms' relaxed `f_max`.
    pub history: Vec<f64>,
    /// All `n + 3` control points of the path.
    pub control_points: Vec<Vec<f64>>,
    /// The final time-optimal timing (under `"timing": "time-optimal"`).
    pub timing: Option<TimingReport>,
    /// Decision coordinates that finished on their bound (see [`Problem::on_bound`]).
    pub on_bound: Vec<String>,
    /// What the constraint-point rounds did.
    pub constraint_rounds: RoundsReport,
    /// What the local refinement after the swarm did (`None` with `"refine": false`).
    pub refine: Option<RefineReport>,
    /// Under `dominate_uniform`: the two plans compared and the one kept (`plan/dominance.rs`).
    pub dominance: Option<DominanceReport>,
}

/// Optimiser statistics for the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizerReport {
    /// Objective evaluations.
    pub evaluations: u64,
    /// Iterations after the initial swarm.
    pub iterations: usize,
    /// Which rule stopped the run.
    pub stop_reason: pso::StopReason,
    /// Wall time of the optimisation and check, s (the only non-deterministic field).
    pub wall_time_s: f64,
    /// Every swarm of the main global stage in order, the first (whose figures the
    /// fields above and the history give) included, when `search.restarts` > 0 or
    /// `search.starts` > 1 (absent otherwise); the extra swarms of `restarts` come
    /// before the independent ones. The refined point is the best of them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub restarts: Vec<StartReport>,
}

/// The cost part of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostReport {
    /// `force`, `time`, `energy` or `mixed`.
    pub kind: String,
    /// The cost proper, of the plan that is written: under `"timing": "time-optimal"` it is
    /// measured on the written rows (the time cost is `t_f`), not the search's estimate.
    pub value: f64,
    /// Under `"timing": "time-optimal"`: the search's estimate of the cost (coarse timing
    /// grid, Simpson nodes), which `pseudo_cost` adds the penalty to (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search_value: Option<f64>,
    /// Penalty at the Simpson nodes (0 for a path feasible there).
    pub penalty: f64,
    /// `value + penalty` (`search_value + penalty` under the time-optimal timing): what was
    /// minimised.
    pub pseudo_cost: f64,
    /// `∫ Σ|f_i| dt`, N·s.
    pub force_integral_ns: f64,
    /// `∫ Σ|f_i l̇_i| dt`, J.
    pub actuator_energy_j: f64,
    /// `∫ fᵀ l̇ dt`, J (equals the potential-energy change for rest-to-rest paths).
    pub literal_energy_j: f64,
    /// Energy definition used by the energy and mixed costs.
    pub energy_definition: EnergyDefinition,
    /// Electrical energy drawn from the supply with regeneration, at the Simpson nodes
    /// (robots with actuator data only), J.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub electrical_energy_j: Option<f64>,
    /// `μ` of the mixed cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// `λ` of the mixed cost, J/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Crate version that made the plan.
    pub version: String,
    /// Optimiser seed.
    pub seed: u64,
    /// Whether the dense post-check found the trajectory within every limit and
    /// singularity-free.
    pub feasible: bool,
    /// What the dense check found violated.
    pub violations: Vec<String>,
    /// Cost and its terms.
    pub cost: CostReport,
    /// Travel time, s.
    pub t_f: f64,
    /// The dense post-check: worst values and margins.
    pub check: DenseCheck,
    /// Uniform instants of the rows of `trajectory.csv` (`resolution.output_samples`; the
    /// check's samples under the time-optimal timing).
    pub output_samples: usize,
    /// The record of `trajectory.csv` (rows, first and last `t`, bytes, SHA-256) that
    /// the readers of a plan directory check the file against.
    pub trajectory: TrajectoryDigest,
    /// Violations at the Simpson nodes the optimiser saw.
    pub node_violations: ViolationCounts,
    /// Optimiser statistics.
    pub optimizer: OptimizerReport,
    /// All `n + 3` control points `[px, py, pz, ψ, θ, φ]`.
    pub control_points: Vec<Vec<f64>>,
    /// The final time-optimal timing (under `"timing": "time-optimal"`; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingReport>,
    /// Decision coordinates (`P3.z`, `t_f`, …) that finished within
    /// [`crate::model::problem::ON_BOUND_FRACTION`] of their range from a bound of the search box.
    pub on_bound: Vec<String>,
    /// What the constraint-point rounds did.
    pub constraint_rounds: RoundsReport,
    /// The local refinement stage (absent with `"refine": false`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refine: Option<RefineReport>,
    /// Under `dominate_uniform`: the uniform-clock and time-optimal plans compared and the
    /// one kept (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominance: Option<DominanceReport>,
}

impl Plan {
    /// The summary written to `summary.json`.
    pub fn summary(&self, problem: &Problem) -> Summary {
        let task = problem.task();
        let (kind, mu, lambda) = match task.cost {
            CostSpec::Force => ("force", None, None),
            CostSpec::Time => ("time", None, None),
            CostSpec::Energy => ("energy", None, None),
            CostSpec::Mixed { mu, .. } => ("mixed", Some(mu), Some(problem.lambda())),
        };
        let e = &self.evaluation;
        let t_f = self.timing.as_ref().map_or(e.travel_time, |t| t.t_f_after);
        let written = self
            .timing
            .as_ref()
            .map(|t| written_cost(problem, &self.rows, &self.check, t));
        Summary {
            version: env!("CARGO_PKG_VERSION").into(),
            seed: task.seed,
            feasible: self.check.feasible,
            violations: self.check.violations.clone(),
            cost: CostReport {
                kind: kind.into(),
                value: written.unwrap_or(e.cost),
                search_value: written.map(|_| e.cost),
                penalty: e.penalty,
                pseudo_cost: e.pseudo_cost,
                force_integral_ns: e.force_integral,
                actuator_energy_j: e.actuator_energy,
                literal_energy_j: e.literal_energy,
                energy_definition: problem.energy_definition(),
                electrical_energy_j: e.electrical_energy,
                mu,
                lambda,
            },
            t_f,
            check: self.check.clone(),
            output_samples: self.output_samples,
            trajectory: TrajectoryDigest::of_rows(&self.rows),
            node_violations: e.violations,
            optimizer: self.optimizer.clone(),
            control_points: self.control_points.clone(),
            timing: self.timing.clone(),
            on_bound: self.on_bound.clone(),
            constraint_rounds: self.constraint_rounds.clone(),
            refine: self.refine.clone(),
            dominance: self.dominance.clone(),
        }
    }
}

/// What `dominate_uniform` compared and kept (`summary.json` `dominance`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DominanceReport {
    /// The uniform-clock plan's travel time, s.
    pub uniform_t_f: f64,
    /// Its energy on the dense check (the task's definition), J.
    pub uniform_energy_j: f64,
    /// Its mixed cost `μλ·T + (1 − μ)E` of those two.
    pub uniform_cost: f64,
    /// Whether it passed its dense check.
    pub uniform_feasible: bool,
    /// The time-optimal plan's travel time, s.
    pub option_t_f: f64,
    /// Its energy on the dense check, J.
    pub option_energy_j: f64,
    /// Its mixed cost.
    pub option_cost: f64,
    /// Whether it passed its dense check.
    pub option_feasible: bool,
    /// `"option plan"` (the second plan: feasible, no slower and no more energy; its
    /// final timing is whichever candidate won, `timing` absent where it is the uniform
    /// clock on its path) or `"uniform-clock plan"` (the first plan).
    pub kept: String,
}

/// The task's cost measured on a re-timed plan's written rows and dense check: `t_f` for
/// the time cost, the rows' trapezoid for the force integral, and the energy and mixed
/// cost as the final timing compares its candidates (`final_plan::dense_cost`).
fn written_cost(
    problem: &Problem,
    rows: &[EvaluatedRow],
    check: &DenseCheck,
    timing: &TimingReport,
) -> f64 {
    match problem.task().cost {
        CostSpec::Time => timing.t_f_after,
        CostSpec::Force => timing.force_integral_ns,
        CostSpec::Energy => final_plan::dense_energy(problem, rows, check),
        CostSpec::Mixed { .. } => final_plan::dense_cost(problem, rows, check),
    }
}
