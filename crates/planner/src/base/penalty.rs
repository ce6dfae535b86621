//! Eq. 31's penalties: the node penalties, the one rule that prices a violation
//! ([`penalty`]), the counts of violations and the evaluation of a decision vector.

use serde::Serialize;
use task::PenaltyStyle;

/// Penalty added per Simpson node at which the inverse dynamics fails (singular `Jacob`,
/// vertical leg): larger than any feasible cost of the chapter's problems by orders of
/// magnitude, so a path through a singularity never wins.
pub const SINGULAR_NODE_PENALTY: f64 = 1e9;
/// Penalty per integration node where `det(Jacob)` has the opposite sign to the start.
pub const SIGN_FLIP_NODE_PENALTY: f64 = 1e8;

/// Counts of violated (segment, leg) pairs per constraint, and of bad nodes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ViolationCounts {
    /// Leg (or stroke) shorter than `l_min`.
    pub l_min: usize,
    /// Leg (or stroke) longer than `l_max`.
    pub l_max: usize,
    /// `|l̇| > l̇_max`.
    pub ldot_max: usize,
    /// `|l̈| > l̈_max`.
    pub lddot_max: usize,
    /// `|f| > f_max`.
    pub f_max: usize,
    /// Nodes where the inverse dynamics failed (singular).
    pub singular_nodes: usize,
    /// Nodes where `det(Jacob)` has the opposite sign to the start's.
    pub det_sign_flips: usize,
    /// Paths whose `sign·det(Jacob)` falls below the near-zero threshold of the dense
    /// check (`check::NEAR_ZERO_DET_FRACTION` of the smaller end value) at a grid point or
    /// between two, found by golden-section search from the grid's local minima (the
    /// time-optimal timing's evaluation, `timing.rs`; 0 or 1).
    #[serde(skip_serializing_if = "is_zero")]
    pub det_dips: usize,
    /// Violated (segment, leg) force–speed envelope checks (robots with actuator data).
    #[serde(skip_serializing_if = "is_zero")]
    pub envelope: usize,
    /// Legs whose RMS force exceeds `continuous_force` (robots with actuator data).
    #[serde(skip_serializing_if = "is_zero")]
    pub thermal: usize,
    /// Violated (segment, leg, joint limit) triples (robots with joint limits only).
    #[serde(skip_serializing_if = "is_zero")]
    pub joints: usize,
    /// Violated (segment, pair of legs) interference checks (robots with leg radii only).
    #[serde(skip_serializing_if = "is_zero")]
    pub interference: usize,
    /// Travel time or energy above the uniform-clock plan's (`dominate_uniform` only).
    #[serde(skip_serializing_if = "is_zero")]
    pub dominance: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl ViolationCounts {
    /// No violation at all.
    pub fn is_clean(&self) -> bool {
        *self == ViolationCounts::default()
    }
}

/// The pseudo-cost of one decision vector and its parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evaluation {
    /// Pseudo-cost `G` = cost + penalty (what the optimiser minimises).
    pub pseudo_cost: f64,
    /// The cost proper (force integral, time, energy or mixed).
    pub cost: f64,
    /// Sum of penalties.
    pub penalty: f64,
    /// `∫ Σ|f_i| dt`, N·s.
    pub force_integral: f64,
    /// `∫ Σ|f_i l̇_i| dt`, J.
    pub actuator_energy: f64,
    /// `∫ fᵀ l̇ dt`, J.
    pub literal_energy: f64,
    /// Electrical energy with regeneration (robots with actuator data), J.
    pub electrical_energy: Option<f64>,
    /// `t_f − t_0`, s.
    pub travel_time: f64,
    /// Violations at the Simpson nodes.
    pub violations: ViolationCounts,
}

/// Penalty of one violation (Eq. 31), counted into `count` when there is one: `weight`
/// for the step style, `weight · violation / (1 % of |limit|)` for the graded one; 0 when
/// `violation <= 0`. Every limit of the planner (node checks, the time-optimal option's
/// grid, the machine limits) is priced by this one rule.
pub(crate) fn penalty(
    style: PenaltyStyle,
    weight: f64,
    violation: f64,
    limit: f64,
    count: &mut usize,
) -> f64 {
    if violation > 0.0 {
        *count += 1;
        match style {
            PenaltyStyle::Step => weight,
            PenaltyStyle::Graded => weight * violation / (0.01 * limit.abs().max(1e-9)),
        }
    } else {
        0.0
    }
}

/// The pseudo-cost the optimisers see: `cost + penalty`, with NaN (a failed quantity
/// somewhere) made `+∞` so that such a path never wins.
pub(crate) fn pseudo_cost_of(cost_plus_penalty: f64) -> f64 {
    if cost_plus_penalty.is_nan() {
        f64::INFINITY
    } else {
        cost_plus_penalty
    }
}
