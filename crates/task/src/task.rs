//! The task file: what to plan, within which limits, with which optimiser settings
//! ([`Task`]), and its sections that belong to no stage: travel time, orientation, cost,
//! energy, limits (Eqs. 22–25), penalties (Eq. 31) and resolution.

use std::path::PathBuf;

use schemars::{JsonSchema, Schema};
use serde::{Deserialize, Serialize};

use crate::fields::{is_zero_f64, pose, weights};
use crate::optimizer::{SwarmSettings, default_optimizer, optimizer_over_defaults};
use crate::refine::RefineSpec;
use crate::search::SearchSpec;
use crate::timing::TimingSpec;

/// A planning task, as read from JSON. Every field but `robot`, `start` and `goal` has a
/// default; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Robot file, relative to the task file's directory (or absolute).
    pub robot: PathBuf,
    /// Start pose `x_0 = [px, py, pz, ψ, θ, φ]` (m, rad).
    #[serde(deserialize_with = "pose")]
    #[schemars(with = "[f64; 6]")]
    pub start: [f64; 6],
    /// Goal pose `x_f`.
    #[serde(deserialize_with = "pose")]
    #[schemars(with = "[f64; 6]")]
    pub goal: [f64; 6],
    /// Travel time: fixed, or free within bounds (a decision variable).
    #[serde(default)]
    pub time: TimeSpec,
    /// Number of control points `n + 3` of the B-spline (≥ 6); the free ones are
    /// `control_points − 6`. Default 8 (two free points), as in the chapter.
    #[serde(default = "default_control_points")]
    pub control_points: usize,
    /// Keep the orientation constant (search positions only) or vary it too.
    #[serde(default)]
    pub orientation: Orientation,
    /// What to minimise.
    #[serde(default)]
    pub cost: CostSpec,
    /// Which energy "energy" means (for the energy and mixed costs). Absent:
    /// `"electrical"` when the robot has actuator data, `"mechanical"` otherwise
    /// (the planner's `Problem::energy_definition`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyDefinition>,
    /// Limits of Eqs. 22–25.
    #[serde(default)]
    pub limits: Limits,
    /// Penalty weights and style of Eq. 31.
    #[serde(default)]
    pub penalty: PenaltySpec,
    /// Integration and checking resolution.
    #[serde(default)]
    pub resolution: Resolution,
    /// Search box of the free control points.
    #[serde(default)]
    pub search: SearchSpec,
    /// Particle swarm settings ([`SwarmSettings`]; keys given override
    /// [`default_optimizer`], the rest keep it; its own `seed` is overridden by `seed`).
    #[serde(
        default = "default_optimizer",
        deserialize_with = "optimizer_over_defaults"
    )]
    #[schemars(with = "SwarmSettings")]
    pub optimizer: SwarmSettings,
    /// Random seed of the optimiser.
    #[serde(default)]
    pub seed: u64,
    /// Timing of the path: `"uniform"` (default) or `"time-optimal"` (see
    /// [`TimingSpec`]).
    #[serde(default)]
    pub timing: TimingSpec,
    /// Local refinement after the swarm: `false`, absent (on, the defaults) or
    /// `{"evaluations": N, "sigma": s, ...}` (see [`RefineSpec`]).
    #[serde(default)]
    pub refine: RefineSpec,
}

fn default_control_points() -> usize {
    8
}

/// Travel time `t_f − t_0` (with `t_0 = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeSpec {
    /// Fixed travel time, s.
    Fixed(f64),
    /// Free travel time within `[min, max]`, s.
    Free {
        /// Lower bound, s.
        min: f64,
        /// Upper bound, s.
        max: f64,
    },
}

impl Default for TimeSpec {
    fn default() -> Self {
        TimeSpec::Fixed(20.0)
    }
}

/// Orientation of the platform along the path.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// Constant orientation (start and goal must have the same angles): the free control
    /// points have three coordinates.
    #[default]
    Constant,
    /// Varied orientation: all six coordinates of each free control point are searched.
    Varied,
}

/// The cost to minimise.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CostSpec {
    /// Minimum actuating force `∫ Σ|f_i| dt` (Eq. 18), N·s.
    #[default]
    Force,
    /// Minimum time `t_f − t_0` (Eq. 19), s; needs a free travel time.
    Time,
    /// Minimum energy (Eq. 20 in the sense of [`EnergyDefinition`]), J.
    Energy,
    /// `μ λ (t_f − t_0) + (1 − μ) E` (Eq. 36).
    Mixed {
        /// Weight `μ ∈ [0, 1]` of time.
        mu: f64,
        /// Scale `λ` (J/s). Default: `E_ref / T_ref`, see docs/log/planner.md.
        #[serde(default)]
        lambda: Option<f64>,
    },
}

/// Which energy the energy and mixed costs use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[schemars(transform = with_actuator_alias)]
pub enum EnergyDefinition {
    /// Electrical energy drawn by the actuators, `∫ Σ (P_mech + P_copper + P_friction) dt`
    /// with the regeneration rule per leg (needs actuator data in the robot file; the
    /// default then).
    Electrical,
    /// Mechanical energy of actuators that cannot regenerate: `∫ Σ|f_i l̇_i| dt` (the
    /// default without actuator data; the old name `"actuator"` is accepted).
    #[serde(alias = "actuator")]
    Mechanical,
    /// The chapter's Eq. 20 taken literally, `∫ fᵀ l̇ dt`: for any rest-to-rest path this is
    /// the change of potential energy, so it cannot rank paths.
    Literal,
}

/// Adds the old name `"actuator"` of `"mechanical"` to [`EnergyDefinition`]'s schema: serde
/// accepts it (`alias`), which the derive does not see.
fn with_actuator_alias(schema: &mut Schema) {
    if let Some(serde_json::Value::Array(names)) = schema.get_mut("oneOf") {
        names.push(serde_json::json!({
            "const": "actuator",
            "description": "The old name of `\"mechanical\"`.",
            "type": "string",
            "deprecated": true,
        }));
    }
}

/// Which length the length limits bound.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LengthMeasure {
    /// The whole leg `l_i = l_i1 + l_i2`.
    #[default]
    Leg,
    /// The stroke `l_i1` (the actuator's travel).
    Stroke,
}

/// Limits (Eqs. 22–25). Defaults are the chapter's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// `l_min`, m.
    pub l_min: f64,
    /// `l_max`, m.
    pub l_max: f64,
    /// `l̇_max`, m/s.
    pub ldot_max: f64,
    /// `l̈_max`, m/s².
    pub lddot_max: f64,
    /// `f_max`, N.
    pub f_max: f64,
    /// Whether `l_min`/`l_max` bound the whole leg or the stroke.
    pub length_applies_to: LengthMeasure,
    /// `δ`: the plan keeps `l̇_max`, `l̈_max` and `f_max` with its clock run up to this
    /// fraction slower or faster, uniformly (`check.time_scaling`, time_scaling.rs). 0
    /// (the default) asks nothing beyond the plan as timed. Kept by the time-optimal
    /// timing (`retime::push_constraints`); not written when 0.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub clock_tolerance: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            l_min: 0.2,
            l_max: 3.0,
            ldot_max: 0.8,
            lddot_max: 1.0,
            f_max: 2500.0,
            length_applies_to: LengthMeasure::Leg,
            clock_tolerance: 0.0,
        }
    }
}

/// Penalty style.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PenaltyStyle {
    /// The chapter's `w · TRUE(violated)` per segment, leg and constraint.
    Step,
    /// `w · violation / (1% of the limit)`: proportional to the violation, so the
    /// optimiser sees a slope towards feasibility.
    #[default]
    Graded,
}

/// Penalty weights and style (Eq. 31).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PenaltySpec {
    /// Style.
    pub style: PenaltyStyle,
    /// Weights `w_1..w_5` for `l_min`, `l_max`, `l̇_max`, `l̈_max`, `f_max`. Chapter:
    /// `5e5, 5e5, 5e5, 5e4, 5e4`.
    #[serde(deserialize_with = "weights")]
    #[schemars(with = "[f64; 5]")]
    pub weights: [f64; 5],
}

impl Default for PenaltySpec {
    fn default() -> Self {
        PenaltySpec {
            style: PenaltyStyle::default(),
            weights: [5e5, 5e5, 5e5, 5e4, 5e4],
        }
    }
}

/// Resolution of the integrals and of the post-check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Resolution {
    /// Simpson intervals per spline segment (even, ≥ 2).
    pub simpson_intervals: usize,
    /// Samples of the dense post-check (≥ 2). Default 20001.
    pub check_samples: usize,
    /// Rows of the written trajectory (`trajectory.csv`, the planner's `Plan::rows`): uniformly
    /// spaced instants, the first at 0 and the last at `t_f` (≥ 2). Default 2001,
    /// independent of `check_samples` (before this key the file had `check_samples`
    /// rows). Under `"timing": "time-optimal"` the rows are the re-timed check's.
    pub output_samples: usize,
    /// Safety margin at the integration nodes, a fraction in `[0, 0.5)`: while
    /// optimising, `l_min` is raised and `l_max`, `ldot_max`, `lddot_max`, `f_max` (and
    /// the machine's joint limits) are lowered by this fraction of themselves. A tuning
    /// knob: continuous feasibility comes from the constraint-point rounds
    /// (`constraint_rounds`), not from this margin (docs/log/planner.md measures the default).
    pub node_margin: f64,
    /// Adaptive constraint-point rounds after the optimiser (0 = off): dense-check the
    /// best path, add the instants of its worst violations as constraint points (checked
    /// with penalties, not integrated), re-optimise locally from it; repeat until the
    /// dense check is clean or this many rounds have run.
    pub constraint_rounds: usize,
    /// Margin on the added constraint points only, a fraction in `[0, 0.5)` (as
    /// `node_margin`): pushes the repaired path a little inside the limits there, so a
    /// peak next to the point stays within the true limit.
    pub point_margin: f64,
    /// Subdivision of the Simpson intervals for the refinement's second run (1 = off):
    /// when the refined point breaks a limit between the nodes on the dense check, the
    /// refinement runs again with every limit also priced at `refine_subdivision − 1`
    /// evenly spaced instants inside each interval (at `point_margin`). Uniform clock
    /// only. Default 1 (off; the shipped tasks that gain set 4: docs/log/planner.md,
    /// "Subdivided refinement").
    pub refine_subdivision: usize,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            simpson_intervals: 8,
            check_samples: 20001,
            output_samples: DEFAULT_OUTPUT_SAMPLES,
            node_margin: DEFAULT_NODE_MARGIN,
            constraint_rounds: DEFAULT_CONSTRAINT_ROUNDS,
            point_margin: DEFAULT_POINT_MARGIN,
            refine_subdivision: DEFAULT_REFINE_SUBDIVISION,
        }
    }
}

/// Default `resolution.output_samples`: rows of the written trajectory.
pub const DEFAULT_OUTPUT_SAMPLES: usize = 2001;
/// Largest accepted `resolution.constraint_rounds`.
pub const MAX_CONSTRAINT_ROUNDS: usize = 50;
/// Default `resolution.node_margin` (measured in docs/log/planner.md).
pub const DEFAULT_NODE_MARGIN: f64 = 0.01;
/// Default `resolution.constraint_rounds` (measured in docs/log/planner.md).
pub const DEFAULT_CONSTRAINT_ROUNDS: usize = 8;
/// Default `resolution.refine_subdivision` (measured in docs/log/planner.md).
pub const DEFAULT_REFINE_SUBDIVISION: usize = 1;
/// Largest accepted `resolution.refine_subdivision`.
pub const MAX_REFINE_SUBDIVISION: usize = 16;
/// Default `resolution.point_margin` (measured in docs/log/planner.md).
pub const DEFAULT_POINT_MARGIN: f64 = 0.005;

/// Largest `limits.clock_tolerance`: a clock twice as slow or fast. Beyond it the
/// tolerance asks more of a path than an error of the clock (plan a slower task).
pub const MAX_CLOCK_TOLERANCE: f64 = 1.0;
