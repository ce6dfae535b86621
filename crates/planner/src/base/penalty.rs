//! Eq. 31's penalties: the node penalties, the one rule that prices a violation
//! ([`penalty`]), the counts of violations and the evaluation of a decision vector.

use serde::Serialize;
use task::{PenaltyStyle, Task};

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
    /// time-optimal timing's evaluation, `model/problem/timed.rs`; 0 or 1).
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

/// Worst values of the limited quantities over a set of samples (per leg).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LegExtremes {
    pub(crate) min_len: f64,
    pub(crate) max_len: f64,
    pub(crate) max_ldot: f64,
    pub(crate) max_lddot: f64,
    pub(crate) max_f: f64,
}

impl LegExtremes {
    /// The extremes of one sample (a constraint point).
    pub(crate) fn of(length: f64, rate: f64, acceleration: f64, force: f64) -> LegExtremes {
        LegExtremes {
            min_len: length,
            max_len: length,
            max_ldot: rate.abs(),
            max_lddot: acceleration.abs(),
            max_f: force.abs(),
        }
    }

    /// Add the penalties of Eqs. 22–25 for these extremes against the tightened limits
    /// `tight` (`[l_min, l_max, l̇_max, l̈_max, f_max]`, `Problem::tightened_limits`) to
    /// `total`, one limit after the other (the order of the sum is part of the result),
    /// counting violations into `v`. Graded penalties scale by the task's real limits.
    pub(crate) fn add_penalties(
        &self,
        task: &Task,
        tight: [f64; 5],
        total: &mut f64,
        v: &mut ViolationCounts,
    ) {
        let lim = task.limits;
        let w = task.penalty.weights;
        let style = task.penalty.style;
        let [l_min, l_max, ldot_max, lddot_max, f_max] = tight;
        *total += penalty(style, w[0], l_min - self.min_len, lim.l_max, &mut v.l_min);
        *total += penalty(style, w[1], self.max_len - l_max, lim.l_max, &mut v.l_max);
        *total += penalty(
            style,
            w[2],
            self.max_ldot - ldot_max,
            lim.ldot_max,
            &mut v.ldot_max,
        );
        *total += penalty(
            style,
            w[3],
            self.max_lddot - lddot_max,
            lim.lddot_max,
            &mut v.lddot_max,
        );
        *total += penalty(style, w[4], self.max_f - f_max, lim.f_max, &mut v.f_max);
    }

    pub(crate) const EMPTY: LegExtremes = LegExtremes {
        min_len: f64::INFINITY,
        max_len: f64::NEG_INFINITY,
        max_ldot: 0.0,
        max_lddot: 0.0,
        max_f: 0.0,
    };
}
