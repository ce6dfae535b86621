//! The worst value of a quantity along a trajectory, and the near-zero rule of
//! `det(Jacob)`.

use serde::Serialize;

/// `|det(Jacob)|` below this fraction of the smaller of its values at the two ends counts
/// as touching a singularity.
pub const NEAR_ZERO_DET_FRACTION: f64 = 1e-3;

/// The near-zero threshold of `|det(Jacob)|` for a path whose ends have `det_a` and
/// `det_b`: [`NEAR_ZERO_DET_FRACTION`] of the smaller magnitude. The one rule of the dense
/// check, the continuous `det` test and the time-optimal timing's grid test.
pub(crate) fn near_zero_det_threshold(det_a: f64, det_b: f64) -> f64 {
    NEAR_ZERO_DET_FRACTION * det_a.abs().min(det_b.abs())
}

/// A worst value: the value, the leg (1-based) and the time where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Leg, 1-based (0 when not per leg).
    pub leg: usize,
    /// Time, s.
    pub t: f64,
}
