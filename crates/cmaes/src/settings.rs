//! Settings of the strategy and the search box.

use serde::{Deserialize, Serialize};

use crate::error::CmaesError;

/// Settings of a run. Every step size and tolerance is **relative to the box width**:
/// the strategy works in the unit cube `y = (x − lower) / (upper − lower)`.
///
/// Deserialises with defaults for missing keys and rejects unknown ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Budget of objective evaluations, including the one of the start point. A run never
    /// exceeds it (it stops before a generation that would).
    pub evaluations: u64,
    /// Initial step size `σ₀` as a fraction of each coordinate's box width, in `(0, 1]`.
    /// Small (a few per cent) for a local polish of a good start.
    pub sigma: f64,
    /// Population size `λ` (≥ 2); `None` = the standard `4 + ⌊3 ln d⌋`.
    pub population: Option<usize>,
    /// Stop when `σ · max_i √C_ii` (box-relative) falls below this.
    pub tol_x: f64,
    /// Stop when the best and worst cost of the last `10 + ⌈30 d / λ⌉` generations differ
    /// by less than `tol_fun · max(|best|, 1e-300)` (relative).
    pub tol_fun: f64,
    /// Seed of the ChaCha8 generator.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            evaluations: 3000,
            sigma: 0.05,
            population: None,
            tol_x: 1e-10,
            tol_fun: 1e-12,
            seed: 0,
        }
    }
}

impl Settings {
    /// Population size for dimension `dim`.
    pub fn population_for(&self, dim: usize) -> usize {
        self.population
            .unwrap_or(4 + (3.0 * (dim.max(1) as f64).ln()).floor() as usize)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CmaesError::InvalidSetting`] naming the field.
    pub fn validate(&self) -> Result<(), CmaesError> {
        let bad = |setting: &'static str, problem: String| {
            Err(CmaesError::InvalidSetting { setting, problem })
        };
        if self.evaluations == 0 {
            return bad("evaluations", "must be at least 1".into());
        }
        if !(self.sigma > 0.0 && self.sigma <= 1.0) {
            return bad(
                "sigma",
                format!(
                    "must be in (0, 1] (a fraction of the box width), got {}",
                    self.sigma
                ),
            );
        }
        if let Some(p) = self.population {
            if p < 2 {
                return bad("population", format!("must be at least 2, got {p}"));
            }
        }
        if !(self.tol_x >= 0.0 && self.tol_x.is_finite()) {
            return bad(
                "tol_x",
                format!("must be non-negative and finite, got {}", self.tol_x),
            );
        }
        if !(self.tol_fun >= 0.0 && self.tol_fun.is_finite()) {
            return bad(
                "tol_fun",
                format!("must be non-negative and finite, got {}", self.tol_fun),
            );
        }
        Ok(())
    }
}

/// A validated axis-aligned box: `lower[j] < upper[j]`, all finite, at least one
/// dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Bounds {
    /// Builds a box from per-dimension limits.
    ///
    /// # Errors
    /// [`CmaesError::InvalidBounds`] if the lengths differ, the box has no dimension, a
    /// limit is not finite or `lower[j] >= upper[j]`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, CmaesError> {
        let bad =
            |dimension, problem: String| Err(CmaesError::InvalidBounds { dimension, problem });
        if lower.len() != upper.len() {
            return bad(
                None,
                format!("lower has {} entries, upper {}", lower.len(), upper.len()),
            );
        }
        if lower.is_empty() {
            return bad(None, "the box has no dimension".into());
        }
        for (j, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l < u && (u - l).is_finite()) {
                return bad(
                    Some(j),
                    format!("need finite lower < upper with a finite width, got [{l}, {u}]"),
                );
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// The same interval in each of `dim` dimensions.
    ///
    /// # Errors
    /// As [`Bounds::new`].
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Result<Self, CmaesError> {
        Bounds::new(vec![lower; dim], vec![upper; dim])
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower limits.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper limits.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether `x` has the right length and lies in the closed box.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(&v, (&l, &u))| l <= v && v <= u)
    }

    /// Box coordinates → unit cube.
    pub(crate) fn box_to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| (v - l) / (u - l))
            .collect()
    }

    /// Unit cube → box coordinates, clamped onto the box against rounding.
    pub(crate) fn unit_to_box(&self, y: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            let (l, u) = (self.lower[j], self.upper[j]);
            *o = (l + y[j] * (u - l)).clamp(l, u);
        }
    }
}
