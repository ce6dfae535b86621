//! Kinematics of a pose: the leg vectors from the loop closure (Eq. 2), lengths, strokes
//! and universal-joint leg frames, `Jacob` (Eq. 11) in [`Kinematics`], the joint angles
//! at a pose, and the velocity-level leg motion (leg rates, Eq. 8; leg angular velocities,
//! Eq. 9, with or without the spin) that the dynamics build on.
//!
//! Architecture Invariant: kinematics knows nothing of the dynamics built on it (`model`,
//! `path_point`) nor of the leg capsules (`interference`).

use geometry::{c_l, c_l_dot, rotation_zyx, universal_joint_frame_matrix};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::error::DynamicsError;
use crate::joints::JointAngles;
use crate::robot::Robot;
use crate::spec::LegSpin;

/// Default threshold on the LU pivot ratio of `Jacob` below which it is treated as
/// singular. At 1e-12 the solve loses all but about four of its sixteen digits.
pub const DEFAULT_SINGULARITY_RCOND: f64 = 1e-12;

/// Geometry of one leg at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// `R_B b_i`: platform joint relative to the platform centre, N frame, m.
    pub platform_point: Vector3<f64>,
    /// Leg vector `p + R_B b_i − a_i` from base joint to platform joint, N frame, m.
    pub vector: Vector3<f64>,
    /// Leg length `l_i = l_i1 + l_i2`, m.
    pub length: f64,
    /// Actuator stroke `l_i1 = l_i − l_i2`, m (lower-segment length).
    pub stroke: f64,
    /// Unit leg direction `R_i s_i`, N frame.
    pub unit: Vector3<f64>,
    /// Leg frame `R_i = Rz(α) Ry(β)` (x axis along the leg).
    pub frame: Matrix3<f64>,
}

impl LegGeometry {
    const EMPTY: LegGeometry = LegGeometry {
        platform_point: Vector3::new(0.0, 0.0, 0.0),
        vector: Vector3::new(0.0, 0.0, 0.0),
        length: 0.0,
        stroke: 0.0,
        unit: Vector3::new(0.0, 0.0, 0.0),
        frame: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };
}

/// Kinematic quantities of a pose: the output of [`Robot::kinematics`].
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Task-space pose `x = [p; ψ θ φ]`.
    pub x: Vector6<f64>,
    /// Platform rotation `R_B` (Eq. 34).
    pub rotation: Matrix3<f64>,
    /// Per-leg geometry.
    pub legs: [LegGeometry; 6],
    /// `Jacob` of Eq. 11: `l̇ = Jacob [ṗ; ω_B]`, row i = `[uᵢᵀ, (bᵢ × R_Bᵀ uᵢ)ᵀ]`.
    pub jacobian: Matrix6<f64>,
}

/// Velocity-level quantities of one leg (internal).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LegMotion {
    /// Velocity of the platform joint, N frame.
    pub(crate) v_b: Vector3<f64>,
    /// Leg rate `l̇`.
    pub(crate) ldot: f64,
    /// `R_iᵀ v_B`.
    pub(crate) rel: Vector3<f64>,
    /// Leg angular velocity under the no-spin assumption, leg frame (Eq. 9).
    pub(crate) omega: Vector3<f64>,
    /// Angular velocity of the frame `R_i` itself, leg frame: `omega` plus the spin the
    /// universal-joint frame has about the leg axis.
    pub(crate) frame_omega: Vector3<f64>,
    /// Time derivative of the unit leg direction, N frame.
    pub(crate) udot: Vector3<f64>,
    /// `k` with spin `σ = kᵀ v_B` (N frame); zero when spin is neglected.
    pub(crate) spin_map: Vector3<f64>,
    /// `k̇`.
    pub(crate) spin_map_dot: Vector3<f64>,
}

/// Platform velocity in quasi-velocities `v_1 = [ṗ; ω_B]` and `C_B`, `Ċ_B`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlatformMotion {
    pub(crate) pdot: Vector3<f64>,
    pub(crate) omega: Vector3<f64>,
    pub(crate) c_b: Matrix3<f64>,
    pub(crate) c_b_dot: Matrix3<f64>,
}

impl PlatformMotion {
    pub(crate) fn new(x: &Vector6<f64>, xd: &Vector6<f64>) -> Self {
        let c_b = c_l(x[4], x[5]);
        let c_b_dot = c_l_dot(x[4], x[5], xd[4], xd[5]);
        let gd = Vector3::new(xd[3], xd[4], xd[5]);
        Self {
            pdot: Vector3::new(xd[0], xd[1], xd[2]),
            omega: c_b * gd,
            c_b,
            c_b_dot,
        }
    }
}

pub(crate) fn check_finite(v: &Vector6<f64>, what: &'static str) -> Result<(), DynamicsError> {
    if v.iter().all(|a| a.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite { what })
    }
}

impl Default for Kinematics {
    /// All zeros with identity frames: a buffer for
    /// [`Robot::inverse_dynamics_with_kinematics`] to fill, not the kinematics of a pose.
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Kinematics {
    /// All zeros (identity frames): the starting point of `kinematics_into`.
    pub(crate) const EMPTY: Kinematics = Kinematics {
        x: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        legs: [LegGeometry::EMPTY; 6],
        jacobian: Matrix6::new(
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0,
        ),
    };

    /// Leg lengths `l_i`.
    pub fn lengths(&self) -> Vector6<f64> {
        Vector6::from_fn(|i, _| self.legs[i].length)
    }

    /// Actuator strokes `l_i1 = l_i − l_i2`.
    pub fn strokes(&self) -> Vector6<f64> {
        Vector6::from_fn(|i, _| self.legs[i].stroke)
    }

    /// `det(Jacob)`.
    pub fn det(&self) -> f64 {
        self.jacobian.determinant()
    }

    /// 2-norm condition number of `Jacob` (ratio of extreme singular values); `inf` when
    /// singular. Note the columns mix units (m/m and m/rad), so it depends on the unit of
    /// length.
    pub fn condition_number(&self) -> f64 {
        let sv = self.jacobian.singular_values();
        let (max, min) = (sv.max(), sv.min());
        if min > 0.0 { max / min } else { f64::INFINITY }
    }

    #[inline]
    pub(crate) fn leg_motion(
        &self,
        robot: &Robot,
        i: usize,
        pm: &PlatformMotion,
    ) -> Result<LegMotion, DynamicsError> {
        let leg = &self.legs[i];
        let b = robot.platform_points[i];
        let v_b = pm.pdot + self.rotation * pm.omega.cross(&b);
        let ldot = leg.unit.dot(&v_b);
        let l = leg.length;
        let rel = leg.frame.transpose() * v_b;
        // ω_i = (1/l) s × (R_iᵀ v_B) with s = e_x (Eq. 9).
        let omega = Vector3::new(0.0, -rel.z, rel.y) / l;
        let udot_n = (v_b - ldot * leg.unit) / l;
        // The spin is that of Rz(α)Ry(β) in the base joint's own frame (Q_iᵀ u); without a
        // mounting that frame is N itself and nothing is multiplied.
        let mount = robot.legs[i].base_joint.mount;
        let (u, udot) = match &mount {
            None => (leg.unit, udot_n),
            Some(q) => (q.transpose() * leg.unit, q.transpose() * udot_n),
        };
        let horiz2 = u.x * u.x + u.y * u.y;
        if !(horiz2 > 1e-18) {
            return Err(DynamicsError::LegFrame {
                leg: i + 1,
                reason: "leg is along its universal joint's first axis (the joint's lock)".into(),
            });
        }
        // Spin of Rz(α)Ry(β) about its x axis: −sin β · α̇ = u_z α̇ with
        // α̇ = (u_x u̇_y − u_y u̇_x)/h², h² = u_x² + u_y². Since u̇ = (I − uuᵀ) v_B / l and
        // [−u_y, u_x, 0] ⊥ u, σ = kᵀ v_B with k = u_z [−u_y, u_x, 0] / (h² l) (joint frame;
        // k_N = Q_i k).
        let (spin_map, spin_map_dot) = match robot.leg_spin() {
            LegSpin::UniversalJoint => {
                let a = u.z / (horiz2 * l);
                let adot = udot.z / (horiz2 * l)
                    - u.z * 2.0 * (u.x * udot.x + u.y * udot.y) / (horiz2 * horiz2 * l)
                    - u.z * ldot / (horiz2 * l * l);
                let e = Vector3::new(-u.y, u.x, 0.0);
                let edot = Vector3::new(-udot.y, udot.x, 0.0);
                (a * e, adot * e + a * edot)
            }
            LegSpin::Neglected => (Vector3::zeros(), Vector3::zeros()),
        };
        let (spin_map, spin_map_dot) = match &mount {
            None => (spin_map, spin_map_dot),
            Some(q) => (q * spin_map, q * spin_map_dot),
        };
        let spin = spin_map.dot(&v_b);
        Ok(LegMotion {
            v_b,
            ldot,
            rel,
            omega,
            frame_omega: omega + Vector3::new(spin, 0.0, 0.0),
            udot: udot_n,
            spin_map,
            spin_map_dot,
        })
    }

    /// Leg rates `l̇ = Jacob C_1 ẋ` (Eq. 8).
    pub fn leg_rates(&self, xd: &Vector6<f64>) -> Vector6<f64> {
        let pm = PlatformMotion::new(&self.x, xd);
        let v1 = stack(&pm.pdot, &pm.omega);
        self.jacobian * v1
    }
}

pub(crate) fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

impl Robot {
    /// `(R_B b_i, L_i)` with the leg vector `L_i = p + R_B b_i − a_i` (Eq. 2) from base
    /// joint centre to platform joint centre: the one formula of the leg length
    /// `l_i = |L_i|` that [`Robot::kinematics`] and the forward kinematics share, so
    /// that the one inverts exactly what the other computes. A joint's mounting turns
    /// its frame, not its centre, so it does not enter.
    #[inline(always)]
    pub(crate) fn leg_vector(
        &self,
        i: usize,
        rotation: &Matrix3<f64>,
        p: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let rb = rotation * self.platform_points[i];
        (rb, p + rb - self.base[i])
    }

    /// Kinematics at pose `x = [p; ψ θ φ]`: leg vectors, lengths, frames and `Jacob`.
    ///
    /// # Errors
    /// [`DynamicsError::NonFinite`] for a non-finite pose; [`DynamicsError::LegFrame`]
    /// when a leg has zero length or is vertical (the universal joint's lock).
    #[inline]
    pub fn kinematics(&self, x: &Vector6<f64>) -> Result<Kinematics, DynamicsError> {
        let mut kin = Kinematics::EMPTY;
        self.kinematics_into(x, &mut kin)?;
        Ok(kin)
    }

    /// [`Robot::kinematics`] written into `kin` (the hot path fills a struct on its own
    /// stack rather than moving 1.4 kB out through a `Result`).
    #[inline]
    pub(crate) fn kinematics_into(
        &self,
        x: &Vector6<f64>,
        kin: &mut Kinematics,
    ) -> Result<(), DynamicsError> {
        check_finite(x, "pose")?;
        let rotation = rotation_zyx(x[3], x[4], x[5]);
        let p = Vector3::new(x[0], x[1], x[2]);
        kin.x = *x;
        kin.rotation = rotation;
        for i in 0..6 {
            let (rb, vector) = self.leg_vector(i, &rotation, &p);
            let length = vector.norm();
            let frame = match &self.legs[i].base_joint.mount {
                None => universal_joint_frame_matrix(&vector),
                Some(q) => universal_joint_frame_matrix(&(q.transpose() * vector)).map(|r| q * r),
            }
            .map_err(|e| DynamicsError::LegFrame {
                leg: i + 1,
                reason: match &self.legs[i].base_joint.mount {
                    None => e.to_string(),
                    Some(_) => format!(
                        "{e} (in the joint's frame: the leg is along its mounted first axis)"
                    ),
                },
            })?;
            let unit = vector / length;
            let moment = self.platform_points[i].cross(&(rotation.transpose() * unit));
            for c in 0..3 {
                kin.jacobian[(i, c)] = unit[c];
                kin.jacobian[(i, c + 3)] = moment[c];
            }
            kin.legs[i] = LegGeometry {
                platform_point: rb,
                vector,
                length,
                stroke: length - self.legs[i].upper_length,
                unit,
                frame,
            };
        }
        Ok(())
    }

    /// The joint angles of every leg at the pose of `kin` (see [`JointAngles`]).
    pub fn joint_angles(&self, kin: &Kinematics) -> [JointAngles; 6] {
        std::array::from_fn(|i| {
            let u = kin.legs[i].unit;
            let base = self.legs[i].base_joint.angles(&u);
            JointAngles {
                bend: base.map(|b| b.0),
                angles: base.map(|b| b.1),
                cone: self.legs[i]
                    .platform_joint
                    .cone(&(kin.rotation.transpose() * u)),
            }
        })
    }
}
