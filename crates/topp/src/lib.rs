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
mod stage;

use stage::{Stage, StageKind};

pub use error::{Conflict, Source, ToppError};

/// One second-order constraint at one grid point: `lo ≤ a·s̈ + b·ṡ² + c ≤ hi`.
/// `lo` may be `-∞` and `hi` `+∞` (one-sided); the rest must be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// Coefficient of `s̈`.
    pub a: f64,
    /// Coefficient of `ṡ²`.
    pub b: f64,
    /// Constant term.
    pub c: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// Where the constraints of grid point `i + 1` enter the LP of interval `i`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Discretisation {
    /// TOPP-RA's "collocation": the constraints of point `i` bound `(u_i, x_i)` only. The
    /// value of `s̈` used on interval `i` is never checked at its right end, so a
    /// constraint can be broken just before a grid point (at a rest-to-rest end, where
    /// the coefficients vanish at `s_0`, by a whole interval's growth).
    Collocation,
    /// TOPP-RA's "first-order interpolation" (the default): interval `i` must also satisfy
    /// the constraints of point `i + 1` with its own `s̈ = u_i` and
    /// `x_{i+1} = x_i + 2Δ_i u_i`, so both ends of every interval are checked.
    #[default]
    Interpolation,
}

/// Boundary speeds and the discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// `ṡ` at `s_0` (default 0: start at rest).
    pub start_speed: f64,
    /// `ṡ` at `s_N` (default 0: end at rest).
    pub end_speed: f64,
    /// See [`Discretisation`].
    pub discretisation: Discretisation,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            start_speed: 0.0,
            end_speed: 0.0,
            discretisation: Discretisation::Interpolation,
        }
    }
}

/// The bound on `x = ṡ²` that a first-order constraint `|rate|·ṡ ≤ v_max` implies:
/// `(v_max/|rate|)²`, or `+∞` when `rate` is zero.
pub fn speed_bound(rate: f64, v_max: f64) -> f64 {
    if rate == 0.0 {
        f64::INFINITY
    } else {
        (v_max / rate).powi(2)
    }
}

/// A validated problem: the grid, `m = constraints.len() / grid.len()` constraints per
/// grid point (constraint `k` of point `i` at `constraints[i·m + k]`) and the speed
/// bounds `x_max` per point.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    grid: Vec<f64>,
    per_point: usize,
    constraints: Vec<Constraint>,
    x_max: Vec<f64>,
}

impl Problem {
    /// Check and build a problem.
    ///
    /// # Errors
    /// [`ToppError::Invalid`] naming the field and index: fewer than two grid points, a
    /// grid not strictly increasing or not finite, a constraint count not a multiple of
    /// the grid size, a non-finite coefficient, `lo > hi`, or a negative or NaN `x_max`.
    pub fn new(
        grid: Vec<f64>,
        constraints: Vec<Constraint>,
        x_max: Vec<f64>,
    ) -> Result<Self, ToppError> {
        let n = grid.len();
        if n < 2 {
            return Err(ToppError::invalid(
                "grid",
                format!("needs at least 2 points, got {n}"),
            ));
        }
        if let Some(i) = grid.iter().position(|v| !v.is_finite()) {
            return Err(ToppError::invalid(
                &format!("grid[{i}]"),
                "not a finite number",
            ));
        }
        if let Some(i) = (1..n).find(|&i| grid[i] <= grid[i - 1]) {
            return Err(ToppError::invalid(
                &format!("grid[{i}]"),
                format!(
                    "{} is not greater than grid[{}] = {}",
                    grid[i],
                    i - 1,
                    grid[i - 1]
                ),
            ));
        }
        if constraints.len() % n != 0 {
            return Err(ToppError::invalid(
                "constraints",
                format!(
                    "{} constraints is not a multiple of the {n} grid points",
                    constraints.len()
                ),
            ));
        }
        let per_point = constraints.len() / n;
        for (j, c) in constraints.iter().enumerate() {
            let name = || {
                format!(
                    "constraints[{j}] (point {}, k = {})",
                    j / per_point,
                    j % per_point
                )
            };
            if !(c.a.is_finite() && c.b.is_finite() && c.c.is_finite()) {
                return Err(ToppError::invalid(&name(), "a, b, c must be finite"));
            }
            if c.lo.is_nan() || c.hi.is_nan() || c.lo == f64::INFINITY || c.hi == f64::NEG_INFINITY
            {
                return Err(ToppError::invalid(
                    &name(),
                    format!("bounds [{}, {}] are not usable", c.lo, c.hi),
                ));
            }
            if c.lo > c.hi {
                return Err(ToppError::invalid(
                    &name(),
                    format!("lo = {} is above hi = {}", c.lo, c.hi),
                ));
            }
        }
        if x_max.len() != n {
            return Err(ToppError::invalid(
                "x_max",
                format!("has {} entries for {n} grid points", x_max.len()),
            ));
        }
        if let Some(i) = x_max.iter().position(|v| !(*v >= 0.0)) {
            return Err(ToppError::invalid(
                &format!("x_max[{i}]"),
                format!("must be non-negative, got {}", x_max[i]),
            ));
        }
        Ok(Problem {
            grid,
            per_point,
            constraints,
            x_max,
        })
    }

    /// The grid `s_0 … s_N`.
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    /// Constraints per grid point.
    pub fn per_point(&self) -> usize {
        self.per_point
    }

    /// The constraints of grid point `i`.
    pub fn constraints(&self, i: usize) -> &[Constraint] {
        &self.constraints[i * self.per_point..(i + 1) * self.per_point]
    }

    /// The bound on `ṡ²` at grid point `i`.
    pub fn x_max(&self, i: usize) -> f64 {
        self.x_max[i]
    }
}

/// The time-optimal timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The grid `s_0 … s_N`.
    pub s: Vec<f64>,
    /// `x_i = ṡ²` at every grid point (`N + 1` values).
    pub x: Vec<f64>,
    /// `u_i = s̈` on interval `[s_i, s_{i+1}]` (`N` values; `s̈` jumps at grid points).
    pub u: Vec<f64>,
    /// Time at every grid point, `t_0 = 0`.
    pub t: Vec<f64>,
    /// `t_N`, s.
    pub total_time: f64,
    /// The controllable sets `K_i = [lo, hi]` of `x_i` from the backward pass.
    pub controllable: Vec<[f64; 2]>,
}

/// Path state at one time: `(s, ṡ, s̈)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// `s`.
    pub s: f64,
    /// `ṡ`.
    pub sd: f64,
    /// `s̈` (the value of the interval the time falls in; the right one at a grid point).
    pub sdd: f64,
}

impl Solution {
    /// `(s, ṡ, s̈)` at time `t`, exact for the piecewise-constant `s̈` (times outside
    /// `[0, total_time]` are clamped).
    pub fn state_at(&self, t: f64) -> PathState {
        let n = self.u.len();
        let t = t.clamp(0.0, self.total_time);
        // Interval i with t_i ≤ t < t_{i+1} (the last one for t = total_time).
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n) - 1;
        let tau = t - self.t[i];
        let sd0 = self.x[i].sqrt();
        let u = self.u[i];
        let s = (self.s[i] + sd0 * tau + 0.5 * u * tau * tau).clamp(self.s[i], self.s[i + 1]);
        let sd = (sd0 + u * tau).max(0.0);
        PathState { s, sd, sdd: u }
    }
}

/// A timing of a path on a grid: the path state at any time and anywhere inside a grid
/// interval. [`Solution`] (piecewise-constant `s̈`) and [`jerk::JerkSolution`] (continuous
/// `s̈`) both are one, so a user samples and checks either the same way.
pub trait Timing {
    /// The grid `s_0 … s_N`.
    fn grid(&self) -> &[f64];
    /// Travel time, s.
    fn total_time(&self) -> f64;
    /// `(s, ṡ, s̈)` at time `t` (clamped to `[0, total_time]`).
    fn state_at(&self, t: f64) -> PathState;
    /// `(s, ṡ, s̈)` where the path is at `s`, inside grid interval `i`
    /// (`s_i ≤ s ≤ s_{i+1}`; `s̈` of that interval where it jumps at a grid point).
    fn state_in(&self, i: usize, s: f64) -> PathState;
}

impl Timing for Solution {
    fn grid(&self) -> &[f64] {
        &self.s
    }

    fn total_time(&self) -> f64 {
        self.total_time
    }

    fn state_at(&self, t: f64) -> PathState {
        Solution::state_at(self, t)
    }

    fn state_in(&self, i: usize, s: f64) -> PathState {
        let u = self.u[i];
        let x = (self.x[i] + 2.0 * u * (s - self.s[i])).max(0.0);
        PathState {
            s,
            sd: x.sqrt(),
            sdd: u,
        }
    }
}

/// Solve with fresh buffers; see [`Solver`] to reuse them.
///
/// # Errors
/// [`ToppError::Invalid`] for unusable end speeds; [`ToppError::Infeasible`] naming the
/// grid point and the constraint(s) when no timing exists.
pub fn solve(problem: &Problem, options: &Options) -> Result<Solution, ToppError> {
    Solver::default().solve(problem, options)
}

/// Scratch space reused across solves (the per-interval half-planes), so repeated solves
/// allocate only their [`Solution`].
#[derive(Debug, Clone, Default)]
pub struct Solver {
    stage: Stage,
}

impl Solver {
    /// The time-optimal timing of `problem`: backward controllable sets, then a forward
    /// greedy pass.
    ///
    /// # Errors
    /// See [`solve`].
    pub fn solve(&mut self, problem: &Problem, options: &Options) -> Result<Solution, ToppError> {
        for (name, v) in [
            ("start_speed", options.start_speed),
            ("end_speed", options.end_speed),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ToppError::invalid(
                    name,
                    format!("must be non-negative and finite, got {v}"),
                ));
            }
        }
        let grid = &problem.grid;
        let n = grid.len() - 1;
        let x_start = options.start_speed.powi(2);
        let x_end = options.end_speed.powi(2);
        let infeasible = |index: usize, reason: Conflict| ToppError::Infeasible {
            index,
            s: grid[index],
            reason,
        };
        // K_N: the end speed, if the last point admits it with some s̈.
        let st = &mut self.stage;
        st.reset_hint();
        st.build(problem, n, StageKind::Last, options.discretisation);
        st.restrict_x(x_end, x_end, Source::EndSpeed);
        let x_n = st.min_x().map_err(|c| infeasible(n, c))?;
        let mut k = vec![[0.0; 2]; n + 1];
        k[n] = [x_n, x_n];
        for i in (0..n).rev() {
            st.build(
                problem,
                i,
                StageKind::Interval { next: k[i + 1] },
                options.discretisation,
            );
            let lo = st.min_x().map_err(|c| infeasible(i, c))?;
            let hi = st.max_x(lo).map_err(|c| infeasible(i, c))?;
            k[i] = [lo, hi];
        }
        // A relative tolerance of 1e-9 on the start: K_0's ends carry the rounding of N
        // backward steps, and a start speed exactly at its edge must be accepted.
        let tol0 = 1e-9 * k[0][1].max(1.0);
        if x_start < k[0][0] - tol0 || x_start > k[0][1] + tol0 {
            return Err(infeasible(
                0,
                Conflict::StartSpeed {
                    x: x_start,
                    reachable: k[0],
                },
            ));
        }
        let mut x = vec![0.0; n + 1];
        let mut u = vec![0.0; n];
        let mut t = vec![0.0; n + 1];
        x[0] = x_start.clamp(k[0][0], k[0][1]);
        for i in 0..n {
            let ui = Stage::max_u(problem, i, x[i], k[i + 1], options.discretisation);
            if !ui.is_finite() {
                return Err(infeasible(i, Conflict::Unbounded));
            }
            let d = grid[i + 1] - grid[i];
            let xn = (x[i] + 2.0 * d * ui)
                .clamp(k[i + 1][0], k[i + 1][1])
                .max(0.0);
            // Keep u consistent with the clamped x (the clamp only removes rounding).
            u[i] = (xn - x[i]) / (2.0 * d);
            x[i + 1] = xn;
            let v = x[i].sqrt() + xn.sqrt();
            if !(v > 0.0) {
                return Err(infeasible(i, Conflict::Standstill));
            }
            t[i + 1] = t[i] + 2.0 * d / v;
        }
        Ok(Solution {
            s: grid.clone(),
            total_time: t[n],
            x,
            u,
            t,
            controllable: k,
        })
    }
}
