//! One plan's outcome, the record that the measurement, the tables and the reference file
//! share.

/// One plan's outcome.
#[derive(Debug, Clone)]
pub(crate) struct Run {
    pub(crate) task: String,
    pub(crate) control_points: usize,
    pub(crate) simpson: usize,
    pub(crate) factor: u32,
    pub(crate) seed: u64,
    pub(crate) feasible: bool,
    pub(crate) cost: f64,
    pub(crate) swarm_cost: f64,
    /// After the refinement, before the constraint-point rounds.
    pub(crate) refine_cost: f64,
    pub(crate) wall_s: f64,
    pub(crate) refine_wall_s: f64,
    /// Planned under `"timing": "time-optimal"`.
    pub(crate) time_optimal: bool,
    /// What the dense check found violated (`;`-separated; empty when feasible).
    pub(crate) violations: String,
}
