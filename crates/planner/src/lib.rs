//! Singularity-free, dynamics-aware trajectory planning for Stewart–Gough platforms
//! (the chapter's Section 3).
//!
//! - [`Task`]: the task file (start and goal poses, travel time fixed or free, control
//!   points, orientation constant or varied, cost, limits of Eqs. 22–25, penalties of
//!   Eq. 31, resolution, optimiser settings, seed).
//! - [`Problem`]: decision vector ↔ rest-to-rest B-spline path (Eqs. 26–30), inverse
//!   dynamics at Simpson nodes (Eq. 13), costs (Eqs. 18–20, 36) and penalties (Eq. 31).
//! - [`plan()`]: particle swarm optimisation (Eqs. 32–33) of the problem, then a dense
//!   post-check ([`DenseCheck`]) of every limit and of `det(Jacob)`.
//! - [`trajectory`]: the trajectory CSV format shared with `stewart inverse-dynamics`.
//!
//! The `stewart` binary is the command-line front end; only it reads and writes files
//! (besides [`Task::from_file`] and the robot loader).
//!
//! Modules, bottom to top (each imports only from its own layer and those below it;
//! `cargo xtask layers` checks it against `[package.metadata.layers]` in `Cargo.toml`;
//! the files of each and their invariants are in `docs/ARCHITECTURE.md`):
//!
//! | layer | holds |
//! |---|---|
//! | `base` | leaf types: trajectory rows, atomic writes, the plan directory's integrity record and reader, errors, the penalty rule, worst values, path points, the optimisers' settings |
//! | `model` | the planning problem and its objective; machine, actuator and workspace limits |
//! | `check` | the dense post-check, time scaling, the instants of the worst violations |
//! | `retime` | TOPP re-timing and the final timing of a plan |
//! | `search` | the swarms, refinement, rounds, and the runner every stage goes through |
//! | `plan` | the pipeline of stages, `dominate_uniform`, the plan and its summary |

mod base;
mod check;
mod model;
mod plan;
pub mod retime;
mod search;

pub use base::atomic::write_atomic;
pub use base::error::PlanError;
pub use base::extreme::{Extreme, NEAR_ZERO_DET_FRACTION};
pub use base::penalty::{
    Evaluation, SIGN_FLIP_NODE_PENALTY, SINGULAR_NODE_PENALTY, ViolationCounts,
};
pub use base::plan_dir::{
    POSSIBLY_TRUNCATED, PlanDir, PlanDirError, SUMMARY_FILE, TRAJECTORY_FILE, TrajectoryDigest,
    read_plan_dir,
};
pub use base::trajectory;
pub use check::dense::{DenseCheck, Margins, check, sample};
pub use check::time_scaling::{ScalingLimits, TimeScaling, time_scaling};
pub use model::actuation::ActuatorCheck;
pub use model::machine::{
    INTERFERENCE_MARGIN_FACTOR, INTERFERENCE_TOLERANCE, INTERFERENCE_WEIGHT, InterferenceCheck,
    JOINT_LIMIT_WEIGHT, JointWorst, JointsCheck,
};
pub use model::problem::points::{DetRefined, refine_det};
pub use model::problem::{ON_BOUND_FRACTION, Problem};
pub use model::workspace::{ANGLE_GRID, POSITION_GRID};
pub use plan::report::DominanceReport;
pub use plan::report::{CostReport, OptimizerReport, Plan, Summary};
pub use plan::{plan, plan_with_stop};
pub use search::refine::{BasinReport, RefineReport, SubdivisionReport};
pub use search::rounds::{
    LOCAL_BOX_FRACTION, RoundsOutcome, RoundsReport, constraint_rounds, reoptimise,
};
pub use search::stage::{Progress, StageName};
pub use task::{
    ContinuationSpec, CostSpec, DEFAULT_BASINS, DEFAULT_CONSTRAINT_ROUNDS,
    DEFAULT_CONTINUATION_RUNS, DEFAULT_CONTINUATION_SIGMA, DEFAULT_ITERATIONS, DEFAULT_NODE_MARGIN,
    DEFAULT_OUTPUT_SAMPLES, DEFAULT_PARTICLES, DEFAULT_POINT_MARGIN, DEFAULT_POLISH_PASSES,
    DEFAULT_REFINE_EVALUATIONS, DEFAULT_REFINE_SUBDIVISION, DEFAULT_STALL, EnergyDefinition,
    LengthMeasure, Limits, MAX_ABS_ANGLE, MAX_ABS_POSITION, MAX_ARCHIVE, MAX_BASINS,
    MAX_CLOCK_TOLERANCE, MAX_CONSTRAINT_ROUNDS, MAX_EXTRA_SIGMAS, MAX_F_MAX_FACTOR,
    MAX_POLISH_PASSES, MAX_REFINE_SUBDIVISION, MAX_STARTS, MAX_TIME, MEMORY_LIMIT_BYTES, MIN_TIME,
    Orientation, PenaltySpec, PenaltyStyle, REOPT_ITERATIONS, REOPT_PARTICLES, RefineSettings,
    RefineSpec, Resolution, SearchBox, SearchSpec, SizeEstimate, SwarmRms, SwarmSettings, Task,
    TaskError, TimeOptimalOptions, TimeSpec, TimingSpec, WORK_LIMIT_EVALUATIONS, default_optimizer,
    default_refine,
};

/// Load a task file and its robot, and build the problem.
///
/// # Errors
/// [`PlanError`] naming the field and the problem.
pub fn load(task_path: impl AsRef<std::path::Path>) -> Result<Problem, PlanError> {
    let task = Task::from_file(task_path)?;
    let robot = dynamics::Robot::from_file(&task.robot).map_err(|source| TaskError::Robot {
        path: task.robot.display().to_string(),
        source,
    })?;
    Problem::new(task, robot)
}

/// Tests' private rayon pools (the thread-count invariance tests).
#[cfg(test)]
mod test_pool {
    /// Run `f` on a private pool of `threads` threads.
    pub(crate) fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }
}
