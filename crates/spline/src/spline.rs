//! The rest-to-rest uniform cubic B-spline trajectory (Eqs. 26–30).

use serde::{Deserialize, Serialize};

use crate::basis::{Derivative, basis_weights};
use crate::error::{Field, SplineError};

/// Smallest accepted number of uniform segments `n`.
///
/// With `n = 3` the six tripled end control points are all there is: the path
/// has no free points and is fixed by `start`, `goal` and the time interval.
pub const MIN_SEGMENTS: usize = 3;

/// Number of free control points `x̂_2 .. x̂_{n−2}` for `n_segments` segments,
/// i.e. `n − 3` (0 when `n < 3`).
pub fn free_point_count(n_segments: usize) -> usize {
    n_segments.saturating_sub(3)
}

/// Length of the flat free-point vector: `(n − 3) · dim` (0 when `n < 3`).
pub fn free_len(n_segments: usize, dim: usize) -> usize {
    free_point_count(n_segments) * dim
}

/// Returns `Err(NonFinite)` for the first non-finite entry of `values`.
pub(crate) fn check_finite(field: Field, values: &[f64]) -> Result<(), SplineError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SplineError::NonFinite {
            field,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

fn check_len(field: Field, expected: usize, got: usize) -> Result<(), SplineError> {
    if expected == got {
        Ok(())
    } else {
        Err(SplineError::DimensionMismatch {
            field,
            expected,
            got,
        })
    }
}

fn check_segments(n_segments: usize) -> Result<(), SplineError> {
    if n_segments < MIN_SEGMENTS {
        Err(SplineError::TooFewSegments {
            got: n_segments,
            min: MIN_SEGMENTS,
        })
    } else {
        Ok(())
    }
}

fn check_interval(t0: f64, tf: f64) -> Result<(), SplineError> {
    // `t0 < tf` is false for NaN as well.
    if t0.is_finite() && tf.is_finite() && t0 < tf {
        Ok(())
    } else {
        Err(SplineError::InvalidTimeInterval { t0, tf })
    }
}

/// Validates start/goal and returns the dimension.
fn check_endpoints(start: &[f64], goal: &[f64]) -> Result<usize, SplineError> {
    let dim = start.len();
    if dim == 0 {
        return Err(SplineError::ZeroDimension);
    }
    check_len(Field::Goal, dim, goal.len())?;
    check_finite(Field::Start, start)?;
    check_finite(Field::Goal, goal)?;
    Ok(dim)
}

/// Free control points that put the whole trajectory on the straight segment
/// from `start` to `goal` — a natural initial guess for an optimiser.
///
/// Free point `j` (control point `x̂_{j+2}`, `j = 0 .. n−4`) is
/// `start + (j+1)/(n−2) · (goal − start)`, so the control points
/// `x̂_1 = start, x̂_2, …, x̂_{n−1} = goal` are evenly spaced on the segment.
/// Every position then lies on the segment (each point is a convex
/// combination of collinear control points) and moves monotonically from
/// `start` to `goal`. The speed is **not** constant: it is zero at both ends
/// (rest-to-rest) and the profile is not symmetric-trapezoidal either.
///
/// Returns a vector of length [`free_len`]`(n_segments, dim)`; empty for `n = 3`.
pub fn straight_line_free(
    start: &[f64],
    goal: &[f64],
    n_segments: usize,
) -> Result<Vec<f64>, SplineError> {
    check_segments(n_segments)?;
    let dim = check_endpoints(start, goal)?;
    let count = free_point_count(n_segments);
    let mut free = Vec::with_capacity(count * dim);
    let denom = (n_segments - 2) as f64;
    for j in 0..count {
        let lambda = (j + 1) as f64 / denom;
        free.extend(start.iter().zip(goal).map(|(s, g)| s + lambda * (g - s)));
    }
    Ok(free)
}

/// Flattens a list of points (each of length `dim`) into the point-major
/// decision vector used by [`RestToRestSpline::set_free`]: point 0's `dim`
/// coordinates, then point 1's, …
pub fn points_to_decision<P: AsRef<[f64]>>(
    points: &[P],
    dim: usize,
) -> Result<Vec<f64>, SplineError> {
    if dim == 0 {
        return Err(SplineError::ZeroDimension);
    }
    let mut x = Vec::with_capacity(points.len() * dim);
    for p in points {
        let p = p.as_ref();
        check_len(Field::Free, dim, p.len())?;
        x.extend_from_slice(p);
    }
    Ok(x)
}

/// Splits a point-major decision vector back into points of length `dim`;
/// the inverse of [`points_to_decision`].
pub fn decision_to_points(x: &[f64], dim: usize) -> Result<Vec<Vec<f64>>, SplineError> {
    if dim == 0 {
        return Err(SplineError::ZeroDimension);
    }
    if x.len() % dim != 0 {
        return Err(SplineError::DimensionMismatch {
            field: Field::Decision,
            expected: x.len().div_ceil(dim) * dim,
            got: x.len(),
        });
    }
    Ok(x.chunks_exact(dim).map(<[f64]>::to_vec).collect())
}

/// Plain, serialisable description of a [`RestToRestSpline`]; converting it
/// with [`RestToRestSpline::try_from`] validates it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SplineSpec {
    /// Start point `x_start` (its length is the dimension).
    pub start: Vec<f64>,
    /// Goal point `x_goal`.
    pub goal: Vec<f64>,
    /// Free control points, flat and point-major, length `(n − 3) · dim`.
    pub free: Vec<f64>,
    /// Number of uniform segments `n ≥ 3`.
    pub n_segments: usize,
    /// Start time `t0`.
    pub t0: f64,
    /// Final time `tf > t0`.
    pub tf: f64,
}

/// Position, velocity, acceleration and jerk at one time, as owned vectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The time (after clamping to `[t0, tf]`).
    pub t: f64,
    /// `x(t)`.
    pub position: Vec<f64>,
    /// `ẋ(t)`.
    pub velocity: Vec<f64>,
    /// `ẍ(t)`.
    pub acceleration: Vec<f64>,
    /// `x⃛(t)` (piecewise constant; see [`RestToRestSpline::jerk`]).
    pub jerk: Vec<f64>,
}

/// A uniform cubic B-spline over `[t0, tf]` with `n` segments whose end control
/// points are tripled, so it starts at rest at `start` and ends at rest at
/// `goal` (Eqs. 26–30).
///
/// All `n + 3` control points `x̂_{−1} .. x̂_{n+1}` are stored flat and
/// point-major; `x̂_{−1} = x̂_0 = x̂_1 = start`, `x̂_{n−1} = x̂_n = x̂_{n+1} = goal`,
/// and the `n − 3` points in between are free.
///
/// **Times outside `[t0, tf]` are clamped** to the interval. For position,
/// velocity and acceleration that is exactly the rest state held before `t0`
/// and after `tf` (the end point, zero, zero); jerk returns the one-sided value
/// of the end segment. Non-finite times are rejected.
///
/// Serialises as a [`SplineSpec`] and validates it when deserialising.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SplineSpec", into = "SplineSpec")]
pub struct RestToRestSpline {
    dim: usize,
    n_segments: usize,
    t0: f64,
    tf: f64,
    /// `(n + 3) · dim` numbers; control point `k` starts at `(k + 1) · dim`.
    control: Vec<f64>,
}

impl RestToRestSpline {
    /// Builds the spline from its end points, the flat free control points
    /// (length [`free_len`]`(n_segments, start.len())`, point-major), the number
    /// of segments and the time interval.
    pub fn new(
        start: &[f64],
        goal: &[f64],
        free: &[f64],
        n_segments: usize,
        t0: f64,
        tf: f64,
    ) -> Result<Self, SplineError> {
        check_segments(n_segments)?;
        let dim = check_endpoints(start, goal)?;
        check_len(Field::Free, free_len(n_segments, dim), free.len())?;
        check_finite(Field::Free, free)?;
        check_interval(t0, tf)?;
        let mut control = Vec::with_capacity((n_segments + 3) * dim);
        for _ in 0..3 {
            control.extend_from_slice(start);
        }
        control.extend_from_slice(free);
        for _ in 0..3 {
            control.extend_from_slice(goal);
        }
        debug_assert_eq!(control.len(), (n_segments + 3) * dim);
        Ok(Self {
            dim,
            n_segments,
            t0,
            tf,
            control,
        })
    }

    /// The spline along the straight segment from `start` to `goal`, with the
    /// free points of [`straight_line_free`].
    pub fn straight_line(
        start: &[f64],
        goal: &[f64],
        n_segments: usize,
        t0: f64,
        tf: f64,
    ) -> Result<Self, SplineError> {
        let free = straight_line_free(start, goal, n_segments)?;
        Self::new(start, goal, &free, n_segments, t0, tf)
    }

    /// Number of coordinates per point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of uniform segments `n`.
    pub fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// Start time `t0`.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// Final time `tf`.
    pub fn tf(&self) -> f64 {
        self.tf
    }

    /// Duration `tf − t0`.
    pub fn duration(&self) -> f64 {
        self.tf - self.t0
    }

    /// Segment length `Δt = (tf − t0) / n`.
    pub fn dt(&self) -> f64 {
        (self.tf - self.t0) / self.n_segments as f64
    }

    /// The start point.
    pub fn start(&self) -> &[f64] {
        &self.control[..self.dim]
    }

    /// The goal point.
    pub fn goal(&self) -> &[f64] {
        &self.control[(self.n_segments + 2) * self.dim..]
    }

    /// The free control points `x̂_2 .. x̂_{n−2}`, flat and point-major; this is
    /// the decision vector an optimiser works on.
    pub fn free(&self) -> &[f64] {
        &self.control[3 * self.dim..self.n_segments * self.dim]
    }

    /// Replaces the free control points (same layout as [`free`](Self::free)).
    /// On error the spline is left unchanged. Does not allocate.
    pub fn set_free(&mut self, free: &[f64]) -> Result<(), SplineError> {
        check_len(Field::Free, free_len(self.n_segments, self.dim), free.len())?;
        check_finite(Field::Free, free)?;
        let range = 3 * self.dim..self.n_segments * self.dim;
        self.control[range].copy_from_slice(free);
        Ok(())
    }

    /// All `n + 3` control points `x̂_{−1} .. x̂_{n+1}`, flat and point-major.
    pub fn control_points(&self) -> &[f64] {
        &self.control
    }

    /// Control point `x̂_k` for `k = −1 ..= n+1`, or `None` outside that range.
    pub fn control_point(&self, k: isize) -> Option<&[f64]> {
        let j = usize::try_from(k.checked_add(1)?).ok()?;
        if j >= self.n_segments + 3 {
            return None;
        }
        Some(&self.control[j * self.dim..(j + 1) * self.dim])
    }

    /// The four control points `X̂_i = [x̂_{i−1}; x̂_i; x̂_{i+1}; x̂_{i+2}]` of
    /// segment `i`, flat (`4 · dim` numbers), or `None` if `i ≥ n`.
    pub fn segment_control_points(&self, i: usize) -> Option<&[f64]> {
        (i < self.n_segments).then(|| &self.control[i * self.dim..(i + 4) * self.dim])
    }

    /// Changes the time interval; `O(1)`, the control points are untouched.
    /// On error the spline is left unchanged.
    pub fn set_time(&mut self, t0: f64, tf: f64) -> Result<(), SplineError> {
        check_interval(t0, tf)?;
        self.t0 = t0;
        self.tf = tf;
        Ok(())
    }

    /// By-value form of [`set_time`](Self::set_time).
    pub fn with_time(mut self, t0: f64, tf: f64) -> Result<Self, SplineError> {
        self.set_time(t0, tf)?;
        Ok(self)
    }

    /// The segment `i` and local parameter `u ∈ [0, 1]` with
    /// `t = t_i + u Δt`, after clamping `t` to `[t0, tf]`.
    ///
    /// An interior knot `t_i` belongs to segment `i` (with `u = 0`); `tf`
    /// belongs to the last segment (`i = n − 1`, `u = 1`).
    pub fn segment_of(&self, t: f64) -> Result<(usize, f64), SplineError> {
        if !t.is_finite() {
            return Err(SplineError::NonFinite {
                field: Field::Time,
                index: 0,
                value: t,
            });
        }
        let t = t.clamp(self.t0, self.tf);
        let n = self.n_segments as f64;
        // Dividing by the whole duration first makes t = tf give exactly n.
        let s = (t - self.t0) / (self.tf - self.t0) * n;
        let i = (s.floor().max(0.0) as usize).min(self.n_segments - 1);
        let u = (s - i as f64).clamp(0.0, 1.0);
        Ok((i, u))
    }

    /// Evaluates the derivative `d` on segment `i` at local parameter `u`.
    /// `i < n` and `out.len() == dim` must already hold.
    fn eval_local(&self, i: usize, u: f64, d: Derivative, out: &mut [f64]) {
        let dim = self.dim;
        let scale = d.time_scale(self.dt());
        let w = basis_weights(u, d).map(|w| w * scale);
        let c = &self.control[i * dim..(i + 4) * dim];
        let (c0, rest) = c.split_at(dim);
        let (c1, rest) = rest.split_at(dim);
        let (c2, c3) = rest.split_at(dim);
        for (k, o) in out.iter_mut().enumerate() {
            *o = w[0] * c0[k] + w[1] * c1[k] + w[2] * c2[k] + w[3] * c3[k];
        }
    }

    /// Writes the derivative `d` of the trajectory at time `t` into `out`
    /// (length `dim`). Allocation-free. `t` is clamped to `[t0, tf]`.
    pub fn evaluate(&self, t: f64, d: Derivative, out: &mut [f64]) -> Result<(), SplineError> {
        check_len(Field::Output, self.dim, out.len())?;
        let (i, u) = self.segment_of(t)?;
        self.eval_local(i, u, d, out);
        Ok(())
    }

    /// Position `x(t) = U N X̂_i` (Eq. 26) into `out` (length `dim`).
    pub fn position(&self, t: f64, out: &mut [f64]) -> Result<(), SplineError> {
        self.evaluate(t, Derivative::Position, out)
    }

    /// Velocity `ẋ(t) = U' N X̂_i / Δt` into `out` (length `dim`).
    pub fn velocity(&self, t: f64, out: &mut [f64]) -> Result<(), SplineError> {
        self.evaluate(t, Derivative::Velocity, out)
    }

    /// Acceleration `ẍ(t) = U'' N X̂_i / Δt²` into `out` (length `dim`).
    pub fn acceleration(&self, t: f64, out: &mut [f64]) -> Result<(), SplineError> {
        self.evaluate(t, Derivative::Acceleration, out)
    }

    /// Jerk `U''' N X̂_i / Δt³` into `out` (length `dim`).
    ///
    /// Jerk is constant on each segment and jumps at the knots; at an
    /// interior knot the value of the segment to the right is returned (the
    /// [`segment_of`](Self::segment_of) convention), at `tf` that of the last
    /// segment.
    pub fn jerk(&self, t: f64, out: &mut [f64]) -> Result<(), SplineError> {
        self.evaluate(t, Derivative::Jerk, out)
    }

    /// Convenience: everything at time `t` as owned vectors (allocates).
    pub fn eval(&self, t: f64) -> Result<Sample, SplineError> {
        let (i, u) = self.segment_of(t)?;
        let mut out = [
            vec![0.0; self.dim],
            vec![0.0; self.dim],
            vec![0.0; self.dim],
            vec![0.0; self.dim],
        ];
        for (d, o) in Derivative::ALL.into_iter().zip(out.iter_mut()) {
            self.eval_local(i, u, d, o);
        }
        let [position, velocity, acceleration, jerk] = out;
        Ok(Sample {
            t: t.clamp(self.t0, self.tf),
            position,
            velocity,
            acceleration,
            jerk,
        })
    }

    /// The plain description of this spline.
    pub fn to_spec(&self) -> SplineSpec {
        SplineSpec {
            start: self.start().to_vec(),
            goal: self.goal().to_vec(),
            free: self.free().to_vec(),
            n_segments: self.n_segments,
            t0: self.t0,
            tf: self.tf,
        }
    }
}

impl TryFrom<SplineSpec> for RestToRestSpline {
    type Error = SplineError;

    fn try_from(s: SplineSpec) -> Result<Self, SplineError> {
        Self::new(&s.start, &s.goal, &s.free, s.n_segments, s.t0, s.tf)
    }
}

impl From<RestToRestSpline> for SplineSpec {
    fn from(s: RestToRestSpline) -> Self {
        s.to_spec()
    }
}
