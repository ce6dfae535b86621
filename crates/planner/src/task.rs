//! The task file: what to plan, within which limits, with which optimiser settings.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

mod load;

pub use load::TaskError;
pub(crate) use load::invalid;

/// A planning task, as read from JSON. Every field but `robot`, `start` and `goal` has a
/// default; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Robot file, relative to the task file's directory (or absolute).
    pub robot: PathBuf,
    /// Start pose `x_0 = [px, py, pz, ψ, θ, φ]` (m, rad).
    #[serde(deserialize_with = "crate::sanity::pose")]
    pub start: [f64; 6],
    /// Goal pose `x_f`.
    #[serde(deserialize_with = "crate::sanity::pose")]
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
    /// ([`crate::Problem::energy_definition`]).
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
    /// Particle swarm settings (`pso::Settings`; keys given override
    /// [`default_optimizer`], the rest keep it; its own `seed` is overridden by `seed`).
    #[serde(
        default = "default_optimizer",
        deserialize_with = "optimizer_over_defaults"
    )]
    pub optimizer: pso::Settings,
    /// Random seed of the optimiser.
    #[serde(default)]
    pub seed: u64,
    /// Timing of the path: `"uniform"` (default) or `"time-optimal"` (see
    /// [`crate::TimingSpec`]).
    #[serde(default)]
    pub timing: crate::TimingSpec,
    /// Local refinement after the swarm: `false`, absent (on, the defaults) or
    /// `{"evaluations": N, "sigma": s, ...}` (see [`crate::RefineSpec`]).
    #[serde(default)]
    pub refine: crate::RefineSpec,
}

/// Particles of the default swarm: twice the chapter's 40. With the evaluations held
/// (80 × 175 = 14,000 ≤ 40 × 351 = 14,040) the swarm ends in the better basin far more
/// often: measured on seeds 1–5, the median of `force-varied-step` fell from 45,877 to
/// 42,917 and `force-varied`'s worst seed from 72,389 to 57,671 (docs/planner.md); half
/// the iterations alone cost the median almost nothing.
pub const DEFAULT_PARTICLES: usize = 80;
/// Iterations of the default swarm (after the initial one): 174, so the swarm spends
/// 80 × 175 = 14,000 evaluations, no more than the chapter's 40 × 351.
pub const DEFAULT_ITERATIONS: usize = 174;

fn default_control_points() -> usize {
    8
}

/// The defaults for the optimiser: SPSO-2011 coefficients and velocities clamped to a
/// tenth of each dimension's range, which found feasible paths more reliably than the
/// chapter's variant, and the chapter's budget spent as [`DEFAULT_PARTICLES`] ×
/// [`DEFAULT_ITERATIONS`] instead of 40 × 350 (docs/planner.md, "Measuring plan quality").
pub fn default_optimizer() -> pso::Settings {
    pso::Settings {
        particles: DEFAULT_PARTICLES,
        max_iterations: DEFAULT_ITERATIONS,
        variant: pso::Variant::Spso2011,
        topology: pso::Topology::GrowingRing { neighbours: 3 },
        velocity_clamp: pso::VelocityClamp::RangeFraction(0.1),
        initial_velocity: pso::InitialVelocity::HalfDifference,
        bound_handling: pso::BoundHandling::Reflect,
        stall: Some(DEFAULT_STALL),
        ..pso::Settings::default()
    }
}

/// The default swarm's stagnation stop: 20 consecutive iterations whose best improved by
/// less than 1e-4 of itself. The refinement and the constraint-point rounds follow, so
/// the swarm's last stagnant iterations bought nothing; measured in docs/planner.md
/// ("Stagnation stop").
pub const DEFAULT_STALL: pso::Stall = pso::Stall {
    iterations: 20,
    tolerance: 1e-4,
};

/// Reads `optimizer` as changes to [`default_optimizer`]: the keys given replace the
/// planner's defaults, the others keep them (rather than falling back to
/// `pso::Settings::default()`, which is the chapter's variant).
fn optimizer_over_defaults<'de, D>(d: D) -> Result<pso::Settings, D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::de::Error as _;
    let given = serde_json::Value::deserialize(d)?;
    let serde_json::Value::Object(given) = given else {
        return Err(D::Error::custom("optimizer must be an object"));
    };
    let mut merged = serde_json::to_value(default_optimizer()).map_err(D::Error::custom)?;
    if let serde_json::Value::Object(m) = &mut merged {
        m.extend(given);
    }
    serde_json::from_value(merged).map_err(D::Error::custom)
}

/// Travel time `t_f − t_0` (with `t_0 = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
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
        /// Scale `λ` (J/s). Default: `E_ref / T_ref`, see docs/planner.md.
        #[serde(default)]
        lambda: Option<f64>,
    },
}

/// Which energy the energy and mixed costs use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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

/// Which length the length limits bound.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthMeasure {
    /// The whole leg `l_i = l_i1 + l_i2`.
    #[default]
    Leg,
    /// The stroke `l_i1` (the actuator's travel).
    Stroke,
}

/// Limits (Eqs. 22–25). Defaults are the chapter's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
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
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PenaltySpec {
    /// Style.
    pub style: PenaltyStyle,
    /// Weights `w_1..w_5` for `l_min`, `l_max`, `l̇_max`, `l̈_max`, `f_max`. Chapter:
    /// `5e5, 5e5, 5e5, 5e4, 5e4`.
    #[serde(deserialize_with = "crate::sanity::weights")]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Resolution {
    /// Simpson intervals per spline segment (even, ≥ 2).
    pub simpson_intervals: usize,
    /// Samples of the dense post-check (≥ 2). Default 20001.
    pub check_samples: usize,
    /// Rows of the written trajectory (`trajectory.csv`, [`crate::Plan::rows`]): uniformly
    /// spaced instants, the first at 0 and the last at `t_f` (≥ 2). Default 2001,
    /// independent of `check_samples` (before this key the file had `check_samples`
    /// rows). Under `"timing": "time-optimal"` the rows are the re-timed check's.
    pub output_samples: usize,
    /// Safety margin at the integration nodes, a fraction in `[0, 0.5)`: while
    /// optimising, `l_min` is raised and `l_max`, `ldot_max`, `lddot_max`, `f_max` (and
    /// the machine's joint limits) are lowered by this fraction of themselves. A tuning
    /// knob: continuous feasibility comes from the constraint-point rounds
    /// (`constraint_rounds`), not from this margin (docs/planner.md measures the default).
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
    /// only. Default 1 (off; the shipped tasks that gain set 4: docs/planner.md,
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
/// Default `resolution.node_margin` (measured in docs/planner.md).
pub const DEFAULT_NODE_MARGIN: f64 = 0.01;
/// Default `resolution.constraint_rounds` (measured in docs/planner.md).
pub const DEFAULT_CONSTRAINT_ROUNDS: usize = 8;
/// Default `resolution.refine_subdivision` (measured in docs/planner.md).
pub const DEFAULT_REFINE_SUBDIVISION: usize = 1;
/// Largest accepted `resolution.refine_subdivision`.
pub const MAX_REFINE_SUBDIVISION: usize = 16;
/// Default `resolution.point_margin` (measured in docs/planner.md).
pub const DEFAULT_POINT_MARGIN: f64 = 0.005;

/// Search box of the free control points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchSpec {
    /// How the box is made: from the reachable workspace or by widening the box spanned
    /// by start and goal by the margins below. Absent: see [`SearchSpec::resolved`].
    #[serde(rename = "box", skip_serializing_if = "Option::is_none")]
    pub kind: Option<SearchBox>,
    /// Widening of the position box on each side, m (`"box": "margin"` only).
    pub position_margin: f64,
    /// Widening of the angle box on each side, rad (varied orientation, `"box":
    /// "margin"` only).
    pub angle_margin: f64,
    /// Evaluations of a CMA-ES polish after the constraint-point rounds, when they ended
    /// feasible (on the problem with the points priced, the refinement's settings
    /// otherwise). Its point is kept if it passes the dense check; if it breaks a limit
    /// between the nodes, it is polished again with its violating instants priced (up to
    /// `polish_passes` runs), and if no pass passes, the rounds run again from the last
    /// point and their result is kept when feasible and cheaper. 0 (default) = off;
    /// `force-varied` sets 12000. See docs/planner.md, "Polish after the rounds", "The
    /// polish through the rounds" and "Polish passes".
    #[serde(skip_serializing_if = "is_zero")]
    pub polish: u64,
    /// Runs of the polish, each of `polish` evaluations, at most: a run whose point breaks
    /// a limit between the nodes is followed by one from that point with its violating
    /// instants added to the constraint points. 1 = the polish once, then the rounds.
    /// Default [`DEFAULT_POLISH_PASSES`]; only used when `polish` > 0.
    #[serde(skip_serializing_if = "is_default_polish_passes")]
    pub polish_passes: usize,
    /// Extra swarms of the global stage, run only on evaluations the swarm saved by
    /// stopping early on the stagnation rule (never beyond `particles × (1 +
    /// max_iterations)` in all), each from its own seed stream; the best swarm's point is
    /// refined. 0 (default) = off, the plan of a single swarm. See docs/planner.md,
    /// "Multi-start".
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub restarts: usize,
    /// Distinct optima of the swarm refined at the end of the global stage: the swarm's
    /// best and the next-best particles' personal bests that lie apart from every one
    /// chosen before (see `basins.rs`), each refined by the CMA-ES, the best refined one
    /// kept. 1 = the swarm's best only. Default [`DEFAULT_BASINS`]; see docs/planner.md,
    /// "Multi-basin refinement".
    #[serde(skip_serializing_if = "is_default_basins")]
    pub basins: usize,
    /// Further initial steps of the refinement, each a fraction of every box width as
    /// `refine.sigma`: every basin is refined again from its start with each step in place
    /// of `refine.sigma`, on the refinement's full budget each, and the lowest refined
    /// point of all the runs is kept (the dense-check acceptance over them all). A wider
    /// step lets a run leave the class of paths its start lies in, a small one polishes
    /// within it. Empty (default) = `refine.sigma` alone; at most [`MAX_EXTRA_SIGMAS`],
    /// each in (0, 1]; needs the refinement on. `time-optimal` sets `[0.1]`; see
    /// docs/planner.md, "A second refinement step".
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra_sigmas: Vec<f64>,
    /// A continuation of the refinement from a relaxed force limit: every basin and step
    /// refined on the task with `limits.f_max` multiplied by `f_max_factor`, then the
    /// `runs` lowest of those points refined again on the task itself (`sigma`,
    /// `evaluations`), and the lowest point of all that passes the dense check kept;
    /// with `swarm_f_max_factor` the swarms price a relaxed `f_max` too. Absent
    /// (default) = off; needs the refinement on. `time-optimal` sets it; see
    /// docs/planner.md, "Continuation from a relaxed force limit" and "Relaxed swarms".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuation: Option<crate::refine::ContinuationSpec>,
    /// Independent swarms of the global stage, each with the full budget (`particles ×
    /// (1 + max_iterations)`) from its own seed stream, run one after the other; the
    /// best swarm's point is refined, and every swarm's best is a candidate start of the
    /// multi-basin refinement. 1 (default) = one swarm. For tasks whose seeds end in
    /// different classes of paths whatever the budget (`force-varied-step` sets 40 swarms of 80 × 87, `time-optimal` 64 of 40 × 22); see
    /// docs/planner.md, "Independent swarms".
    #[serde(skip_serializing_if = "is_one_usize")]
    pub starts: usize,
    /// Under the time cost, the uniform clock and a free time, the travel time of every
    /// candidate path is the shortest its shape allows within the limits that depend on
    /// it (leg rate, acceleration and force, which are intervals of `1/t_f²` in closed
    /// form; with actuator data also the RMS rating and the force envelope), instead of a
    /// searched coordinate: a decision's `t_f` below that is raised to it. Default
    /// `true`. See docs/planner.md, "Travel time in closed form".
    #[serde(skip_serializing_if = "is_true")]
    pub closed_form_time: bool,
}

fn is_true(v: &bool) -> bool {
    *v
}

/// Default `search.basins`: 4. Measured against 1 and 2 on ten tasks, seeds 1–10
/// (docs/planner.md, "Multi-basin refinement"): no median rose, `time`'s fell from 0.73 %
/// to 0.23 % above the reference and `mixed-0.6`'s from 0.40 % to 0.19 %; 2 basins gave
/// `force-varied`'s gain but only part of the others'.
pub const DEFAULT_BASINS: usize = 4;
/// Default `search.polish_passes`. Measured on `force-varied`, seeds 1–10 (docs/planner.md,
/// "Polish passes"): the median 0.40 % above the reference with 1 pass, 0.07 % with 4.
pub const DEFAULT_POLISH_PASSES: usize = 4;
/// Largest accepted `search.polish_passes` (each is a polish of its own).
pub const MAX_POLISH_PASSES: usize = 64;
/// Largest accepted `search.basins` (each is a refinement run of its own).
pub const MAX_BASINS: usize = 64;
/// Largest accepted length of `search.extra_sigmas` (each multiplies the refinement's
/// runs).
pub const MAX_EXTRA_SIGMAS: usize = 8;

/// Largest `limits.clock_tolerance`: a clock twice as slow or fast. Beyond it the
/// tolerance asks more of a path than an error of the clock (plan a slower task).
pub const MAX_CLOCK_TOLERANCE: f64 = 1.0;
/// Largest accepted `search.starts` (each is a swarm with the full budget).
pub const MAX_STARTS: usize = 64;
/// Largest accepted `optimizer.archive.capacity`: every evaluation is compared with each
/// member, and the refinement starts from the first [`MAX_BASINS`] at most.
pub const MAX_ARCHIVE: usize = 1024;

fn is_zero(v: &u64) -> bool {
    *v == 0
}

fn is_zero_usize(v: &usize) -> bool {
    *v == 0
}

fn is_one_usize(v: &usize) -> bool {
    *v == 1
}

fn is_default_polish_passes(v: &usize) -> bool {
    *v == DEFAULT_POLISH_PASSES
}

fn is_default_basins(v: &usize) -> bool {
    *v == DEFAULT_BASINS
}

impl Default for SearchSpec {
    fn default() -> Self {
        SearchSpec {
            kind: None,
            position_margin: 0.6,
            angle_margin: 0.5,
            polish: 0,
            polish_passes: DEFAULT_POLISH_PASSES,
            restarts: 0,
            basins: DEFAULT_BASINS,
            extra_sigmas: Vec::new(),
            continuation: None,
            starts: 1,
            closed_form_time: true,
        }
    }
}

impl SearchSpec {
    /// The box in use: `search.box` if given; otherwise `"workspace"`, except under
    /// `"timing": "time-optimal"`, where the workspace box was measured to leave one seed
    /// of ten (seed 9 of `time-optimal.json`) with a final timing above the actuators' RMS
    /// rating, which the constraint-point rounds cannot repair (an integral, not a limit
    /// at an instant), while the margin box planned all ten feasible (docs/planner.md),
    /// so the default stays `"margin"` there (but for `dominate_uniform`, whose plan starts
    /// from the uniform-clock plan and so searches its box).
    pub fn resolved(&self, timing: &crate::TimingSpec) -> SearchBox {
        match (self.kind, timing) {
            (Some(k), _) => k,
            // `dominate_uniform` searches the box of the uniform-clock plan it must beat.
            (None, crate::TimingSpec::TimeOptimal(o)) if o.dominate_uniform => SearchBox::Workspace,
            (None, crate::TimingSpec::TimeOptimal(_)) => SearchBox::Margin,
            (None, crate::TimingSpec::Uniform) => SearchBox::Workspace,
        }
    }
}

/// `search.box`: where the box of the free control points comes from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchBox {
    /// The bounding box of the positions (and angles) where every leg length is within
    /// `[l_min, l_max]` at the start and goal orientations (see `workspace.rs`).
    #[default]
    Workspace,
    /// The box spanned by start and goal, widened by `position_margin` / `angle_margin`
    /// (the behaviour before `search.box` existed).
    Margin,
}
