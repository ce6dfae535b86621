//! Uniform cubic B-spline trajectories that start and end at rest.
//!
//! This crate implements Eqs. 26–30 of the source chapter: over `[t0, tf]`
//! with `n` uniform segments of length `Δt = (tf − t0)/n`, segment `i` is
//! `x(t) = U N X̂_i` with `t = t_i + u Δt`, `U = [u³ u² u 1]`, the basis matrix
//! `N` ([`BASIS_MATRIX`]) and the four control points
//! `X̂_i = [x̂_{i−1}; x̂_i; x̂_{i+1}; x̂_{i+2}]`; velocity, acceleration and jerk
//! are `U' N X̂_i / Δt`, `U'' N X̂_i / Δt²` and `U''' N X̂_i / Δt³`. Tripling the
//! end control points (`x̂_{−1} = x̂_0 = x̂_1 = start`,
//! `x̂_{n−1} = x̂_n = x̂_{n+1} = goal`) makes the trajectory start and end at
//! rest (zero velocity and acceleration, Eqs. 29–30); the `n − 3` control
//! points in between are free and form the optimiser's decision vector.
//!
//! The crate knows nothing about robots: a point is just `dim ≥ 1` numbers
//! (the planner uses 3 for position-only and 6 for full-pose paths).
//!
//! * [`RestToRestSpline`] — pointwise, allocation-free evaluation into caller
//!   slices, cheap [`set_free`](RestToRestSpline::set_free) and
//!   [`set_time`](RestToRestSpline::set_time).
//! * [`SampleGrid`] / [`GridSamples`] — precomputed basis rows for a fixed set
//!   of nodes, batch evaluation into reused buffers, Simpson quadrature.
//! * [`straight_line_free`], [`points_to_decision`], [`decision_to_points`],
//!   [`free_len`] — the decision-vector layout and an initial guess.
//!
//! # Example
//!
//! ```
//! use spline::{GridSamples, RestToRestSpline, SampleGrid, straight_line_free};
//!
//! # fn main() -> Result<(), spline::SplineError> {
//! let start = [0.0, 0.0, 0.5];
//! let goal = [0.1, -0.2, 0.6];
//! // 5 segments => 8 control points => 2 free points (6 numbers in 3-D).
//! let free = straight_line_free(&start, &goal, 5)?;
//! assert_eq!(free.len(), spline::free_len(5, 3));
//! let mut s = RestToRestSpline::new(&start, &goal, &free, 5, 0.0, 2.0)?;
//!
//! // Rest-to-rest: at the ends the position is the end point and the
//! // velocity is zero.
//! let mut v = [1.0; 3];
//! s.velocity(0.0, &mut v)?;
//! assert_eq!(v, [0.0; 3]);
//! let mut p = [0.0; 3];
//! s.position(2.0, &mut p)?;
//! assert!(p.iter().zip(&goal).all(|(a, b)| (a - b).abs() < 1e-12));
//!
//! // Batch evaluation on a Simpson grid (8 intervals per segment), reusing buffers.
//! let grid = SampleGrid::simpson(5, 8)?;
//! let mut out = GridSamples::for_grid(&grid, 3);
//! s.set_time(0.0, 4.0)?; // e.g. the optimiser changed tf
//! grid.evaluate(&s, &mut out)?;
//! assert_eq!(out.len(), 5 * 9);
//!
//! // Integrate the squared speed over [t0, tf].
//! let speed2: Vec<f64> = (0..out.len())
//!     .map(|k| out.velocity(k).iter().map(|x| x * x).sum())
//!     .collect();
//! let energy = grid.integrate(s.dt(), &speed2)?;
//! assert!(energy > 0.0);
//! # Ok(())
//! # }
//! ```

mod basis;
mod error;
mod grid;
mod spline;

pub use crate::basis::{BASIS_MATRIX, Derivative, basis_weights, monomial_row};
pub use crate::error::{Field, SplineError};
pub use crate::grid::{GridSamples, SampleGrid};
pub use crate::spline::{
    MIN_SEGMENTS, RestToRestSpline, Sample, SplineSpec, decision_to_points, free_len,
    free_point_count, points_to_decision, straight_line_free,
};
