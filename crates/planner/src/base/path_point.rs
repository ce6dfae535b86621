//! One grid point of a path in `s`: the leg quantities the timing constraints are
//! affine in, and the layout of each point's constraint block.

use dynamics::InverseDynamics;
use dynamics::nalgebra::Vector6;

/// The leg quantities along the path at one grid point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PathPoint {
    /// Inverse dynamics at rest (`c`, lengths, det).
    pub(crate) at_rest: InverseDynamics,
    /// Force coefficient of `s̈`.
    pub(crate) a: Vector6<f64>,
    /// Force coefficient of `ṡ²`.
    pub(crate) b: Vector6<f64>,
    /// `l'(s)`.
    pub(crate) dl: Vector6<f64>,
    /// `l''(s)`.
    pub(crate) ddl: Vector6<f64>,
}

/// Constraints per grid point: `l̈_1..l̈_6`, then `f_1..f_6`; under
/// `limits.clock_tolerance` δ > 0 [`TOLERANCE_CONSTRAINTS`] more follow.
pub(crate) const CONSTRAINTS_PER_POINT: usize = 12;

/// The constraints a clock tolerance adds per grid point: `f_1..f_6` on a clock `1 + δ`
/// slower, then `f_1..f_6` and `l̈_1..l̈_6` on one `1 + δ` faster.
pub(crate) const TOLERANCE_CONSTRAINTS: usize = 18;

/// Whether constraint `k` of a grid point's block is a force limit: `f_1..f_6`, and under a
/// clock tolerance the forces on the slower and the faster clock (the layout of
/// [`push_constraints`](crate::model::problem::path::push_constraints), named by [`constraint_name`]).
pub(crate) fn is_force_constraint(k: usize) -> bool {
    (6..24).contains(&k)
}

/// The name of constraint `k` (for error messages).
pub(crate) fn constraint_name(k: usize) -> String {
    match k {
        0..6 => format!("lddot_max of leg {}", k + 1),
        6..12 => format!("f_max of leg {}", k - 5),
        12..18 => format!(
            "f_max of leg {} on the slower clock of limits.clock_tolerance",
            k - 11
        ),
        18..24 => format!(
            "f_max of leg {} on the faster clock of limits.clock_tolerance",
            k - 17
        ),
        _ => format!(
            "lddot_max of leg {} on the faster clock of limits.clock_tolerance",
            k - 23
        ),
    }
}

/// The factors `u = 1/κ²` of the clocks `1 + tol` slower and `1 + tol` faster: what
/// `limits.clock_tolerance` asks the forces (`f_s + u·(f − f_s)`), the rates (`√u·l̇`) and
/// the accelerations (`u·l̈`) to keep.
pub(crate) fn tolerance_clocks(tol: f64) -> [f64; 2] {
    [(1.0 + tol).powi(-2), (1.0 + tol).powi(2)]
}
