//! Precomputed sample grids for fast, allocation-free batch evaluation.

use serde::{Deserialize, Serialize};

use crate::basis::{Derivative, basis_weights};
use crate::error::{Field, SplineError};
use crate::spline::{MIN_SEGMENTS, RestToRestSpline, check_finite};

/// A fixed set of sample nodes `(i, u_k)`: the same local parameters
/// `u_0 .. u_{m'−1}` on every segment `i = 0 .. n−1`.
///
/// Nodes are numbered segment-major, `node = i · m' + k`, where `m'` is
/// [`nodes_per_segment`](Self::nodes_per_segment). For each `u_k` the grid
/// stores the basis rows `U N`, `U' N`, `U'' N` (four numbers each); they do
/// not depend on the segment nor on `Δt`, so one grid serves any free points
/// and any time interval of a spline with the same number of segments.
///
/// A node at `u = 1` of segment `i` and one at `u = 0` of segment `i + 1`
/// are the same instant and both appear (simple, uniform indexing; the
/// values agree by C² continuity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleGrid {
    n_segments: usize,
    nodes_u: Vec<f64>,
    /// `[U N, U' N, U'' N]` per local node.
    rows: Vec<[[f64; 4]; 3]>,
    /// Per local node; `Some` for Simpson grids.
    quadrature: Option<Vec<f64>>,
}

impl SampleGrid {
    /// A grid with the given local parameters (each in `[0, 1]`, at least one)
    /// on each of `n_segments` segments. It carries no quadrature weights.
    pub fn new(n_segments: usize, nodes_u: &[f64]) -> Result<Self, SplineError> {
        if n_segments < MIN_SEGMENTS {
            return Err(SplineError::TooFewSegments {
                got: n_segments,
                min: MIN_SEGMENTS,
            });
        }
        if nodes_u.is_empty() {
            return Err(SplineError::EmptyGrid);
        }
        check_finite(Field::Node, nodes_u)?;
        if let Some(index) = nodes_u.iter().position(|u| !(0.0..=1.0).contains(u)) {
            return Err(SplineError::NodeOutOfRange {
                index,
                u: nodes_u[index],
            });
        }
        let rows = nodes_u
            .iter()
            .map(|&u| {
                [
                    basis_weights(u, Derivative::Position),
                    basis_weights(u, Derivative::Velocity),
                    basis_weights(u, Derivative::Acceleration),
                ]
            })
            .collect();
        Ok(Self {
            n_segments,
            nodes_u: nodes_u.to_vec(),
            rows,
            quadrature: None,
        })
    }

    /// The composite-Simpson grid: `m` intervals per segment (`m` even, ≥ 2),
    /// nodes `u = 0, 1/m, …, 1`, with the Simpson weights
    /// `w = (1, 4, 2, 4, …, 2, 4, 1) / (3m)` (see
    /// [`quadrature_weights`](Self::quadrature_weights)).
    pub fn simpson(n_segments: usize, m: usize) -> Result<Self, SplineError> {
        if m < 2 || m % 2 != 0 {
            return Err(SplineError::OddSimpsonIntervals { got: m });
        }
        let nodes: Vec<f64> = (0..=m).map(|k| k as f64 / m as f64).collect();
        let mut grid = Self::new(n_segments, &nodes)?;
        let w = (0..=m)
            .map(|k| {
                let c = if k == 0 || k == m {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c / (3.0 * m as f64)
            })
            .collect();
        grid.quadrature = Some(w);
        Ok(grid)
    }

    /// Number of segments the grid is built for.
    pub fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// Number of nodes on each segment (`m + 1` for a Simpson grid).
    pub fn nodes_per_segment(&self) -> usize {
        self.nodes_u.len()
    }

    /// Total number of nodes, `n_segments · nodes_per_segment`.
    pub fn len(&self) -> usize {
        self.n_segments * self.nodes_u.len()
    }

    /// Always `false`: a grid has at least one node (kept for API symmetry).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The local parameters `u_k`, shared by all segments.
    pub fn nodes_u(&self) -> &[f64] {
        &self.nodes_u
    }

    /// The `(segment, u)` of node number `node`, or `None` if out of range.
    pub fn node(&self, node: usize) -> Option<(usize, f64)> {
        (node < self.len()).then(|| {
            let m = self.nodes_u.len();
            (node / m, self.nodes_u[node % m])
        })
    }

    /// The basis row `U⁽ᵈ⁾ N` (derivative in `u`, not scaled by `Δt`) for local
    /// node `k`, or `None` if `k ≥ nodes_per_segment`.
    pub fn basis_row(&self, k: usize, d: Derivative) -> Option<[f64; 4]> {
        let r = self.rows.get(k)?;
        Some(match d {
            Derivative::Position => r[0],
            Derivative::Velocity => r[1],
            Derivative::Acceleration => r[2],
            Derivative::Jerk => basis_weights(self.nodes_u[k], d),
        })
    }

    /// Per-local-node quadrature weights `w_k` for `[0, 1]` (Simpson grids
    /// only), so that `∫_{t0}^{tf} F dt ≈ Σ_i Δt Σ_k w_k F(i, u_k)`.
    pub fn quadrature_weights(&self) -> Option<&[f64]> {
        self.quadrature.as_deref()
    }

    /// Integrates per-node values `values[i · m' + k] = F(i, u_k)` over the
    /// whole interval: `Σ_i Δt Σ_k w_k F(i, u_k)`, with `dt = Δt` (e.g.
    /// [`RestToRestSpline::dt`]). Exact for `F` piecewise cubic in `t` on a
    /// Simpson grid.
    pub fn integrate(&self, dt: f64, values: &[f64]) -> Result<f64, SplineError> {
        let w = self
            .quadrature
            .as_deref()
            .ok_or(SplineError::NoQuadrature)?;
        if values.len() != self.len() {
            return Err(SplineError::DimensionMismatch {
                field: Field::NodeValues,
                expected: self.len(),
                got: values.len(),
            });
        }
        let sum: f64 = values
            .chunks_exact(w.len())
            .map(|seg| seg.iter().zip(w).map(|(v, w)| v * w).sum::<f64>())
            .sum();
        Ok(dt * sum)
    }

    /// Fills `out` with time, position, velocity and acceleration at every
    /// node of the grid for `spline`.
    ///
    /// `out`'s buffers are resized to fit (this allocates only when they are
    /// too small, i.e. at most once for a reused `out`); the evaluation loop
    /// itself never allocates. Fails if the segment counts differ.
    pub fn evaluate(
        &self,
        spline: &RestToRestSpline,
        out: &mut GridSamples,
    ) -> Result<(), SplineError> {
        if spline.n_segments() != self.n_segments {
            return Err(SplineError::SegmentCountMismatch {
                grid: self.n_segments,
                spline: spline.n_segments(),
            });
        }
        let dim = spline.dim();
        let len = self.len();
        out.resize(len, dim);
        let dt = spline.dt();
        let t0 = spline.t0();
        out.dt = dt;
        out.t0 = t0;
        let inv_dt = 1.0 / dt;
        let inv_dt2 = inv_dt * inv_dt;
        let control = spline.control_points();
        let m = self.nodes_u.len();

        for i in 0..self.n_segments {
            let c = &control[i * dim..(i + 4) * dim];
            let (c0, rest) = c.split_at(dim);
            let (c1, rest) = rest.split_at(dim);
            let (c2, c3) = rest.split_at(dim);
            for (k, (&u, [wp, wv, wa])) in self.nodes_u.iter().zip(&self.rows).enumerate() {
                let wv = wv.map(|w| w * inv_dt);
                let wa = wa.map(|w| w * inv_dt2);
                let node = i * m + k;
                out.time[node] = t0 + (i as f64 + u) * dt;
                let range = node * dim..(node + 1) * dim;
                let p = &mut out.position[range.clone()];
                let v = &mut out.velocity[range.clone()];
                let a = &mut out.acceleration[range];
                for d in 0..dim {
                    let (x0, x1, x2, x3) = (c0[d], c1[d], c2[d], c3[d]);
                    p[d] = wp[0] * x0 + wp[1] * x1 + wp[2] * x2 + wp[3] * x3;
                    v[d] = wv[0] * x0 + wv[1] * x1 + wv[2] * x2 + wv[3] * x3;
                    a[d] = wa[0] * x0 + wa[1] * x1 + wa[2] * x2 + wa[3] * x3;
                }
            }
        }
        Ok(())
    }
}

/// Reusable output buffers of [`SampleGrid::evaluate`]: node-major, `dim`
/// numbers per node.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GridSamples {
    dim: usize,
    dt: f64,
    t0: f64,
    time: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
}

impl GridSamples {
    /// Empty buffers; the first [`SampleGrid::evaluate`] sizes them.
    pub fn new() -> Self {
        Self::default()
    }

    /// Buffers already sized for `grid` and dimension `dim`, so that even the
    /// first evaluation does not allocate.
    pub fn for_grid(grid: &SampleGrid, dim: usize) -> Self {
        let mut s = Self::default();
        s.resize(grid.len(), dim);
        s
    }

    fn resize(&mut self, len: usize, dim: usize) {
        self.dim = dim;
        self.time.resize(len, 0.0);
        self.position.resize(len * dim, 0.0);
        self.velocity.resize(len * dim, 0.0);
        self.acceleration.resize(len * dim, 0.0);
    }

    /// Coordinates per node.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of nodes held.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// `true` before the first evaluation.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// `Δt` of the spline last evaluated.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// `t0` of the spline last evaluated.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// The time of every node, `t_i + u_k Δt`.
    pub fn times(&self) -> &[f64] {
        &self.time
    }

    /// All positions, flat and node-major.
    pub fn positions(&self) -> &[f64] {
        &self.position
    }

    /// All velocities, flat and node-major.
    pub fn velocities(&self) -> &[f64] {
        &self.velocity
    }

    /// All accelerations, flat and node-major.
    pub fn accelerations(&self) -> &[f64] {
        &self.acceleration
    }

    /// Position at node `node` (panics if `node ≥ len()`).
    pub fn position(&self, node: usize) -> &[f64] {
        &self.position[node * self.dim..(node + 1) * self.dim]
    }

    /// Velocity at node `node` (panics if `node ≥ len()`).
    pub fn velocity(&self, node: usize) -> &[f64] {
        &self.velocity[node * self.dim..(node + 1) * self.dim]
    }

    /// Acceleration at node `node` (panics if `node ≥ len()`).
    pub fn acceleration(&self, node: usize) -> &[f64] {
        &self.acceleration[node * self.dim..(node + 1) * self.dim]
    }
}
