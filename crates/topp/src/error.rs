//! Typed errors: bad input, or no timing exists (with the grid point and the constraints
//! that conflict there).

/// What a bound in a conflict comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Constraint `k` of grid point `point` (point `i + 1` for interval `i` under
    /// [`crate::Discretisation::Interpolation`]).
    Constraint {
        /// Index within the point's constraints.
        k: usize,
        /// Grid point.
        point: usize,
    },
    /// The speed bound `x_max` of a grid point.
    SpeedLimit {
        /// Grid point.
        point: usize,
    },
    /// `ṡ² ≥ 0`.
    NonNegativeSpeed,
    /// The next grid point's controllable set (`x_i + 2Δ_i u_i` must land in it).
    NextSet,
    /// The given end speed.
    EndSpeed,
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Constraint { k, point } => write!(f, "constraint {k} of grid point {point}"),
            Source::SpeedLimit { point } => {
                write!(f, "the speed bound x_max of grid point {point}")
            }
            Source::NonNegativeSpeed => write!(f, "sdot^2 >= 0"),
            Source::NextSet => write!(f, "the next grid point's controllable set"),
            Source::EndSpeed => write!(f, "the end speed"),
        }
    }
}

/// Why no timing exists at a grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Conflict {
    /// A constraint with `a = b = 0` whose constant `c` is outside `[lo, hi]` (e.g. a
    /// static force above its limit where the path is at rest).
    Static {
        /// The constraint.
        source: Source,
        /// `c`.
        value: f64,
        /// `lo`.
        lo: f64,
        /// `hi`.
        hi: f64,
    },
    /// The bounds on `x = ṡ²` alone cross: `lower_value > upper_value`.
    SpeedRange {
        /// Source of the lower bound.
        lower: Source,
        /// Its value.
        lower_value: f64,
        /// Source of the upper bound.
        upper: Source,
        /// Its value.
        upper_value: f64,
    },
    /// For every admissible `x`, the upper bound on `s̈` from one constraint is below the
    /// lower bound from another (the pair active where they come closest).
    Pair {
        /// Source of the binding upper bound on `s̈`.
        upper: Source,
        /// Source of the binding lower bound on `s̈`.
        lower: Source,
    },
    /// The start speed is not in the start's controllable set.
    StartSpeed {
        /// `ṡ_0²`.
        x: f64,
        /// `K_0`.
        reachable: [f64; 2],
    },
    /// The largest admissible `s̈` is unbounded (no constraint limits it).
    Unbounded,
    /// The speed is zero at both ends of an interval: the path stops there for ever.
    Standstill,
}

impl std::fmt::Display for Conflict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Conflict::Static {
                source,
                value,
                lo,
                hi,
            } => write!(
                f,
                "{source} does not depend on the motion there and its value {value} is outside [{lo}, {hi}]"
            ),
            Conflict::SpeedRange {
                lower,
                lower_value,
                upper,
                upper_value,
            } => write!(
                f,
                "{lower} needs sdot^2 >= {lower_value} but {upper} allows at most {upper_value}"
            ),
            Conflict::Pair { upper, lower } => write!(
                f,
                "no sddot satisfies both {upper} (upper bound) and {lower} (lower bound) at any admissible speed"
            ),
            Conflict::StartSpeed { x, reachable } => write!(
                f,
                "start sdot^2 = {x} is outside the controllable set [{}, {}]",
                reachable[0], reachable[1]
            ),
            Conflict::Unbounded => write!(f, "nothing bounds sddot"),
            Conflict::Standstill => write!(f, "the speed is zero on a whole interval"),
        }
    }
}

/// Errors of [`crate::solve`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ToppError {
    /// Invalid input, naming the field.
    #[error("{field}: {problem}")]
    Invalid {
        /// The field, with index.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// No timing exists.
    #[error("no timing exists at grid point {index} (s = {s}): {reason}")]
    Infeasible {
        /// Grid point (interval `index` starts there).
        index: usize,
        /// Its `s`.
        s: f64,
        /// Why.
        reason: Conflict,
    },
    /// A timing exists, but none that also meets the third-order (jerk) limits, or the
    /// conic solver of the jerk-limited solve failed ([`crate::jerk::solve`]).
    #[error("no jerk-limited timing found at grid point {index} (s = {s}): {detail}")]
    NoJerkLimitedTiming {
        /// Grid point.
        index: usize,
        /// Its `s`.
        s: f64,
        /// What breaks there.
        detail: String,
    },
}

impl ToppError {
    pub(crate) fn invalid(field: &str, problem: impl Into<String>) -> Self {
        ToppError::Invalid {
            field: field.into(),
            problem: problem.into(),
        }
    }
}
