//! Fast kinematics along the straight constant-orientation path, the exact cubic
//! sign-change test, and sign-change detection on a grid of samples over `[0, 1]`.
//!
//! `jacobian_at` reproduces `dynamics::Robot::kinematics` for poses with zero
//! orientation operation for operation (`R_B = I` exactly, so `R_B b_i = b_i` and
//! `R_Bᵀ u_i = u_i` bit for bit), without validating a whole `Robot` per candidate: the
//! determinants and condition numbers it yields are the crate's, which the command
//! cross-checks on the final candidates.

use dynamics::nalgebra::{Matrix6, Vector3};

use super::space::Points;

/// A straight path `p(s) = (1 − s) p_0 + s p_f` at zero orientation, `s ∈ [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StraightPath {
    /// Start position `p_0`, m.
    pub(crate) start: [f64; 3],
    /// End position `p_f`, m.
    pub(crate) end: [f64; 3],
}

impl StraightPath {
    /// Position at `s`, computed as `p_0 (1 − s) + p_f s` componentwise (the same
    /// arithmetic as `x0 * (1.0 - s) + xf * s` on a `Vector6`).
    pub(crate) fn position(&self, s: f64) -> [f64; 3] {
        std::array::from_fn(|c| self.start[c] * (1.0 - s) + self.end[c] * s)
    }
}

/// Leg vectors `p + b_i − a_i` at position `p` and zero orientation.
pub(crate) fn leg_vectors(base: &Points, platform: &Points, p: [f64; 3]) -> [Vector3<f64>; 6] {
    let p = Vector3::from(p);
    std::array::from_fn(|i| p + Vector3::from(platform[i]) - Vector3::from(base[i]))
}

/// `Jacob` at position `p`, zero orientation: row i = `[u_iᵀ, (b_i × u_i)ᵀ]`. `None` where
/// the crate's kinematics fails: a leg of zero length, or one within 1e-9 (horizontal
/// part of its unit vector) of vertical, the universal joint's lock.
pub(crate) fn jacobian_at(base: &Points, platform: &Points, p: [f64; 3]) -> Option<Matrix6<f64>> {
    let vectors = leg_vectors(base, platform, p);
    let mut j = Matrix6::zeros();
    for (i, v) in vectors.iter().enumerate() {
        let length = v.norm();
        if !(length.is_finite() && length > 0.0) {
            return None;
        }
        let unit = v / length;
        if unit.x.hypot(unit.y) < 1e-9 {
            return None;
        }
        let moment = Vector3::from(platform[i]).cross(&unit);
        for c in 0..3 {
            j[(i, c)] = unit[c];
            j[(i, c + 3)] = moment[c];
        }
    }
    Some(j)
}

/// `det(Jacob)` at position `p` (zero orientation); NaN where the kinematics fails.
#[cfg(test)]
pub(crate) fn det_at(base: &Points, platform: &Points, p: [f64; 3]) -> f64 {
    jacobian_at(base, platform, p).map_or(f64::NAN, |j| j.determinant())
}

/// Samples `f(s_k)` on the grid `s_k = k / n`, `k = 0..=n`.
pub(crate) fn sample(f: impl FnMut(f64) -> f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| k as f64 / n as f64).map(f).collect()
}

/// Sign changes among grid samples: index pairs `(j, k)` of consecutive non-zero samples
/// (exact zeros skipped: touching zero is not a crossing) with opposite signs. Empty if
/// any sample is NaN or an end sample is zero or not finite, so a non-empty answer means
/// "changes sign strictly inside (0, 1)".
pub(crate) fn sign_changes(values: &[f64]) -> Vec<(usize, usize)> {
    let ends_ok = |v: Option<&f64>| v.is_some_and(|v| v.is_finite() && *v != 0.0);
    if !(ends_ok(values.first()) && ends_ok(values.last())) || values.iter().any(|v| v.is_nan()) {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut last: Option<(usize, f64)> = None;
    for (k, &v) in values.iter().enumerate() {
        if v == 0.0 {
            continue;
        }
        if let Some((j, vl)) = last
            && (vl > 0.0) != (v > 0.0)
        {
            out.push((j, k));
        }
        last = Some((k, v));
    }
    out
}

/// A zero of `f` in `[lo, hi]`, where `f(lo)` and `f(hi)` have opposite signs, by
/// bisection down to an interval of 1e-13 (or an exact zero).
pub(crate) fn bisect(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let lo_positive = f(lo) > 0.0;
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        let v = f(mid);
        if v == 0.0 {
            return mid;
        }
        if (v > 0.0) == lo_positive {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Row-scaled determinant `det(Jacob) Π l_i` (rows `[v_i, b_i × v_i]`, `v_i` the leg
/// vector): same sign as `det(Jacob)`. Along a straight translation `p(s) = p_0 + s d`
/// row i is `r_i + s w_i` with `w_i = [d; b_i × d]`; all `w_i` lie in the span of
/// `[d; 0]` and `[0; m]`, `m ⊥ d` (three dimensions), so every term of the
/// multilinear expansion with four or more `w` rows vanishes: the determinant is a cubic.
pub(crate) fn scaled_det_at(base: &Points, platform: &Points, p: [f64; 3]) -> f64 {
    let vectors = leg_vectors(base, platform, p);
    let mut j = Matrix6::zeros();
    for (i, v) in vectors.iter().enumerate() {
        let m = Vector3::from(platform[i]).cross(v);
        for c in 0..3 {
            j[(i, c)] = v[c];
            j[(i, c + 3)] = m[c];
        }
    }
    j.determinant()
}

/// Whether `det(Jacob)` changes sign inside (0, 1) along `path` and changes back before
/// the end (same sign at both ends, see [`cubic_sign_change`]), decided exactly (up to
/// rounding) from four determinants: `P(s) = det(Jacob) Π l_i` has the sign of
/// `det(Jacob)` (all `l_i > 0`) and is a cubic in `s` (see `scaled_det_at`), so it is
/// known from `P(0), P(1/3), P(2/3), P(1)`.
pub(crate) fn cubic_crosses(base: &Points, platform: &Points, path: &StraightPath) -> bool {
    let y: [f64; 4] =
        std::array::from_fn(|k| scaled_det_at(base, platform, path.position(k as f64 / 3.0)));
    cubic_sign_change(y)
}

/// A crossing and a return inside (0, 1) for the cubic through `(k/3, y_k)`, `k = 0..=3`:
/// the end values must be finite, non-zero and of the **same** sign, and the cubic must
/// take the other sign at an interior critical point (touching zero is not a sign
/// change). A cubic with equal end signs that changes sign inside has exactly two roots
/// there.
///
/// Ends of opposite sign are rejected on purpose: then every continuous path between the
/// end poses crosses `det(Jacob) = 0`, so the chapter's singularity-free optimum
/// (Figs. 4 and 6) could not exist.
pub(crate) fn cubic_sign_change(y: [f64; 4]) -> bool {
    let (y0, y3) = (y[0], y[3]);
    if !(y0.is_finite() && y3.is_finite() && y0 != 0.0 && y3 != 0.0) {
        return false;
    }
    if (y0 > 0.0) != (y3 > 0.0) {
        return false;
    }
    // Newton form in t = 3s: P = y0 + d1 t + d2 t(t-1)/2 + d3 t(t-1)(t-2)/6.
    let d1 = y[1] - y[0];
    let d2 = y[2] - 2.0 * y[1] + y[0];
    let d3 = y[3] - 3.0 * y[2] + 3.0 * y[1] - y[0];
    // Power form in t: c0 + c1 t + c2 t² + c3 t³.
    let c3 = d3 / 6.0;
    let c2 = d2 / 2.0 - d3 / 2.0;
    let c1 = d1 - d2 / 2.0 + d3 / 3.0;
    let p = |t: f64| y0 + t * (c1 + t * (c2 + t * c3));
    // Critical points: 3 c3 t² + 2 c2 t + c1 = 0.
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let mut crit = [f64::NAN; 2];
    if qa == 0.0 {
        if qb != 0.0 {
            crit[0] = -qc / qb;
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let q = -0.5 * (qb + qb.signum() * sq);
            crit[0] = q / qa;
            if q != 0.0 {
                crit[1] = qc / q;
            }
        }
    }
    crit.iter().any(|&t| {
        t > 0.0 && t < 3.0 && {
            let v = p(t);
            v != 0.0 && (v > 0.0) != (y0 > 0.0)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brackets `(s_j, s_k)` of the sign changes of `f` on a grid of `n` intervals.
    fn brackets(f: impl Fn(f64) -> f64, n: usize) -> Vec<(f64, f64)> {
        sign_changes(&sample(&f, n))
            .into_iter()
            .map(|(j, k)| (j as f64 / n as f64, k as f64 / n as f64))
            .collect()
    }

    #[test]
    fn single_crossing_is_found_and_located() {
        let f = |s: f64| s - 0.37;
        let found = brackets(f, 64);
        assert_eq!(found.len(), 1);
        let (lo, hi) = found[0];
        assert!(lo < 0.37 && 0.37 < hi && hi - lo <= 1.0 / 64.0 + 1e-15);
        assert!((bisect(f, lo, hi) - 0.37).abs() < 1e-12);
    }

    #[test]
    fn two_crossings_with_equal_end_signs_are_found() {
        let f = |s: f64| (s - 0.3) * (s - 0.61);
        assert!(f(0.0) > 0.0 && f(1.0) > 0.0);
        let roots: Vec<f64> = brackets(f, 64)
            .into_iter()
            .map(|(lo, hi)| bisect(f, lo, hi))
            .collect();
        assert_eq!(roots.len(), 2);
        assert!((roots[0] - 0.3).abs() < 1e-12 && (roots[1] - 0.61).abs() < 1e-12);
    }

    #[test]
    fn no_crossing_touching_zero_or_zero_at_an_end_is_not_inside() {
        assert!(brackets(|s| 1.0 + s, 64).is_empty());
        // Touches zero exactly at the grid point 0.5 without changing sign.
        assert!(brackets(|s| (s - 0.5) * (s - 0.5), 64).is_empty());
        // A zero sample between samples of opposite sign is skipped, not lost.
        assert_eq!(sign_changes(&[1.0, 0.0, -1.0]), vec![(0, 2)]);
        // Zero at an end: the crossing is not strictly inside.
        assert!(brackets(|s| s, 64).is_empty());
        assert!(brackets(|s| s - 1.0, 64).is_empty());
        // A pair of roots inside one grid interval is below the grid's resolution.
        assert!(brackets(|s| (s - 0.501) * (s - 0.502), 64).is_empty());
        // A failed evaluation anywhere.
        assert!(brackets(|s| if s == 0.5 { f64::NAN } else { 0.3 - s }, 64).is_empty());
    }

    #[test]
    fn cubic_sign_change_cases() {
        let at = |c: [f64; 4]| -> [f64; 4] {
            std::array::from_fn(|k| {
                let s = k as f64 / 3.0;
                c[0] + s * (c[1] + s * (c[2] + s * c[3]))
            })
        };
        // P = s - 0.4: ends of opposite sign, no singularity-free path exists.
        assert!(!cubic_sign_change(at([-0.4, 1.0, 0.0, 0.0])));
        // P = (s - 0.2)(s - 0.7) = 0.14 - 0.9 s + s^2: two roots, equal end signs.
        assert!(cubic_sign_change(at([0.14, -0.9, 1.0, 0.0])));
        // P = (s - 0.2)(s - 0.7)(s - 0.9): three roots.
        let three = at([-0.126, 0.95, -1.8, 1.0]);
        assert!(three[0] < 0.0 && three[3] > 0.0 && !cubic_sign_change(three));
        // Two roots, one outside: (s - 0.5)(s - 1.5) has P(0) > 0 > P(1).
        assert!(!cubic_sign_change(at([0.75, -2.0, 1.0, 0.0])));
        // Same, mirrored: P(0) < 0 < P(1) is rejected whatever the sign.
        assert!(!cubic_sign_change(at([-0.75, 2.0, -1.0, 0.0])));
        // Roots both outside (0, 1): (s + 0.5)(s - 1.5).
        assert!(!cubic_sign_change(at([-0.75, -1.0, 1.0, 0.0])));
        // Positive everywhere, and a cubic with its dip above zero.
        assert!(!cubic_sign_change(at([1.0, 0.5, 0.0, 0.0])));
        assert!(!cubic_sign_change(at([0.3, -1.0, 1.0, 0.0])));
        // Root at an end.
        assert!(!cubic_sign_change(at([0.0, 1.0, 0.0, 0.0])));
        assert!(!cubic_sign_change([f64::NAN, 1.0, 1.0, 1.0]));
    }

    #[test]
    fn cubic_test_agrees_with_a_fine_grid_on_real_geometry() {
        let (a, b) = (
            [
                [0.6, -0.2, 0.0],
                [-0.1, 0.5, 0.1],
                [0.3, 0.3, 0.0],
                [-0.3, -0.4, 0.0],
                [0.2, 0.3, 0.05],
                [-0.5, 0.2, 0.0],
            ],
            [
                [0.3, 0.0, 0.1],
                [-0.3, 0.2, 0.0],
                [0.0, -0.3, 0.0],
                [0.2, 0.1, 0.1],
                [-0.15, -0.2, 0.05],
                [0.15, -0.15, 0.05],
            ],
        );
        let space = super::super::space::SignSpace::new(&a, &b);
        let path = StraightPath {
            start: [1.6, 0.2, 0.6],
            end: [0.8, 0.1, 0.4],
        };
        let mut crossing = 0;
        for code in (0..space.count() as u32).step_by(4099).take(300) {
            let (pa, pb) = space.apply(code);
            let cubic = cubic_crosses(&pa, &pb, &path);
            let dets = sample(|s| det_at(&pa, &pb, path.position(s)), 256);
            let changes = sign_changes(&dets).len();
            // Crossing and returning: an even, non-zero number of sign changes.
            let grid = changes > 0 && changes.is_multiple_of(2);
            assert_eq!(cubic, grid, "code {code}");
            crossing += usize::from(cubic);
        }
        assert!(crossing > 0);
    }

    #[test]
    fn fast_jacobian_matches_the_crate_bit_for_bit() {
        let robot = dynamics::Robot::from_file(
            crate::paths::workspace_root().join("data/robots/chapter-as-printed.json"),
        )
        .unwrap();
        let spec = robot.spec();
        let base: Points = spec.base_points.clone().try_into().unwrap();
        let platform: Points = spec.platform_points.clone().try_into().unwrap();
        let path = StraightPath {
            start: [1.6, 0.2, 0.6],
            end: [0.8, 0.1, 0.4],
        };
        let x0 = dynamics::nalgebra::Vector6::new(1.6, 0.2, 0.6, 0.0, 0.0, 0.0);
        let xf = dynamics::nalgebra::Vector6::new(0.8, 0.1, 0.4, 0.0, 0.0, 0.0);
        for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let kin = robot.kinematics(&(x0 * (1.0 - s) + xf * s)).unwrap();
            let p = path.position(s);
            assert_eq!(jacobian_at(&base, &platform, p).unwrap(), kin.jacobian);
            assert_eq!(det_at(&base, &platform, p), kin.det());
        }
    }

    #[test]
    fn det_along_a_straight_translation_is_a_cubic() {
        // Rows r_i(s) = r_i + s w_i with w_i = [d; b_i × d] spanning at most three
        // dimensions, so the row-scaled determinant det(Jacob) Π l_i is a cubic in s:
        // its fourth differences vanish. This is what makes a grid scan reliable.
        let base: Points = [
            [0.6, -0.2, 0.0],
            [-0.1, 0.5, 0.1],
            [0.3, 0.3, 0.0],
            [-0.3, -0.4, 0.0],
            [0.2, 0.3, 0.05],
            [-0.5, 0.2, 0.0],
        ];
        let platform: Points = [
            [0.3, 0.0, 0.1],
            [-0.3, 0.2, 0.0],
            [0.0, -0.3, 0.0],
            [0.2, 0.1, 0.1],
            [-0.15, -0.2, 0.05],
            [0.15, -0.15, 0.05],
        ];
        let path = StraightPath {
            start: [1.6, 0.2, 0.6],
            end: [0.8, 0.1, 0.4],
        };
        let scaled = |s: f64| {
            let p = path.position(s);
            let l: f64 = leg_vectors(&base, &platform, p)
                .iter()
                .map(|v| v.norm())
                .product();
            det_at(&base, &platform, p) * l
        };
        let h = 0.2;
        let v: Vec<f64> = (0..5).map(|k| scaled(k as f64 * h)).collect();
        let fourth = v[0] - 4.0 * v[1] + 6.0 * v[2] - 4.0 * v[3] + v[4];
        let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let third = -v[0] + 3.0 * v[1] - 3.0 * v[2] + v[3];
        assert!(fourth.abs() < 1e-12 * scale, "{fourth:e} vs {scale:e}");
        assert!(third.abs() > 1e-6 * scale, "not even cubic: {third:e}");
    }
}
