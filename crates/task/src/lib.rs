//! The task file of the Stewart–Gough planner: what to plan (start and goal poses, travel
//! time fixed or free, control points, orientation constant or varied, cost, limits of
//! Eqs. 22–25, penalties of Eq. 31), at which resolution, with which search effort and
//! optimiser settings, and with which timing — as types ([`Task`]), defaults, validation
//! naming the field ([`TaskError`]), and checks of magnitudes and size
//! ([`SizeEstimate`]).
//!
//! This crate is the format. It knows nothing of the planner that runs a task: its
//! optimiser settings ([`SwarmSettings`], [`RefineSettings`]) are its own serialisable
//! types, which the planner maps onto the generic `pso` and `cmaes` settings, so a change
//! inside an optimiser does not change the file format. It depends on serde and the robot
//! types (`dynamics`) only, and reads no file but the task file itself
//! ([`Task::from_file`]).
//!
//! Modules, bottom to top (each imports only from those before it; `cargo xtask layers`
//! checks it against `[package.metadata.layers]` in `Cargo.toml`):
//!
//! | module | holds |
//! |---|---|
//! | `error` | [`TaskError`], [`invalid`] |
//! | `fields` | serde helpers of single fields (a pose of six numbers, five weights) |
//! | `optimizer`, `refine`, `timing`, `search` | the sections `optimizer`, `refine`, `timing`, `search`, their defaults and own checks |
//! | `task` | [`Task`] and its other sections (time, orientation, cost, energy, limits, penalty, resolution) |
//! | `sanity`, `schema` | magnitudes that make physical sense; memory and work estimated before planning; the file's JSON Schema ([`schema()`]) |
//! | `load` | [`Task::from_file`], [`Task::validate`] |

mod error;
mod fields;
mod load;
mod optimizer;
mod refine;
mod sanity;
mod schema;
mod search;
mod task;
mod timing;

pub use error::{TaskError, invalid};
pub use optimizer::{
    Archive, BoundHandling, DEFAULT_ITERATIONS, DEFAULT_PARTICLES, DEFAULT_STALL, InitialVelocity,
    MAX_ARCHIVE, RandomDistribution, Stall, SwarmSettings, Topology, Variant, VelocityClamp,
    default_optimizer,
};
pub use refine::{DEFAULT_REFINE_EVALUATIONS, RefineSettings, RefineSpec, default_refine};
pub use sanity::{
    MAX_ABS_ANGLE, MAX_ABS_POSITION, MAX_TIME, MEMORY_LIMIT_BYTES, MIN_TIME, SAMPLE_BYTES,
    SizeEstimate, WORK_LIMIT_EVALUATIONS,
};
pub use schema::schema;
pub use search::{
    ContinuationSpec, DEFAULT_BASINS, DEFAULT_CONTINUATION_RUNS, DEFAULT_CONTINUATION_SIGMA,
    DEFAULT_POLISH_PASSES, MAX_BASINS, MAX_EXTRA_SIGMAS, MAX_F_MAX_FACTOR, MAX_POLISH_PASSES,
    MAX_STARTS, REOPT_ITERATIONS, REOPT_PARTICLES, SearchBox, SearchSpec,
};
pub use task::{
    CostSpec, DEFAULT_CONSTRAINT_ROUNDS, DEFAULT_NODE_MARGIN, DEFAULT_OUTPUT_SAMPLES,
    DEFAULT_POINT_MARGIN, DEFAULT_REFINE_SUBDIVISION, EnergyDefinition, LengthMeasure, Limits,
    MAX_CLOCK_TOLERANCE, MAX_CONSTRAINT_ROUNDS, MAX_REFINE_SUBDIVISION, Orientation, PenaltySpec,
    PenaltyStyle, Resolution, Task, TimeSpec,
};
pub use timing::{
    DEFAULT_MIXED_GRID, DEFAULT_MIXED_LEVELS, MAX_JERK, SwarmRms, TimeOptimalOptions, TimingSpec,
};
