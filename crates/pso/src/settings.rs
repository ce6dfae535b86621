//! Configuration of a run: swarm, update rule, randomness and stopping rules.

use serde::{Deserialize, Serialize};

use crate::archive::Archive;
use crate::bounds::BoundHandling;
use crate::error::PsoError;

/// SPSO-2011 inertia weight `w = 1 / (2 ln 2) ≈ 0.7213`.
pub const SPSO2011_INERTIA: f64 = 0.721_347_520_444_481_7;
/// SPSO-2011 acceleration coefficient `c = 0.5 + ln 2 ≈ 1.1931`.
pub const SPSO2011_ACCELERATION: f64 = 1.193_147_180_559_945_3;

/// Everything that configures a run.
///
/// [`Settings::default`] reproduces the chapter (Eqs. 32–33): 40 particles,
/// at most 350 iterations, [`Variant::Chapter`], global best, velocity clamped
/// to `±0.8` in every dimension, uniform random numbers, clamping at the
/// bounds, and none of the optional stopping rules.
///
/// Serialised with `#[serde(default, deny_unknown_fields)]`, so a task file
/// can give only the fields it changes, and a misspelt field is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Swarm size (≥ 1). Chapter: 40.
    pub particles: usize,
    /// Maximum number of iterations after the initial evaluation of the swarm
    /// (0 allowed: only the initial swarm is evaluated). Chapter: 350. A full
    /// run costs `particles × (1 + max_iterations)` evaluations.
    pub max_iterations: usize,
    /// Hard cap on objective evaluations, counting the initial swarm (so it
    /// must be ≥ `particles`). The last iteration moves and evaluates only as
    /// many particles (the first ones) as the budget still allows, so the run
    /// uses exactly this many evaluations unless another rule stops it first.
    pub max_evaluations: Option<u64>,
    /// Stop as soon as the best cost is `<=` this value.
    pub target_cost: Option<f64>,
    /// Stop when the global best stagnates; see [`Stall`].
    pub stall: Option<Stall>,
    /// The chapter's stopping rule: stop as soon as the relative change of the
    /// global best between two consecutive iterations,
    /// `|g(t−1) − g(t)| / |g(t−1)|`, is below this tolerance (the chapter uses
    /// 0.01). **Trap:** the global best does not change at all in an iteration
    /// where no particle improves on it, which is common, so taken literally
    /// the rule ends the run at the first iteration without improvement. Off
    /// (`None`) by default; prefer [`Settings::stall`].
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
    /// Seed of the `ChaCha8` random number generator.
    pub seed: u64,
    /// Keep a [`HistoryEntry`](crate::HistoryEntry) per iteration in the result.
    pub record_history: bool,
    /// Keep an archive of distinct good points visited during the run
    /// ([`PsoResult::archive`](crate::PsoResult::archive)); `None` (default): off.
    pub archive: Option<Archive>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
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

/// Stop when the relative improvement of the global best,
/// `(g(t−1) − g(t)) / |g(t−1)|`, stays below `tolerance` for `iterations`
/// consecutive iterations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stall {
    /// Number of consecutive stagnant iterations that stops the run (≥ 1).
    pub iterations: usize,
    /// Relative improvement below which an iteration counts as stagnant (≥ 0).
    pub tolerance: f64,
}

/// The velocity update rule (see the crate docs for the equations).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Variant {
    /// The chapter's Eqs. 32–33: no inertia, `c1 = c2 = 1.5`:
    /// `v ← v + c1 r1 (p − x) + c2 r2 (l − x)`, `x ← x + v`.
    #[default]
    Chapter,
    /// Simplified SPSO-2011 (the form argmin and pyswarms use): inertia
    /// `w = 1/(2 ln 2)`, `c1 = c2 = 0.5 + ln 2`, per-dimension random factors:
    /// `v ← w v + c1 r1 (p − x) + c2 r2 (l − x)`.
    Spso2011,
    /// SPSO-2011 proper (Clerc 2012): `v ← w v + x' − x` with `x'` drawn
    /// in the hypersphere around the centre of gravity
    /// `G = x + c (p + l − 2x)/3` (or `x + c (p − x)/2` when the particle is
    /// its own neighbourhood best) with radius `‖G − x‖`: isotropic
    /// direction, distance from `G` uniform along the radius
    /// (`‖G − x‖ · U[0, 1)`), the default of Clerc's reference code. (Uniform
    /// in *volume* concentrates the samples near the surface in higher
    /// dimensions and the swarm stops contracting; see `docs/pso.md`.)
    /// Rotation invariant; ignores [`Settings::random`].
    Spso2011Hypersphere,
    /// The inertia-weight form `v ← w v + c1 r1 (p − x) + c2 r2 (l − x)` with
    /// your own coefficients (all finite and ≥ 0).
    Custom {
        /// Inertia weight `w`.
        inertia: f64,
        /// Cognitive coefficient `c1`.
        cognitive: f64,
        /// Social coefficient `c2`.
        social: f64,
    },
    /// Inertia-weight form with the inertia decreasing linearly over the run
    /// (Shi & Eberhart 1998): in iteration `t = 1 ..= T` (`T` =
    /// [`Settings::max_iterations`]) `w = start + (end − start)(t − 1)/(T − 1)`.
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

impl Variant {
    /// `(w, c1, c2)` of this variant (for [`Variant::LinearInertia`], `w` is
    /// the starting inertia).
    pub fn coefficients(self) -> (f64, f64, f64) {
        match self {
            Variant::Chapter => (0.0, 1.5, 1.5),
            Variant::Spso2011 | Variant::Spso2011Hypersphere => (
                SPSO2011_INERTIA,
                SPSO2011_ACCELERATION,
                SPSO2011_ACCELERATION,
            ),
            Variant::Custom {
                inertia,
                cognitive,
                social,
            } => (inertia, cognitive, social),
            Variant::LinearInertia {
                start,
                cognitive,
                social,
                ..
            } => (start, cognitive, social),
        }
    }
}

/// Neighbourhood structure: whose personal best `l` enters the social term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Topology {
    /// Every particle is informed by the best personal best of the swarm (gbest).
    #[default]
    Global,
    /// lbest ring: particle `i` is informed by the best personal best among
    /// particles `i − k ..= i + k` (indices modulo the swarm size), itself included.
    Ring {
        /// `k ≥ 1` neighbours on each side.
        neighbours: usize,
    },
    /// lbest ring whose neighbourhood grows linearly with the iterations
    /// (after Suganthan 1999): `k = neighbours` in the first iteration, the
    /// whole swarm (`k = ⌊n/2⌋`) in the last one ([`Settings::max_iterations`]).
    /// Explores like a ring early and exploits like gbest late.
    GrowingRing {
        /// `k ≥ 1` neighbours on each side in the first iteration.
        neighbours: usize,
    },
}

/// Per-dimension velocity limit `|v_j| ≤ v_max,j`, applied after each
/// velocity update (and to the initial velocities).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityClamp {
    /// No limit.
    None,
    /// The same absolute limit in every dimension (chapter: 0.8).
    Absolute(f64),
    /// `v_max,j = fraction × (upper_j − lower_j)`.
    RangeFraction(f64),
}

impl Default for VelocityClamp {
    fn default() -> Self {
        VelocityClamp::Absolute(0.8)
    }
}

/// How the initial velocities are drawn (positions are always uniform in the box).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialVelocity {
    /// All zero.
    Zero,
    /// Uniform in `±v_max,j`, or in `±(upper_j − lower_j)` without a clamp.
    #[default]
    Uniform,
    /// SPSO-2011: `(U(lower_j, upper_j) − x_j) / 2`, then clamped to `±v_max,j`.
    HalfDifference,
}

/// Distribution of the random factors `r1`, `r2` of the velocity update
/// (one pair per particle and dimension).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RandomDistribution {
    /// `U[0, 1)`: classic PSO, mean 0.5.
    #[default]
    Uniform,
    /// `|N(0, 1)|`: the chapter's "normal distribution functions" read as a
    /// magnitude, so the attractions keep their sign; mean `√(2/π) ≈ 0.80`,
    /// so effectively ~1.6× stronger attraction than uniform.
    HalfNormal,
    /// Signed `N(0, 1)`, taken literally: half of the time a term repels the
    /// particle from its attractor. Mean 0, so the swarm has no systematic
    /// pull towards the bests; offered for fidelity experiments only.
    Normal,
}

fn invalid(setting: &'static str, problem: String) -> PsoError {
    PsoError::InvalidSetting { setting, problem }
}

fn check_nonneg(setting: &'static str, v: f64) -> Result<(), PsoError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            setting,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

fn check_positive(setting: &'static str, v: f64) -> Result<(), PsoError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(setting, format!("must be finite and > 0, got {v}")))
    }
}

impl Settings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PsoError::InvalidSetting`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PsoError> {
        if self.particles == 0 {
            return Err(invalid("particles", "need at least 1 particle".into()));
        }
        if let Some(m) = self.max_evaluations
            && m < self.particles as u64
        {
            return Err(invalid(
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
            return Err(invalid("target_cost", "must not be NaN".into()));
        }
        if let Some(s) = self.stall {
            if s.iterations == 0 {
                return Err(invalid("stall.iterations", "must be >= 1".into()));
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
            return Err(invalid("topology.neighbours", "must be >= 1".into()));
        }
        if let Some(a) = self.archive {
            if a.capacity == 0 {
                return Err(invalid("archive.capacity", "must be >= 1".into()));
            }
            if !(a.separation > 0.0 && a.separation <= 1.0) {
                return Err(invalid(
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
