//! Time-optimal parametrisation of a fixed path (TOPP) by reachability analysis
//! (TOPP-RA: Pham & Pham 2018), for constraints affine in the path acceleration and the
//! squared path speed on a grid.
//!
//! The crate knows nothing about robots. A path is a parameter `s` on a grid
//! `s_0 < s_1 < … < s_N`; at every grid point `i` it carries `m` constraints
//!
//! ```text
//! lo_k ≤ a_k(s_i)·s̈ + b_k(s_i)·ṡ² + c_k(s_i) ≤ hi_k        (second order)
//! 0 ≤ ṡ² ≤ x_max(s_i)                                     (first order)
//! ```
//!
//! (a first-order bound `|r(s)|·ṡ ≤ v` becomes `x_max = (v/|r|)²`, see
//! [`speed_bound`]). With `x = ṡ²` and `u = s̈` constant on each interval,
//! `x_{i+1} = x_i + 2Δ_i u_i` exactly, so every constraint is linear in `(u_i, x_i)`.
//! [`solve`] computes the controllable sets `K_i` backwards (each a 2-variable LP, solved
//! exactly by a finite Newton iteration on the projection, see `docs/topp.md`) and then
//! picks the largest `u_i` that keeps `x_{i+1}` in `K_{i+1}` going forwards. The result is
//! the time-optimal timing among those with piecewise-constant `s̈` on the grid.
//!
//! ```
//! // A straight path of unit length: |ṡ| ≤ 1, |s̈| ≤ 1, rest to rest. Exact answer:
//! // a triangle profile with T = 2·sqrt(1/1) = 2 s (the speed limit is never reached).
//! let n = 100;
//! let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
//! let acc = topp::Constraint { a: 1.0, b: 0.0, c: 0.0, lo: -1.0, hi: 1.0 };
//! let problem = topp::Problem::new(grid, vec![acc; n + 1], vec![1.0; n + 1]).unwrap();
//! let sol = topp::solve(&problem, &topp::Options::default()).unwrap();
//! assert!((sol.total_time - 2.0).abs() < 1e-9);
//! ```

mod error;
pub mod jerk;
mod problem;
mod solver;
mod stage;
mod timing;

pub use error::{Conflict, Source, ToppError};
pub use problem::{Constraint, Discretisation, Options, Problem, speed_bound};
pub use solver::{Solver, solve};
pub use timing::{PathState, Solution, Timing};
