//! The search box and what happens at its walls.

use serde::{Deserialize, Serialize};

use crate::error::PsoError;

/// A validated axis-aligned search box: `lower[j] < upper[j]`, all finite,
/// at least one dimension.
///
/// Deserialising goes through the same validation as [`Bounds::new`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BoundsRepr", into = "BoundsRepr")]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// Serialised form of [`Bounds`], validated on conversion.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundsRepr {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl TryFrom<BoundsRepr> for Bounds {
    type Error = PsoError;
    fn try_from(r: BoundsRepr) -> Result<Self, PsoError> {
        Bounds::new(r.lower, r.upper)
    }
}

impl From<Bounds> for BoundsRepr {
    fn from(b: Bounds) -> Self {
        BoundsRepr {
            lower: b.lower,
            upper: b.upper,
        }
    }
}

impl Bounds {
    /// Builds a box from per-dimension lower and upper limits.
    ///
    /// # Errors
    /// [`PsoError::InvalidBounds`] if the lengths differ, the box has no
    /// dimension, a limit is not finite, or `lower[j] >= upper[j]`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, PsoError> {
        if lower.len() != upper.len() {
            return Err(PsoError::InvalidBounds {
                dimension: None,
                problem: format!(
                    "lower has {} entries but upper has {}",
                    lower.len(),
                    upper.len()
                ),
            });
        }
        if lower.is_empty() {
            return Err(PsoError::InvalidBounds {
                dimension: None,
                problem: "the box has no dimension".into(),
            });
        }
        for (j, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
            if !l.is_finite() || !u.is_finite() {
                return Err(PsoError::InvalidBounds {
                    dimension: Some(j),
                    problem: format!("limits must be finite, got [{l}, {u}]"),
                });
            }
            // Also rejects a width that overflows to +inf.
            if l >= u || !(u - l).is_finite() {
                return Err(PsoError::InvalidBounds {
                    dimension: Some(j),
                    problem: format!("need lower < upper with a finite width, got [{l}, {u}]"),
                });
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// The same interval `[lower, upper]` in each of `dim` dimensions.
    ///
    /// # Errors
    /// As [`Bounds::new`].
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Result<Self, PsoError> {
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

    /// The largest difference of `a` and `b` in one coordinate, as a fraction of that
    /// coordinate's width, over the leading coordinates the shorter slice covers (so a
    /// caller can measure a prefix of the coordinates).
    pub fn normalised_distance(&self, a: &[f64], b: &[f64]) -> f64 {
        normalised_distance(a, b, &self.lower, &self.upper)
    }
}

/// [`Bounds::normalised_distance`] over raw limit slices.
pub(crate) fn normalised_distance(a: &[f64], b: &[f64], lower: &[f64], upper: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(lower.iter().zip(upper))
        .map(|((x, y), (lo, hi))| (x - y).abs() / (hi - lo))
        .fold(0.0, f64::max)
}

/// What happens to a particle whose position update leaves the box.
///
/// Positions are never wrapped around (periodic handling would teleport a
/// particle across the box, which is meaningless for trajectory parameters).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundHandling {
    /// Put the coordinate on the violated wall and set that velocity
    /// component to zero (the particle stops at the wall and is pulled back
    /// by the attraction terms of later iterations).
    #[default]
    Clamp,
    /// Mirror the coordinate at the wall (repeatedly, if the step is longer
    /// than the box is wide) and negate that velocity component whenever the
    /// number of mirrorings is odd.
    Reflect,
}

impl BoundHandling {
    /// Confines coordinate `x` with velocity component `v` to `[l, u]`;
    /// returns the new coordinate and velocity component.
    #[inline]
    pub(crate) fn confine(self, x: f64, v: f64, l: f64, u: f64) -> (f64, f64) {
        if x >= l && x <= u {
            return (x, v);
        }
        if !x.is_finite() {
            // Only reachable with an unclamped, diverging velocity: park the
            // coordinate on the wall it was heading for.
            let xn = if x == f64::INFINITY { u } else { l };
            return (xn, 0.0);
        }
        match self {
            BoundHandling::Clamp => (x.clamp(l, u), 0.0),
            BoundHandling::Reflect => {
                // Common case first: overshoot by less than the box width,
                // one mirroring, no `rem_euclid` (a slow fmod).
                let once = if x > u { 2.0 * u - x } else { 2.0 * l - x };
                if once >= l && once <= u {
                    return (once, -v);
                }
                let w = u - l;
                let t = (x - l).rem_euclid(2.0 * w);
                let (xn, vn) = if t <= w {
                    (l + t, v)
                } else {
                    (l + (2.0 * w - t), -v)
                };
                // Guard against rounding at the walls.
                (xn.clamp(l, u), vn)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_the_largest_normalised_difference_over_the_given_coordinates() {
        let b = Bounds::new(vec![0.0, 0.0, 0.0], vec![10.0, 1.0, 4.0]).unwrap();
        let (x, y) = ([1.0, 0.5, 3.0], [2.0, 0.7, 1.0]);
        // 0.1 in the first coordinate, 0.2 in the second, 0.5 in the third.
        assert!((b.normalised_distance(&x, &y) - 0.5).abs() < 1e-15);
        // A prefix leaves the third out.
        assert!((b.normalised_distance(&x[..2], &y[..2]) - 0.2).abs() < 1e-15);
        assert_eq!(b.normalised_distance(&x, &x), 0.0);
    }

    #[test]
    fn reflect_folds_long_steps() {
        let h = BoundHandling::Reflect;
        // 0.5 beyond the upper wall of [0, 1]: mirrored to 0.5, velocity reversed.
        assert_eq!(h.confine(1.5, 2.0, 0.0, 1.0), (0.5, -2.0));
        // 2.25 = two reflections (at 1 and at 0): lands at 0.25, velocity kept.
        assert_eq!(h.confine(2.25, 3.0, 0.0, 1.0), (0.25, 3.0));
        // below the lower wall
        assert_eq!(h.confine(-0.25, -1.0, 0.0, 1.0), (0.25, 1.0));
        assert_eq!(h.confine(0.5, 1.0, 0.0, 1.0), (0.5, 1.0));
        // On the wall counts as inside; non-finite coordinates are parked.
        assert_eq!(h.confine(1.0, 2.0, 0.0, 1.0), (1.0, 2.0));
        assert_eq!(h.confine(f64::INFINITY, 1.0, 0.0, 1.0), (1.0, 0.0));
        assert_eq!(h.confine(f64::NAN, 1.0, 0.0, 1.0), (0.0, 0.0));
    }

    #[test]
    fn clamp_stops_at_wall() {
        let h = BoundHandling::Clamp;
        assert_eq!(h.confine(1.5, 2.0, 0.0, 1.0), (1.0, 0.0));
        assert_eq!(h.confine(-7.0, -9.0, 0.0, 1.0), (0.0, 0.0));
        assert_eq!(
            h.confine(f64::INFINITY, f64::INFINITY, 0.0, 1.0),
            (1.0, 0.0)
        );
        assert_eq!(h.confine(f64::NAN, f64::NAN, 0.0, 1.0), (0.0, 0.0));
        assert_eq!(
            BoundHandling::Reflect.confine(f64::NEG_INFINITY, -1.0, 0.0, 1.0),
            (0.0, 0.0)
        );
    }
}
