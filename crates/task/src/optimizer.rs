//! The task file's `optimizer` key: the particle swarm's settings as the file states
//! them ([`SwarmSettings`]), the planner's defaults ([`default_optimizer`]) and their
//! validation.
//!
//! These types are the file format; the generic `pso` crate has its own `Settings`, onto
//! which the planner maps these field by field. So a change inside the optimiser does not
//! change the file format, and this crate does not depend on the optimiser. The keys,
//! their JSON forms and their error messages are those `pso::Settings` had when it was the
//! format.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Particles of the default swarm: twice the chapter's 40. With the evaluations held
/// (80 × 175 = 14,000 ≤ 40 × 351 = 14,040) the swarm ends in the better basin far more
/// often: measured on seeds 1–5, the median of `force-varied-step` fell from 45,877 to
/// 42,917 and `force-varied`'s worst seed from 72,389 to 57,671 (docs/log/planner.md); half
/// the iterations alone cost the median almost nothing.
pub const DEFAULT_PARTICLES: usize = 80;
/// Iterations of the default swarm (after the initial one): 174, so the swarm spends
/// 80 × 175 = 14,000 evaluations, no more than the chapter's 40 × 351.
pub const DEFAULT_ITERATIONS: usize = 174;

/// The default swarm's stagnation stop: 20 consecutive iterations whose best improved by
/// less than 1e-4 of itself. The refinement and the constraint-point rounds follow, so
/// the swarm's last stagnant iterations bought nothing; measured in docs/log/planner.md
/// ("Stagnation stop").
pub const DEFAULT_STALL: Stall = Stall {
    iterations: 20,
    tolerance: 1e-4,
};

/// Largest accepted `optimizer.archive.capacity`: every evaluation is compared with each
/// member, and the refinement starts from the first `search.basins` (at most
/// [`crate::MAX_BASINS`]).
pub const MAX_ARCHIVE: usize = 1024;

/// `optimizer`: the particle swarm of the global stage (the chapter's Eqs. 32–33 and the
/// variants the planner offers). Keys left out keep [`default_optimizer`]'s values; unknown
/// keys are refused.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SwarmSettings {
    /// Swarm size (≥ 1).
    pub particles: usize,
    /// Iterations after the initial evaluation of the swarm (0 allowed). A full run costs
    /// `particles × (1 + max_iterations)` evaluations.
    pub max_iterations: usize,
    /// Cap on objective evaluations, the initial swarm's included (≥ `particles`).
    pub max_evaluations: Option<u64>,
    /// Stop as soon as the best cost is `<=` this value.
    pub target_cost: Option<f64>,
    /// Stop when the global best stagnates; see [`Stall`].
    pub stall: Option<Stall>,
    /// The chapter's stopping rule, taken literally (relative change of the global best
    /// between two iterations below this): it ends a run at the first iteration without
    /// improvement, so it is off by default; prefer `stall`.
    pub chapter_stop: Option<f64>,
    /// The velocity update rule.
    pub variant: Variant,
    /// Which particles inform each particle's social term.
    pub topology: Topology,
    /// Per-dimension velocity limit.
    pub velocity_clamp: VelocityClamp,
    /// How initial velocities are drawn.
    pub initial_velocity: InitialVelocity,
    /// Distribution of the random factors `r1`, `r2`.
    pub random: RandomDistribution,
    /// What happens at the walls of the box.
    pub bound_handling: BoundHandling,
    /// Seed of the swarm's generator; replaced by the task's `seed` when planning.
    pub seed: u64,
    /// Keep the best cost per iteration (the planner always does).
    pub record_history: bool,
    /// Keep an archive of distinct good points visited during the run; `None`: off.
    pub archive: Option<Archive>,
}

/// The settings of a swarm before the planner's defaults: the chapter's (40 particles,
/// at most 350 iterations, its update rule, global best, velocities clamped to ±0.8,
/// uniform random numbers, clamping at the walls, no optional stopping rule). Only
/// [`default_optimizer`] starts from it; a task's keys override [`default_optimizer`].
impl Default for SwarmSettings {
    fn default() -> Self {
        SwarmSettings {
            particles: 40,
            max_iterations: 350,
            max_evaluations: None,
            target_cost: None,
            stall: None,
            chapter_stop: None,
            variant: Variant::Chapter,
            topology: Topology::Global,
            velocity_clamp: VelocityClamp::Absolute(0.8),
            initial_velocity: InitialVelocity::Uniform,
            random: RandomDistribution::Uniform,
            bound_handling: BoundHandling::Clamp,
            seed: 0,
            record_history: false,
            archive: None,
        }
    }
}

/// The defaults for the optimiser: SPSO-2011 coefficients and velocities clamped to a
/// tenth of each dimension's range, which found feasible paths more reliably than the
/// chapter's variant, and the chapter's budget spent as [`DEFAULT_PARTICLES`] ×
/// [`DEFAULT_ITERATIONS`] instead of 40 × 350 (docs/log/planner.md, "Measuring plan
/// quality").
pub fn default_optimizer() -> SwarmSettings {
    SwarmSettings {
        particles: DEFAULT_PARTICLES,
        max_iterations: DEFAULT_ITERATIONS,
        variant: Variant::Spso2011,
        topology: Topology::GrowingRing { neighbours: 3 },
        velocity_clamp: VelocityClamp::RangeFraction(0.1),
        initial_velocity: InitialVelocity::HalfDifference,
        bound_handling: BoundHandling::Reflect,
        stall: Some(DEFAULT_STALL),
        ..SwarmSettings::default()
    }
}

/// Reads `optimizer` as changes to [`default_optimizer`]: the keys given replace the
/// planner's defaults, the others keep them (rather than falling back to
/// [`SwarmSettings::default`], which is the chapter's variant).
pub(crate) fn optimizer_over_defaults<'de, D>(d: D) -> Result<SwarmSettings, D::Error>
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

/// `optimizer.stall`: stop when the relative improvement of the global best,
/// `(g(t−1) − g(t)) / |g(t−1)|`, stays below `tolerance` for `iterations` consecutive
/// iterations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Stall {
    /// Consecutive stagnant iterations that stop the run (≥ 1).
    pub iterations: usize,
    /// Relative improvement below which an iteration counts as stagnant (≥ 0).
    pub tolerance: f64,
}

/// `optimizer.variant`: the velocity update rule (docs/pso.md has the equations).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Variant {
    /// The chapter's Eqs. 32–33: no inertia, `c1 = c2 = 1.5`.
    #[default]
    Chapter,
    /// Simplified SPSO-2011: inertia `1/(2 ln 2)`, `c1 = c2 = 0.5 + ln 2`.
    Spso2011,
    /// SPSO-2011 proper (Clerc 2012), the hypersphere sampling around the centre of
    /// gravity; rotation invariant, ignores `random`.
    Spso2011Hypersphere,
    /// The inertia-weight form with your own coefficients (all finite and ≥ 0).
    Custom {
        /// Inertia weight `w`.
        inertia: f64,
        /// Cognitive coefficient `c1`.
        cognitive: f64,
        /// Social coefficient `c2`.
        social: f64,
    },
    /// The inertia-weight form with the inertia decreasing linearly over the run.
    LinearInertia {
        /// Inertia in the first iteration.
        start: f64,
        /// Inertia in the last iteration.
        end: f64,
        /// Cognitive coefficient `c1`.
        cognitive: f64,
        /// Social coefficient `c2`.
        social: f64,
    },
}

/// `optimizer.topology`: whose personal best enters a particle's social term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Topology {
    /// Every particle is informed by the swarm's best (gbest).
    #[default]
    Global,
    /// lbest ring of `neighbours` (≥ 1) on each side.
    Ring {
        /// Neighbours on each side.
        neighbours: usize,
    },
    /// lbest ring growing linearly from `neighbours` (≥ 1) on each side in the first
    /// iteration to the whole swarm in the last.
    GrowingRing {
        /// Neighbours on each side in the first iteration.
        neighbours: usize,
    },
}

/// `optimizer.velocity_clamp`: per-dimension velocity limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityClamp {
    /// No limit.
    None,
    /// The same absolute limit in every dimension (> 0).
    Absolute(f64),
    /// A fraction (> 0) of each dimension's range.
    RangeFraction(f64),
}

/// `optimizer.initial_velocity`: how the initial velocities are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InitialVelocity {
    /// All zero.
    Zero,
    /// Uniform within the clamp (or the range without one).
    #[default]
    Uniform,
    /// SPSO-2011: half the difference to a uniform point of the box, then clamped.
    HalfDifference,
}

/// `optimizer.random`: distribution of the random factors of the velocity update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RandomDistribution {
    /// `U[0, 1)`.
    #[default]
    Uniform,
    /// `|N(0, 1)|`.
    HalfNormal,
    /// Signed `N(0, 1)` (for fidelity experiments only).
    Normal,
}

/// `optimizer.bound_handling`: what happens to a particle that leaves the box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BoundHandling {
    /// Put it on the wall and stop that velocity component.
    #[default]
    Clamp,
    /// Mirror it at the wall and reverse that velocity component.
    Reflect,
}

/// `optimizer.archive`: keep distinct good points visited during the run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Archive {
    /// Most points kept (≥ 1).
    pub capacity: usize,
    /// Smallest distance between two members, a fraction of each coordinate's box width
    /// in the largest coordinate, in `(0, 1]`.
    pub separation: f64,
}

fn check_nonneg(setting: &'static str, v: f64) -> Result<(), (&'static str, String)> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((setting, format!("must be finite and >= 0, got {v}")))
    }
}

fn check_positive(setting: &'static str, v: f64) -> Result<(), (&'static str, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((setting, format!("must be finite and > 0, got {v}")))
    }
}

impl SwarmSettings {
    /// Check every field, in the order and with the messages of the swarm's own check.
    ///
    /// # Errors
    /// `(setting, problem)` of the first offending field (`"particles"`,
    /// `"stall.tolerance"`, …).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if self.particles == 0 {
            return Err(("particles", "need at least 1 particle".into()));
        }
        if let Some(m) = self.max_evaluations
            && m < self.particles as u64
        {
            return Err((
                "max_evaluations",
                format!(
                    "{m} is fewer than the {} evaluations of the initial swarm",
                    self.particles
                ),
            ));
        }
        if let Some(t) = self.target_cost
            && t.is_nan()
        {
            return Err(("target_cost", "must not be NaN".into()));
        }
        if let Some(s) = self.stall {
            if s.iterations == 0 {
                return Err(("stall.iterations", "must be >= 1".into()));
            }
            check_nonneg("stall.tolerance", s.tolerance)?;
        }
        if let Some(t) = self.chapter_stop {
            check_nonneg("chapter_stop", t)?;
        }
        if let Variant::Custom {
            inertia,
            cognitive,
            social,
        } = self.variant
        {
            check_nonneg("variant.inertia", inertia)?;
            check_nonneg("variant.cognitive", cognitive)?;
            check_nonneg("variant.social", social)?;
        }
        if let Variant::LinearInertia {
            start,
            end,
            cognitive,
            social,
        } = self.variant
        {
            check_nonneg("variant.start", start)?;
            check_nonneg("variant.end", end)?;
            check_nonneg("variant.cognitive", cognitive)?;
            check_nonneg("variant.social", social)?;
        }
        if let Topology::Ring { neighbours: 0 } | Topology::GrowingRing { neighbours: 0 } =
            self.topology
        {
            return Err(("topology.neighbours", "must be >= 1".into()));
        }
        if let Some(a) = self.archive {
            if a.capacity == 0 {
                return Err(("archive.capacity", "must be >= 1".into()));
            }
            if !(a.separation > 0.0 && a.separation <= 1.0) {
                return Err((
                    "archive.separation",
                    format!("must be in (0, 1], got {}", a.separation),
                ));
            }
        }
        match self.velocity_clamp {
            VelocityClamp::None => {}
            VelocityClamp::Absolute(v) => check_positive("velocity_clamp", v)?,
            VelocityClamp::RangeFraction(f) => check_positive("velocity_clamp", f)?,
        }
        Ok(())
    }
}
