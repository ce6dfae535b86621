use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::frames::rotation_zyx;

/// A platform pose in task-space coordinates `x = [p; ψ θ φ]`: the position of the
/// platform's centre of gravity in the N frame (m) and ZYX Euler angles (rad, Eq. 34).
///
/// Serialised as the flat array `[px, py, pz, psi, theta, phi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "[f64; 6]", into = "[f64; 6]")]
pub struct Pose {
    /// Position of the platform centre of gravity in the N frame, m.
    pub position: Vector3<f64>,
    /// Euler angles `[ψ, θ, φ]`, rad.
    pub euler: Vector3<f64>,
}

impl Pose {
    /// Pose from position and Euler angles.
    pub fn new(position: Vector3<f64>, euler: Vector3<f64>) -> Self {
        Self { position, euler }
    }

    /// Pose from the task-space vector `x = [p; ψ θ φ]`.
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self {
            position: x.fixed_rows::<3>(0).into(),
            euler: x.fixed_rows::<3>(3).into(),
        }
    }

    /// The task-space vector `x = [p; ψ θ φ]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.position.x,
            self.position.y,
            self.position.z,
            self.euler.x,
            self.euler.y,
            self.euler.z,
        )
    }

    /// Rotation from the platform (B) frame to the N frame.
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_zyx(self.euler.x, self.euler.y, self.euler.z)
    }

    /// True when every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(self.euler.iter())
            .all(|v| v.is_finite())
    }
}

impl From<[f64; 6]> for Pose {
    fn from(a: [f64; 6]) -> Self {
        Self::from_vector(&Vector6::from(a))
    }
}

impl From<Pose> for [f64; 6] {
    fn from(p: Pose) -> Self {
        p.to_vector().into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_round_trip_and_serde() {
        let a = [1.6, 0.2, 0.6, 0.1, -0.2, 0.3];
        let p = Pose::from(a);
        assert_eq!(p.position, Vector3::new(1.6, 0.2, 0.6));
        assert_eq!(p.euler, Vector3::new(0.1, -0.2, 0.3));
        assert_eq!(<[f64; 6]>::from(p), a);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(json, "[1.6,0.2,0.6,0.1,-0.2,0.3]");
        let back: Pose = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
        assert!(serde_json::from_str::<Pose>("[1,2,3]").is_err());
    }
}
