//! The task-space dynamics: `M_p`, `D_p`, `G_p` (Eq. 12, Appendix), the allocation-free
//! inverse dynamics (Eq. 13) with its unrolled LU solve, forward dynamics, potential energy.
//! (~610 lines, with its test of the unrolled LU: the inverse dynamics and `M_p`, `D_p`,
//! `G_p` share the legs' inertia helper `leg_inertia` and are kept in one `impl Robot`.)

use geometry::skew;
use nalgebra::{Matrix3, Matrix4, Matrix6, SMatrix, Vector3, Vector4, Vector6};

use crate::error::{DynamicsError, finite_result};
use crate::kinematics::{
    DEFAULT_SINGULARITY_RCOND, Kinematics, LegMotion, PlatformMotion, check_finite, stack,
};
use crate::robot::{Leg, Robot};

/// The task-space matrices of Eq. 12 at a state `(x, ẋ)`:
/// `M_p ẍ + D_p ẋ + G_p = f_p`.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpaceDynamics {
    /// Inertia matrix `M_p = C_1ᵀ (M_1 + J_1ᵀ M_2 J_1) C_1`.
    pub m_p: Matrix6<f64>,
    /// Coriolis/centrifugal matrix `D_p` (the chapter's `C_p`), chosen so that
    /// `Ṁ_p − 2 D_p` is skew-symmetric.
    pub d_p: Matrix6<f64>,
    /// Gravity vector `G_p = C_1ᵀ (G_1 + J_1ᵀ G_2)`.
    pub g_p: Vector6<f64>,
    /// `C_1 = diag(I₃, C_B)`.
    pub c1: Matrix6<f64>,
    /// `Jacob` at the pose.
    pub jacobian: Matrix6<f64>,
}

impl TaskSpaceDynamics {
    /// Generalised force `f_p = C_1ᵀ Jacobᵀ f` of actuator forces `f`.
    pub fn generalised_force(&self, f: &Vector6<f64>) -> Vector6<f64> {
        self.c1.transpose() * self.jacobian.transpose() * f
    }

    /// Kinetic energy `½ ẋᵀ M_p ẋ` of the model.
    pub fn kinetic_energy(&self, xd: &Vector6<f64>) -> f64 {
        0.5 * xd.dot(&(self.m_p * xd))
    }
}

/// Result of [`Robot::inverse_dynamics`] at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseDynamics {
    /// Actuator forces `f` (Eq. 13), N; positive extends the leg.
    pub forces: Vector6<f64>,
    /// Leg lengths `l_i`, m.
    pub lengths: Vector6<f64>,
    /// Leg rates `l̇_i`, m/s.
    pub rates: Vector6<f64>,
    /// Leg accelerations `l̈_i`, m/s².
    pub accelerations: Vector6<f64>,
    /// `det(Jacob)`.
    pub det_jacobian: f64,
    /// Ratio of smallest to largest LU pivot of `Jacob`, a cheap conditioning indicator.
    pub pivot_ratio: f64,
}

/// The sums of one leg walk ([`Robot::leg_walk`]), before the forces are solved for.
pub(crate) struct LegWalk {
    /// The platform wrench of the motion, `[force; torque]`.
    pub(crate) wrench: Vector6<f64>,
    /// The wrench at rest (zero unless the walk formed it).
    pub(crate) rest: Vector6<f64>,
    /// Leg rates `l̇_i`.
    pub(crate) rates: Vector6<f64>,
    /// Leg accelerations `l̈_i`.
    pub(crate) accelerations: Vector6<f64>,
}

impl InverseDynamics {
    /// Actuator power `fᵀ l̇`, W.
    pub fn power(&self) -> f64 {
        self.forces.dot(&self.rates)
    }
}

/// `(M, D, G)` in the quasi-velocities `v_1`.
type QuasiVelocityMatrices = (Matrix6<f64>, Matrix6<f64>, Vector6<f64>);

/// Inertia terms of one leg that depend on the stroke `l_i1` (leg frame).
struct LegInertia {
    /// `I_i` (Appendix): both segments about the base joint.
    i: Matrix3<f64>,
    /// `∂I_i/∂l_i1`.
    di: Matrix3<f64>,
    /// `m_i2 d̃_i2 s_i`: the coupling column `M_43`.
    h: Vector3<f64>,
    /// First mass moment `m_i1 d_i1 + m_i2 (l_i1 s_i + d_i2)` about the base joint.
    c: Vector3<f64>,
    m2: f64,
}

#[inline]
fn leg_inertia(leg: &Leg, l1: f64) -> LegInertia {
    let k = &leg.constants;
    LegInertia {
        i: k.base - (l1 * l1) * k.m2_s2 - l1 * k.m2_sym,
        di: -2.0 * l1 * k.m2_s2 - k.m2_sym,
        h: k.h,
        c: k.c0 + Vector3::new(leg.upper.mass * l1, 0.0, 0.0),
        m2: leg.upper.mass,
    }
}

/// LU-solve `Jacobᵀ f = w`, refusing near-singular `Jacob`.
///
/// Gaussian elimination with partial pivoting (the largest magnitude in each column, as
/// nalgebra's `LU`), unrolled over a fixed 6×6 array: the same `U` diagonal, hence the
/// same determinant and pivot ratio, at a fraction of the generic decomposition's cost.
/// Returns `(f, det(Jacob), min |U_kk| / max |U_kk|)`.
#[inline]
fn solve_forces(
    jacobian: &Matrix6<f64>,
    w: &Vector6<f64>,
    x: &Vector6<f64>,
) -> Result<(Vector6<f64>, f64, f64), DynamicsError> {
    let ([f], det, rcond) = solve_forces_for(jacobian, [w], x)?;
    Ok((f, det, rcond))
}

/// [`solve_forces`] for `N` right-hand sides from one factorisation; each solution is
/// bit for bit what [`solve_forces`] gives for its right-hand side alone (the same
/// operations in the same order, per column).
#[inline(always)]
pub(crate) fn solve_forces_for<const N: usize>(
    jacobian: &Matrix6<f64>,
    ws: [&Vector6<f64>; N],
    x: &Vector6<f64>,
) -> Result<([Vector6<f64>; N], f64, f64), DynamicsError> {
    // a = Jacobᵀ, row-major: a[r][c] = Jacob[(c, r)].
    let mut a = [[0.0f64; 6]; 6];
    for (r, row) in a.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = jacobian[(c, r)];
        }
    }
    // Row r of the right-hand sides: bs[r][j] is column j's entry.
    let mut bs = [[0.0f64; N]; 6];
    for (r, row) in bs.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = ws[j][r];
        }
    }
    let mut det = 1.0;
    for k in 0..6 {
        let mut p = k;
        let mut best = a[k][k].abs();
        for r in k + 1..6 {
            let v = a[r][k].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if p != k {
            a.swap(p, k);
            bs.swap(p, k);
            det = -det;
        }
        let pivot = a[k][k];
        det *= pivot;
        if pivot != 0.0 {
            for r in k + 1..6 {
                let m = a[r][k] / pivot;
                if m != 0.0 {
                    for c in k + 1..6 {
                        a[r][c] -= m * a[k][c];
                    }
                    for j in 0..N {
                        bs[r][j] -= m * bs[k][j];
                    }
                }
            }
        }
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (k, row) in a.iter().enumerate() {
        let d = row[k].abs();
        lo = lo.min(d);
        hi = hi.max(d);
    }
    let rcond = if hi > 0.0 { lo / hi } else { 0.0 };
    let singular = || DynamicsError::SingularJacobian {
        det,
        rcond,
        threshold: DEFAULT_SINGULARITY_RCOND,
        pose: (*x).into(),
    };
    if !(rcond >= DEFAULT_SINGULARITY_RCOND) {
        return Err(singular());
    }
    let mut fs = [Vector6::zeros(); N];
    for (j, f) in fs.iter_mut().enumerate() {
        for k in (0..6).rev() {
            let mut acc = bs[k][j];
            for c in k + 1..6 {
                acc -= a[k][c] * f[c];
            }
            f[k] = acc / a[k][k];
        }
    }
    if fs.iter().all(|f| f.iter().all(|v| v.is_finite())) {
        Ok((fs, det, rcond))
    } else {
        // The pivots passed: the right-hand side (masses × accelerations) overflowed.
        Err(DynamicsError::OutOfRange {
            what: "actuator forces",
        })
    }
}

impl Robot {
    /// Inverse dynamics (Eq. 13): actuator forces for the state `(x, ẋ)` and task-space
    /// acceleration `ẍ`, together with leg lengths, rates and accelerations.
    ///
    /// This is the planner's hot path: fixed-size types, no allocation, no matrix
    /// assembly (it evaluates `J_1ᵀ (M_2 v̇_2 + D_2 v_2 + G_2)` leg by leg as vectors). It
    /// equals `(C_1ᵀ Jacobᵀ)⁻¹ (M_p ẍ + D_p ẋ + G_p)` computed from
    /// [`Robot::task_space_dynamics`], and stays defined at θ = ±π/2.
    ///
    /// # Errors
    /// [`DynamicsError::SingularJacobian`] near a singularity (never inf/NaN),
    /// [`DynamicsError::NonFinite`], [`DynamicsError::LegFrame`].
    pub fn inverse_dynamics(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
    ) -> Result<InverseDynamics, DynamicsError> {
        let mut kin = Kinematics::EMPTY;
        Ok(self.inverse_dynamics_into::<false>(x, xd, xdd, &mut kin)?.0)
    }

    /// [`Robot::inverse_dynamics`] that also hands back the kinematics it computed at `x`
    /// (written into `kin`, equal bit for bit to [`Robot::kinematics`]`(x)`), for callers
    /// that need both at the same pose (the planner's machine limits) without computing
    /// the kinematics twice. Nothing is allocated.
    ///
    /// On `Ok`, `kin` holds the kinematics at `x`; on `Err` its contents are unspecified.
    ///
    /// # Errors
    /// As [`Robot::inverse_dynamics`].
    pub fn inverse_dynamics_with_kinematics(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        kin: &mut Kinematics,
    ) -> Result<InverseDynamics, DynamicsError> {
        Ok(self.inverse_dynamics_into::<false>(x, xd, xdd, kin)?.0)
    }

    /// [`Robot::inverse_dynamics_with_kinematics`] and, from the same kinematics and the
    /// same factorisation of `Jacob`, the static forces at `x` (the forces at rest there,
    /// `ẋ = ẍ = 0`). Both equal bit for bit what [`Robot::inverse_dynamics`] gives for the
    /// motion and at rest, but the pose's legs are not walked twice and `Jacob` is
    /// factorised once. For the planner's closed-form travel time, which needs both at
    /// every node.
    ///
    /// # Errors
    /// As [`Robot::inverse_dynamics`].
    pub fn inverse_dynamics_and_static_with_kinematics(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        kin: &mut Kinematics,
    ) -> Result<(InverseDynamics, Vector6<f64>), DynamicsError> {
        let (id, stat) = self.inverse_dynamics_into::<true>(x, xd, xdd, kin)?;
        Ok((id, stat.expect("the static forces are formed under STATIC")))
    }

    /// The body of the public inverse dynamics (one copy of the hot path, inlined into
    /// each): the kinematics into `kin`, then the leg walk; with `STATIC` also the
    /// static forces.
    #[inline(always)]
    fn inverse_dynamics_into<const STATIC: bool>(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        kin: &mut Kinematics,
    ) -> Result<(InverseDynamics, Option<Vector6<f64>>), DynamicsError> {
        check_finite(xd, "velocity")?;
        check_finite(xdd, "acceleration")?;
        self.kinematics_into(x, kin)?;
        self.wrenches_from_kinematics::<STATIC>(x, xd, xdd, kin)
    }

    /// The leg walk of the inverse dynamics, then both wrenches solved with one
    /// factorisation ([`Robot::leg_walk`]).
    #[inline(always)]
    fn wrenches_from_kinematics<const STATIC: bool>(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        kin: &Kinematics,
    ) -> Result<(InverseDynamics, Option<Vector6<f64>>), DynamicsError> {
        let walk = self.leg_walk::<STATIC>(x, xd, xdd, kin)?;
        let (forces, at_rest, det, rcond) = if STATIC {
            let ([f, r], det, rcond) =
                solve_forces_for(&kin.jacobian, [&walk.wrench, &walk.rest], x)?;
            (f, Some(r), det, rcond)
        } else {
            let (f, det, rcond) = solve_forces(&kin.jacobian, &walk.wrench, x)?;
            (f, None, det, rcond)
        };
        Ok((
            InverseDynamics {
                forces,
                lengths: kin.lengths(),
                rates: walk.rates,
                accelerations: walk.accelerations,
                det_jacobian: det,
                pivot_ratio: rcond,
            },
            at_rest,
        ))
    }

    /// The leg walk of the inverse dynamics at `(x, ẋ, ẍ)` from the kinematics at `x`:
    /// the platform wrench `w` of `Jacobᵀ f = w`, the leg rates and accelerations (checked
    /// finite). With `STATIC` also the wrench at rest, formed from the terms that remain
    /// at `ẋ = ẍ = 0` in the same expressions (every dropped term is an exact zero there,
    /// so the sums are the same bits); without it `rest` is zero.
    #[inline(always)]
    pub(crate) fn leg_walk<const STATIC: bool>(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        kin: &Kinematics,
    ) -> Result<LegWalk, DynamicsError> {
        let pm = PlatformMotion::new(x, xd);
        let gdd = Vector3::new(xdd[3], xdd[4], xdd[5]);
        let gd = Vector3::new(xd[3], xd[4], xd[5]);
        let pdd = Vector3::new(xdd[0], xdd[1], xdd[2]);
        let w = pm.omega;
        let wd = pm.c_b * gdd + pm.c_b_dot * gd;
        let g = self.gravity;
        let ib = self.platform_inertia;
        // Platform: M_1 v̇_1 + D_1 v_1 + G_1.
        let mut force = self.platform_mass * (pdd - g);
        let mut torque = ib * wd + w.cross(&(ib * w));
        let mut force_at_rest = self.platform_mass * (Vector3::zeros() - g);
        let mut torque_at_rest = Vector3::zeros();
        let mut rates = Vector6::zeros();
        let mut accels = Vector6::zeros();
        let rotation_t = kin.rotation.transpose();
        for i in 0..6 {
            let geo = &kin.legs[i];
            let mo = kin.leg_motion(self, i, &pm)?;
            let b = self.platform_points[i];
            let wxb = w.cross(&b);
            let a_b = pdd + kin.rotation * (wd.cross(&b) + w.cross(&wxb));
            let l = geo.length;
            let u = geo.unit;
            let ldot = mo.ldot;
            let lddot = (mo.v_b.norm_squared() - ldot * ldot) / l + u.dot(&a_b);
            // Perpendicular part of the leg's angular velocity (Eq. 9) and its rate in the
            // leg frame, which turns with the full frame angular velocity.
            let q = -mo.frame_omega.cross(&mo.rel) + geo.frame.transpose() * a_b;
            let omd_perp = -(ldot / l) * mo.omega + Vector3::new(0.0, -q.z, q.y) / l;
            let spin_dot = mo.spin_map_dot.dot(&mo.v_b) + mo.spin_map.dot(&a_b);
            let om = mo.frame_omega;
            let omd = omd_perp + Vector3::new(spin_dot, 0.0, 0.0);
            let li = leg_inertia(&self.legs[i], geo.stroke);
            let ri_g = geo.frame.transpose() * g;
            let iw = li.i * om;
            let q_l =
                li.m2 * lddot + li.h.dot(&omd) - 0.5 * om.dot(&(li.di * om)) - li.m2 * g.dot(&u);
            let q_w = li.h * lddot
                + li.i * omd
                + ldot * (li.di * om)
                + om.cross(&(li.h * ldot + iw))
                + ri_g.cross(&li.c);
            // J_1ᵢᵀ q: equivalent force at the platform joint, N frame, and its moment.
            let at_joint = |q_l: f64, q_w: Vector3<f64>| {
                let f_b = u * q_l
                    + geo.frame * Vector3::new(0.0, q_w.z, -q_w.y) / l
                    + q_w.x * mo.spin_map;
                (f_b, b.cross(&(rotation_t * f_b)))
            };
            let (f_b, t_b) = at_joint(q_l, q_w);
            force += f_b;
            torque += t_b;
            if STATIC {
                // q_l and q_w with lddot, omd, om and ldot zero.
                let (f_b, t_b) = at_joint(0.0 - li.m2 * g.dot(&u), ri_g.cross(&li.c));
                force_at_rest += f_b;
                torque_at_rest += t_b;
            }
            rates[i] = ldot;
            accels[i] = lddot;
        }
        finite_result(&rates, "leg rates")?;
        finite_result(&accels, "leg accelerations")?;
        Ok(LegWalk {
            wrench: stack(&force, &torque),
            rest: if STATIC {
                stack(&force_at_rest, &torque_at_rest)
            } else {
                Vector6::zeros()
            },
            rates,
            accelerations: accels,
        })
    }

    /// The matrices `M_p`, `D_p`, `G_p` of Eq. 12 (Appendix, Eq. A1) at `(x, ẋ)`.
    ///
    /// # Errors
    /// [`DynamicsError::NonFinite`], [`DynamicsError::LegFrame`].
    pub fn task_space_dynamics(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<TaskSpaceDynamics, DynamicsError> {
        check_finite(xd, "velocity")?;
        let kin = self.kinematics(x)?;
        let pm = PlatformMotion::new(x, xd);
        let (m, d, g) = self.quasi_velocity_matrices(&kin, &pm)?;
        let mut c1 = Matrix6::identity();
        let mut c1d = Matrix6::zeros();
        c1.fixed_view_mut::<3, 3>(3, 3).copy_from(&pm.c_b);
        c1d.fixed_view_mut::<3, 3>(3, 3).copy_from(&pm.c_b_dot);
        let c1t = c1.transpose();
        Ok(TaskSpaceDynamics {
            m_p: c1t * m * c1,
            d_p: c1t * m * c1d + c1t * d * c1,
            g_p: c1t * g,
            c1,
            jacobian: kin.jacobian,
        })
    }

    /// `M = M_1 + Σ J_1ᵀ M_2 J_1`, `D = D_1 + Σ J_1ᵀ (D_2 J_1 + M_2 J̇_1)`,
    /// `G = G_1 + Σ J_1ᵀ G_2` in the quasi-velocities `v_1 = [ṗ; ω_B]`.
    fn quasi_velocity_matrices(
        &self,
        kin: &Kinematics,
        pm: &PlatformMotion,
    ) -> Result<QuasiVelocityMatrices, DynamicsError> {
        let mut m = Matrix6::zeros();
        let mut d = Matrix6::zeros();
        let mut g6 = Vector6::zeros();
        let g = self.gravity;
        let ib = self.platform_inertia;
        for k in 0..3 {
            m[(k, k)] = self.platform_mass;
            g6[k] = -self.platform_mass * g[k];
        }
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&ib);
        d.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-skew(&(ib * pm.omega))));
        let st = skew(&Vector3::x());
        let wt = skew(&pm.omega);
        for i in 0..6 {
            let geo = &kin.legs[i];
            let mo: LegMotion = kin.leg_motion(self, i, pm)?;
            let l = geo.length;
            let rbbt = kin.rotation * skew(&self.platform_points[i]);
            // [I, −R_B b̃] maps v_1 to the platform-joint velocity.
            let mut pj = SMatrix::<f64, 3, 6>::zeros();
            pj.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            pj.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rbbt));
            let mut pj_dot = SMatrix::<f64, 3, 6>::zeros();
            pj_dot
                .fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-kin.rotation * wt * skew(&self.platform_points[i])));
            let rit = geo.frame.transpose();
            let w_perp = st * rit * pj / l;
            let mut w_rows = w_perp;
            let mut w_dot = -(mo.ldot / l) * w_perp
                + st * (-skew(&mo.frame_omega) * rit) * pj / l
                + st * rit * pj_dot / l;
            // Spin row: σ = kᵀ [I, −R_B b̃] v_1, added to the leg-axis (x) component.
            let spin_row = mo.spin_map.transpose() * pj;
            let spin_row_dot = mo.spin_map_dot.transpose() * pj + mo.spin_map.transpose() * pj_dot;
            for c in 0..6 {
                w_rows[(0, c)] += spin_row[c];
                w_dot[(0, c)] += spin_row_dot[c];
            }
            let mut j1 = SMatrix::<f64, 4, 6>::zeros();
            let mut j1d = SMatrix::<f64, 4, 6>::zeros();
            j1.fixed_view_mut::<1, 6>(0, 0)
                .copy_from(&(geo.unit.transpose() * pj));
            j1.fixed_view_mut::<3, 6>(1, 0).copy_from(&w_rows);
            j1d.fixed_view_mut::<1, 6>(0, 0)
                .copy_from(&(mo.udot.transpose() * pj + geo.unit.transpose() * pj_dot));
            j1d.fixed_view_mut::<3, 6>(1, 0).copy_from(&w_dot);

            let li = leg_inertia(&self.legs[i], geo.stroke);
            let om = mo.frame_omega;
            let mut m2 = Matrix4::zeros();
            m2[(0, 0)] = li.m2;
            let mut d2 = Matrix4::zeros();
            let dio = li.di * om;
            let d44 = 0.5 * mo.ldot * li.di - skew(&(li.h * mo.ldot)) - skew(&(li.i * om));
            for r in 0..3 {
                m2[(0, r + 1)] = li.h[r];
                m2[(r + 1, 0)] = li.h[r];
                d2[(0, r + 1)] = -0.5 * dio[r];
                d2[(r + 1, 0)] = 0.5 * dio[r];
                for c in 0..3 {
                    m2[(r + 1, c + 1)] = li.i[(r, c)];
                    d2[(r + 1, c + 1)] = d44[(r, c)];
                }
            }
            let gw = (rit * g).cross(&li.c);
            let g2 = Vector4::new(-li.m2 * g.dot(&geo.unit), gw.x, gw.y, gw.z);
            let j1t = j1.transpose();
            m += j1t * m2 * j1;
            d += j1t * (d2 * j1 + m2 * j1d);
            g6 += j1t * g2;
        }
        Ok((m, d, g6))
    }

    /// Forward dynamics: `ẍ = M_p⁻¹ (C_1ᵀ Jacobᵀ f − D_p ẋ − G_p)` for actuator forces `f`.
    ///
    /// # Errors
    /// [`DynamicsError::EulerSingular`] at θ = ±π/2 where `M_p` is singular, plus those of
    /// [`Robot::task_space_dynamics`].
    pub fn forward_dynamics(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        f: &Vector6<f64>,
    ) -> Result<Vector6<f64>, DynamicsError> {
        check_finite(f, "forces")?;
        if x[4].cos().abs() < geometry::EULER_SINGULARITY_TOL {
            return Err(DynamicsError::EulerSingular { theta: x[4] });
        }
        let tsd = self.task_space_dynamics(x, xd)?;
        let rhs = tsd.generalised_force(f) - tsd.d_p * xd - tsd.g_p;
        let chol = tsd
            .m_p
            .cholesky()
            .ok_or(DynamicsError::EulerSingular { theta: x[4] })?;
        let xdd = chol.solve(&rhs);
        check_finite(&xdd, "acceleration (result)")?;
        Ok(xdd)
    }

    /// Potential energy `−Σ m gᵀ r_com` of all 13 bodies, J (zero at the N origin).
    ///
    /// # Errors
    /// As [`Robot::kinematics`].
    pub fn potential_energy(&self, x: &Vector6<f64>) -> Result<f64, DynamicsError> {
        Ok(self
            .bodies(x)?
            .iter()
            .map(|b| -b.mass * self.gravity.dot(&b.com))
            .sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic, well-scrambled 6×6 matrix (no RNG dependency).
    fn matrix(seed: u32) -> Matrix6<f64> {
        Matrix6::from_fn(|r, c| {
            let k = (seed as usize * 36 + r * 6 + c) as f64;
            (k * 12.9898).sin() * 43.758 % 1.0
                + if r == (c + seed as usize) % 6 {
                    0.5
                } else {
                    0.0
                }
        })
    }

    #[test]
    fn hand_unrolled_lu_matches_nalgebras() {
        let x = Vector6::zeros();
        for seed in 0..50 {
            let j = matrix(seed);
            let w = Vector6::from_fn(|r, _| (r as f64 + seed as f64).cos());
            let lu = j.transpose().lu();
            let diag: Vec<f64> = (0..6).map(|k| lu.u()[(k, k)].abs()).collect();
            let want_rcond = diag.iter().copied().fold(f64::INFINITY, f64::min)
                / diag.iter().copied().fold(0.0, f64::max);
            let (f, det, rcond) = solve_forces(&j, &w, &x).unwrap();
            let want = lu.solve(&w).unwrap();
            // Same pivots and operations up to ordering: agreement to rounding.
            assert!((f - want).norm() <= 1e-12 * want.norm().max(1.0), "{seed}");
            assert!((det - lu.determinant()).abs() <= 1e-12 * det.abs().max(1e-300));
            assert!((det - j.determinant()).abs() <= 1e-10 * det.abs());
            assert!((rcond - want_rcond).abs() <= 1e-12 * want_rcond);
        }
        // A singular Jacob is refused, never turned into inf/NaN forces.
        let mut s = matrix(3);
        for c in 0..6 {
            s[(5, c)] = s[(4, c)];
        }
        assert!(matches!(
            solve_forces(&s, &Vector6::repeat(1.0), &x),
            Err(DynamicsError::SingularJacobian { .. })
        ));
    }
}
