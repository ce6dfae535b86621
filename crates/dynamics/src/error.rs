//! The crate's two error types and the checks that make them: [`DynamicsError`] of
//! kinematics and dynamics evaluation, [`RobotError`] of reading and validating a robot
//! file, a finite-field check that names the field and a finite-result check.
//!
//! Architecture Invariant: the bottom layer; it imports nothing from the crate.

use nalgebra::Vector6;

/// Errors of kinematics and dynamics evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// `Jacob` is singular or too close to singular for its inverse to carry digits.
    #[error(
        "Jacobian is singular at pose {pose:?}: det = {det:e}, pivot ratio = {rcond:e} (threshold {threshold:e})"
    )]
    SingularJacobian {
        /// Determinant of `Jacob`.
        det: f64,
        /// Ratio of smallest to largest pivot of the LU factorisation.
        rcond: f64,
        /// The threshold the ratio fell below.
        threshold: f64,
        /// The pose `[px, py, pz, ψ, θ, φ]`.
        pose: [f64; 6],
    },
    /// The Euler-rate map `C_B` is singular (θ = ±π/2), so `M_p` is not invertible.
    #[error("Euler angles at gimbal lock (theta = {theta} rad): task-space dynamics undefined")]
    EulerSingular {
        /// Pitch angle θ.
        theta: f64,
    },
    /// A leg has zero length or points along its universal joint's first axis.
    #[error("leg {leg}: {reason}")]
    LegFrame {
        /// Leg index, 1-based as in the chapter.
        leg: usize,
        /// What went wrong.
        reason: String,
    },
    /// An input (pose, rate or force) was NaN or infinite.
    #[error("non-finite input: {what}")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A result overflowed (inf/NaN from finite inputs): the robot's magnitudes or the
    /// motion's rates and accelerations are out of the range `f64` arithmetic can carry.
    #[error(
        "{what} are not finite (overflow): the motion's accelerations or rates, or the robot's masses and inertias, are out of range"
    )]
    OutOfRange {
        /// Which result.
        what: &'static str,
    },
}

/// Errors from reading or validating a robot description.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The file could not be read.
    #[error("cannot read robot file {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The IO error.
        source: std::io::Error,
    },
    /// The JSON is malformed, has an unknown or missing key, or a value of the wrong type.
    #[error("robot JSON: {0}")]
    Parse(#[from] serde_json::Error),
    /// As [`RobotError::Parse`], at a known place in the file.
    #[error("robot JSON, `{path}`: {source}")]
    ParseAt {
        /// Where, e.g. `legs[2].lower.inertia`.
        path: String,
        /// The problem.
        source: serde_json::Error,
    },
    /// A value is outside the range this crate accepts as physical (see the README).
    #[error("{field}: {problem}")]
    OutOfRange {
        /// Field path.
        field: String,
        /// The value and the bound it breaks.
        problem: String,
    },
    /// A list has the wrong number of entries.
    #[error("{field}: expected {expected} entries, got {got}")]
    WrongCount {
        /// Field path, e.g. `base_points`.
        field: String,
        /// Expected count.
        expected: usize,
        /// Actual count.
        got: usize,
    },
    /// A number is NaN or infinite.
    #[error("{field}: value {value} is not finite")]
    NonFinite {
        /// Field path, e.g. `legs[2].upper.com[1]`.
        field: String,
        /// The value.
        value: f64,
    },
    /// A mass or length that must be positive is not.
    #[error("{field}: must be positive, got {value}")]
    NotPositive {
        /// Field path.
        field: String,
        /// The value.
        value: f64,
    },
    /// An inertia matrix is not symmetric positive definite.
    #[error("{field}: inertia must be symmetric positive definite ({reason})")]
    Inertia {
        /// Field path.
        field: String,
        /// Why it failed.
        reason: String,
    },
    /// A joint mounting or limit is invalid (not a unit vector, along the lock, an angle
    /// out of range, a limit without its neutral direction).
    #[error("{field}: {problem}")]
    Joint {
        /// Field path, e.g. `legs[2].base_joint.first_axis`.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// Two attachment points coincide.
    #[error("{field}: points {first} and {second} coincide (distance {distance:e} m)")]
    DuplicatePoint {
        /// `base_points` or `platform_points`.
        field: String,
        /// 1-based index of the first point.
        first: usize,
        /// 1-based index of the second point.
        second: usize,
        /// Their distance.
        distance: f64,
    },
}

pub(crate) fn check_finite(field: &str, values: &[f64]) -> Result<(), RobotError> {
    for (k, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            let field = if values.len() > 1 {
                format!("{field}[{k}]")
            } else {
                field.to_string()
            };
            return Err(RobotError::NonFinite { field, value: v });
        }
    }
    Ok(())
}

/// An intermediate result that must be finite.
pub(crate) fn finite_result(v: &Vector6<f64>, what: &'static str) -> Result<(), DynamicsError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::OutOfRange { what })
    }
}
