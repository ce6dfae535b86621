//! The 13 rigid bodies (platform, lower and upper segment of each leg) at a pose, with
//! their masses, centres of gravity, rotations and inertias: what an independent
//! body-by-body energy computation (and the potential energy) needs.

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::error::DynamicsError;
use crate::robot::Robot;

/// Which rigid body of the 13-body chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// The moving platform.
    Platform,
    /// Lower segment of leg `i` (0-based).
    Lower(usize),
    /// Upper segment of leg `i` (0-based).
    Upper(usize),
}

/// Pose and inertia of one rigid body at a platform pose: what an independent energy
/// computation needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Which body.
    pub kind: BodyKind,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity, N frame, m.
    pub com: Vector3<f64>,
    /// Rotation from the body frame to the N frame.
    pub rotation: Matrix3<f64>,
    /// Inertia about the centre of gravity, body frame.
    pub inertia_com: Matrix3<f64>,
}

impl Robot {
    /// The 13 bodies (platform, then lower and upper segment of each leg) at pose `x`.
    ///
    /// # Errors
    /// As [`Robot::kinematics`].
    pub fn bodies(&self, x: &Vector6<f64>) -> Result<[Body; 13], DynamicsError> {
        let kin = self.kinematics(x)?;
        let platform = Body {
            kind: BodyKind::Platform,
            mass: self.platform_mass,
            com: Vector3::new(x[0], x[1], x[2]),
            rotation: kin.rotation,
            inertia_com: self.platform_inertia,
        };
        let mut out = [platform; 13];
        for i in 0..6 {
            let leg = &self.legs[i];
            let geo = &kin.legs[i];
            let r = geo.frame;
            out[1 + 2 * i] = Body {
                kind: BodyKind::Lower(i),
                mass: leg.lower.mass,
                com: self.base[i] + r * leg.lower.com,
                rotation: r,
                inertia_com: leg.lower.inertia_com,
            };
            out[2 + 2 * i] = Body {
                kind: BodyKind::Upper(i),
                mass: leg.upper.mass,
                com: self.base[i] + r * (geo.stroke * Vector3::x() + leg.upper.com),
                rotation: r,
                inertia_com: leg.upper.inertia_com,
            };
        }
        Ok(out)
    }
}
