//! The problem: constraints on a grid, the boundary speeds and the discretisation, checked
//! once by [`Problem::new`].

use crate::error::ToppError;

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
