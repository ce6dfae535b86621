use nalgebra::{Matrix3, Vector3};

/// Below this `|cos θ|` the Euler-rate map `C_L` is treated as singular (gimbal lock).
///
/// At `|cos θ| = 1e-9` the inverse has entries of order `1e9`, beyond which rates
/// computed from it carry no useful digits.
pub const EULER_SINGULARITY_TOL: f64 = 1e-9;

/// Errors from geometric maps that are not defined everywhere.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// `C_L` is singular at `θ = ±π/2`: body angular velocity has no unique Euler rates.
    #[error(
        "Euler angles are at gimbal lock: theta = {theta} rad (|cos theta| = {cos_theta:e} < {EULER_SINGULARITY_TOL:e})"
    )]
    EulerSingular {
        /// The pitch angle θ in radians.
        theta: f64,
        /// `cos θ`.
        cos_theta: f64,
    },
    /// A direction vector had zero length or non-finite components.
    #[error("direction vector {direction:?} has no usable direction")]
    DegenerateDirection {
        /// The offending vector.
        direction: [f64; 3],
    },
    /// A leg points along the first universal-joint axis (N-frame z), where the joint's
    /// two angles are not unique.
    #[error("leg direction {direction:?} is along the universal joint's first axis (N-frame z)")]
    UniversalJointLock {
        /// The unit leg direction.
        direction: [f64; 3],
    },
}

/// ZYX Euler rotation of Eq. 34: `R = Rz(ψ) Ry(θ) Rx(φ)`, mapping body-frame vectors to
/// the N frame.
#[inline]
pub fn rotation_zyx(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    let (sps, cps) = psi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    Matrix3::new(
        cps * cth,
        cps * sth * sph - sps * cph,
        cps * sth * cph + sps * sph,
        sps * cth,
        sps * sth * sph + cps * cph,
        sps * sth * cph - cps * sph,
        -sth,
        cth * sph,
        cth * cph,
    )
}

/// `C_L` of Eq. 35: body-frame angular velocity `ω_L = C_L [ψ̇ θ̇ φ̇]ᵀ` for the ZYX
/// convention. Depends on θ and φ only; `det C_L = −cos θ`.
#[inline]
pub fn c_l(theta: f64, phi: f64) -> Matrix3<f64> {
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    Matrix3::new(-sth, 0.0, 1.0, cth * sph, cph, 0.0, cth * cph, -sph, 0.0)
}

/// Time derivative of `C_L` along a motion with pitch and roll rates `θ̇`, `φ̇`.
#[inline]
pub fn c_l_dot(theta: f64, phi: f64, theta_dot: f64, phi_dot: f64) -> Matrix3<f64> {
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    Matrix3::new(
        -cth * theta_dot,
        0.0,
        0.0,
        -sth * sph * theta_dot + cth * cph * phi_dot,
        -sph * phi_dot,
        0.0,
        -sth * cph * theta_dot - cth * sph * phi_dot,
        -cph * phi_dot,
        0.0,
    )
}

/// Inverse of `C_L`: Euler-angle rates from body angular velocity.
///
/// # Errors
/// [`GeometryError::EulerSingular`] when `|cos θ| < EULER_SINGULARITY_TOL` (θ = ±π/2),
/// where no finite inverse exists; never returns inf or NaN for finite input.
pub fn c_l_inverse(theta: f64, phi: f64) -> Result<Matrix3<f64>, GeometryError> {
    let (sth, cth) = theta.sin_cos();
    if cth.abs() < EULER_SINGULARITY_TOL || !cth.is_finite() {
        return Err(GeometryError::EulerSingular {
            theta,
            cos_theta: cth,
        });
    }
    let (sph, cph) = phi.sin_cos();
    let t = sth / cth;
    Ok(Matrix3::new(
        0.0,
        sph / cth,
        cph / cth,
        0.0,
        cph,
        -sph,
        1.0,
        sph * t,
        cph * t,
    ))
}

/// Skew-symmetric matrix `ṽ` with `ṽ w = v × w` (Eq. 4).
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Inverse of [`skew`]: the vector of the skew-symmetric part of `m`.
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// Frame of a leg hung from a universal joint whose first axis is the N-frame z axis and
/// whose second axis is the rotated y axis: `R_i = Rz(α) Ry(β)`, with the frame's x axis
/// along the unit leg direction `u = R_i [1 0 0]ᵀ`.
///
/// Returns `(R_i, α, β)`. This fixes the roll of the leg frame about its own axis, which
/// the chapter leaves open.
///
/// # Errors
/// [`GeometryError::DegenerateDirection`] for a zero or non-finite vector, and
/// [`GeometryError::UniversalJointLock`] when the leg is within 1e-9 rad of vertical.
pub fn universal_joint_frame(
    direction: &Vector3<f64>,
) -> Result<(Matrix3<f64>, f64, f64), GeometryError> {
    let r = universal_joint_frame_matrix(direction)?;
    // r = [[cα cβ, −sα, cα sβ], [sα cβ, cα, sα sβ], [−sβ, 0, cβ]]
    let alpha = (-r[(0, 1)]).atan2(r[(1, 1)]);
    let beta = (-r[(2, 0)]).atan2(r[(2, 2)]);
    Ok((r, alpha, beta))
}

/// [`universal_joint_frame`] without the angles, and without trigonometry:
/// with `h = √(u_x² + u_y²)`, `cos α = u_x/h`, `sin α = u_y/h`, `cos β = h`, `sin β = −u_z`.
///
/// # Errors
/// As [`universal_joint_frame`].
#[inline]
pub fn universal_joint_frame_matrix(
    direction: &Vector3<f64>,
) -> Result<Matrix3<f64>, GeometryError> {
    let n = direction.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(GeometryError::DegenerateDirection {
            direction: [direction.x, direction.y, direction.z],
        });
    }
    let u = direction / n;
    // `u` is a unit vector, so the plain square root cannot overflow (and is several
    // times cheaper than `hypot`).
    let horiz = (u.x * u.x + u.y * u.y).sqrt();
    if !(horiz >= 1e-9) {
        return Err(GeometryError::UniversalJointLock {
            direction: [u.x, u.y, u.z],
        });
    }
    Ok(leg_frame_from_unit(&u, horiz))
}

/// `Rz(α) Ry(β)` from the unit leg direction and its horizontal length.
#[inline]
fn leg_frame_from_unit(u: &Vector3<f64>, horiz: f64) -> Matrix3<f64> {
    let (ca, sa) = (u.x / horiz, u.y / horiz);
    let (cb, sb) = (horiz, -u.z);
    Matrix3::new(ca * cb, -sa, ca * sb, sa * cb, ca, sa * sb, -sb, 0.0, cb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn rotation_is_proper_orthonormal(psi in -4.0..4.0f64, th in -4.0..4.0f64, ph in -4.0..4.0f64) {
            let r = rotation_zyx(psi, th, ph);
            // Entries are products of three sines/cosines: error is a few ulps.
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
            // Eq. 34 must equal the product of elementary rotations.
            prop_assert!((r - rz(psi) * ry(th) * rx(ph)).norm() < 1e-14);
        }

        #[test]
        fn c_l_gives_body_angular_velocity(
            psi in -3.0..3.0f64, th in -1.5..1.5f64, ph in -3.0..3.0f64,
            dpsi in -2.0..2.0f64, dth in -2.0..2.0f64, dph in -2.0..2.0f64,
        ) {
            // Central difference of R along the rates, h = 1e-6: truncation ~h² and
            // round-off ~1e-16/h, both far below the 1e-8 tolerance.
            let h = 1e-6;
            let rp = rotation_zyx(psi + h * dpsi, th + h * dth, ph + h * dph);
            let rm = rotation_zyx(psi - h * dpsi, th - h * dth, ph - h * dph);
            let rdot = (rp - rm) / (2.0 * h);
            let r = rotation_zyx(psi, th, ph);
            let omega = c_l(th, ph) * Vector3::new(dpsi, dth, dph);
            prop_assert!((r.transpose() * rdot - skew(&omega)).norm() < 1e-8);
        }

        #[test]
        fn c_l_dot_is_derivative(th in -1.5..1.5f64, ph in -3.0..3.0f64, dth in -2.0..2.0f64, dph in -2.0..2.0f64) {
            let h = 1e-6;
            let num = (c_l(th + h * dth, ph + h * dph) - c_l(th - h * dth, ph - h * dph)) / (2.0 * h);
            prop_assert!((num - c_l_dot(th, ph, dth, dph)).norm() < 1e-8);
        }

        #[test]
        fn c_l_inverse_is_inverse_away_from_lock(th in -1.55..1.55f64, ph in -3.0..3.0f64) {
            let inv = c_l_inverse(th, ph).unwrap();
            // |cos θ| ≥ 0.02 here, so the inverse's entries are ≤ 50 and products keep
            // about 1e-14 accuracy.
            prop_assert!((inv * c_l(th, ph) - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((c_l(th, ph).determinant() + th.cos()).abs() < 1e-14);
        }

        #[test]
        fn skew_is_cross_product(a in prop::array::uniform3(-5.0..5.0f64), b in prop::array::uniform3(-5.0..5.0f64)) {
            let (a, b) = (Vector3::from(a), Vector3::from(b));
            prop_assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-12);
            prop_assert!((skew(&a) + skew(&a).transpose()).norm() == 0.0);
            prop_assert!((vee(&skew(&a)) - a).norm() == 0.0);
        }

        #[test]
        fn leg_frame_x_axis_is_leg(d in prop::array::uniform3(-2.0..2.0f64)) {
            let d = Vector3::from(d);
            prop_assume!(d.x.hypot(d.y) > 1e-3);
            let (r, a, b) = universal_joint_frame(&d).unwrap();
            prop_assert!((r * Vector3::x() - d.normalize()).norm() < 1e-12);
            prop_assert!((r - rz(a) * ry(b)).norm() < 1e-14);
            prop_assert!((universal_joint_frame_matrix(&d).unwrap() - r).norm() == 0.0);
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        }
    }

    #[test]
    fn c_l_singular_only_at_gimbal_lock() {
        for th in [
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            3.0 * std::f64::consts::FRAC_PI_2,
        ] {
            match c_l_inverse(th, 0.3) {
                Err(GeometryError::EulerSingular { theta, .. }) => assert_eq!(theta, th),
                other => panic!("expected EulerSingular at {th}, got {other:?}"),
            }
        }
        // Just off the lock it is still invertible and finite.
        let inv = c_l_inverse(std::f64::consts::FRAC_PI_2 - 1e-6, 0.3).unwrap();
        assert!(inv.iter().all(|v| v.is_finite()));
        assert!(c_l_inverse(f64::NAN, 0.0).is_err());
    }

    #[test]
    fn leg_frame_rejects_vertical_and_zero() {
        assert!(matches!(
            universal_joint_frame(&Vector3::new(0.0, 0.0, 1.0)),
            Err(GeometryError::UniversalJointLock { .. })
        ));
        assert!(matches!(
            universal_joint_frame(&Vector3::zeros()),
            Err(GeometryError::DegenerateDirection { .. })
        ));
    }
}
