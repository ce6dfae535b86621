//! Error type of the crate.

use std::fmt;

/// Names the input that an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Field {
    /// The start point `x_start`.
    Start,
    /// The goal point `x_goal`.
    Goal,
    /// The flat free control points `x̂_2 .. x̂_{n-2}` (point-major).
    Free,
    /// A flat optimiser decision vector.
    Decision,
    /// A caller-supplied output slice.
    Output,
    /// The time `t` at which the spline is evaluated.
    Time,
    /// A node parameter `u` of a [`SampleGrid`](crate::SampleGrid).
    Node,
    /// A per-node value passed to [`SampleGrid::integrate`](crate::SampleGrid::integrate).
    NodeValues,
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Field::Start => "start",
            Field::Goal => "goal",
            Field::Free => "free control points",
            Field::Decision => "decision vector",
            Field::Output => "output slice",
            Field::Time => "time",
            Field::Node => "grid node u",
            Field::NodeValues => "per-node values",
        };
        f.write_str(s)
    }
}

/// Everything that can go wrong when building or evaluating a spline.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SplineError {
    /// Fewer than [`MIN_SEGMENTS`](crate::MIN_SEGMENTS) segments were requested.
    #[error("a rest-to-rest cubic B-spline needs at least {min} segments, got {got}")]
    TooFewSegments {
        /// Requested number of segments.
        got: usize,
        /// Smallest accepted number of segments.
        min: usize,
    },
    /// The start point has no coordinates (`dim` would be 0).
    #[error("the spline dimension must be at least 1 (start point is empty)")]
    ZeroDimension,
    /// A slice has the wrong length.
    #[error("{field}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input has the wrong length.
        field: Field,
        /// Required length.
        expected: usize,
        /// Length actually passed.
        got: usize,
    },
    /// An input contains NaN or an infinity.
    #[error("{field}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input holds the bad value.
        field: Field,
        /// Index of the first bad value inside that input.
        index: usize,
        /// The bad value itself.
        value: f64,
    },
    /// The time interval is not finite or not increasing (`t0 >= tf`).
    #[error("invalid time interval [{t0}, {tf}]: need finite t0 < tf")]
    InvalidTimeInterval {
        /// Requested start time.
        t0: f64,
        /// Requested final time.
        tf: f64,
    },
    /// A grid node parameter lies outside `[0, 1]`.
    #[error("grid node {index} has u = {u}, outside [0, 1]")]
    NodeOutOfRange {
        /// Index of the node within a segment.
        index: usize,
        /// The offending parameter.
        u: f64,
    },
    /// A grid was built with no nodes per segment.
    #[error("a sample grid needs at least one node per segment")]
    EmptyGrid,
    /// Simpson's rule needs an even number (≥ 2) of intervals per segment.
    #[error("Simpson's rule needs an even number >= 2 of intervals per segment, got {got}")]
    OddSimpsonIntervals {
        /// Requested number of intervals.
        got: usize,
    },
    /// A grid and a spline disagree on the number of segments.
    #[error("grid has {grid} segments but the spline has {spline}")]
    SegmentCountMismatch {
        /// Segments of the grid.
        grid: usize,
        /// Segments of the spline.
        spline: usize,
    },
    /// Integration was asked of a grid that carries no quadrature weights.
    #[error("this grid has no quadrature weights (build it with SampleGrid::simpson)")]
    NoQuadrature,
}
