//! The crate's error types and the checks that make them: [`DynamicsError`] of
//! kinematics and dynamics evaluation, [`ForwardKinematicsError`] of the forward
//! kinematics (leg lengths to pose), [`RobotError`] of reading and validating a robot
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

/// Errors of [`Robot::forward_kinematics`](crate::Robot::forward_kinematics): bad
/// input (named), or no solution on the seed's branch.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ForwardKinematicsError {
    /// Not six leg lengths.
    #[error("lengths: expected 6 leg lengths l1..l6, got {got}")]
    WrongCount {
        /// How many were given.
        got: usize,
    },
    /// A leg length is NaN or infinite.
    #[error("lengths: leg {leg}: length {value} is not finite")]
    NonFiniteLength {
        /// Leg index, 1-based as in the chapter.
        leg: usize,
        /// The value.
        value: f64,
    },
    /// A leg length is zero or negative.
    #[error("lengths: leg {leg}: length must be positive, got {value} m")]
    NonPositiveLength {
        /// Leg index, 1-based.
        leg: usize,
        /// The value, m.
        value: f64,
    },
    /// A coordinate of the seed pose is NaN or infinite.
    #[error("near: {coordinate} = {value} is not finite")]
    NonFiniteSeed {
        /// `px`, `py`, `pz`, `psi`, `theta` or `phi`.
        coordinate: &'static str,
        /// The value.
        value: f64,
    },
    /// `Jacob` is singular at the seed, so the seed names no branch (no `det` sign).
    #[error(
        "near: the seed pose {pose:?} is at a singularity (det(Jacob) = {det:e}, pivot ratio {rcond:e} below {threshold:e}): it names no branch; move it off the singularity"
    )]
    SingularSeed {
        /// `det(Jacob)` at the seed.
        det: f64,
        /// Smallest over largest LU pivot of `Jacob` at the seed.
        rcond: f64,
        /// The threshold it fell below.
        threshold: f64,
        /// The seed `[px, py, pz, ψ, θ, φ]`.
        pose: [f64; 6],
    },
    /// Newton did not bring the leg-length residual below the tolerance: the iteration
    /// cap was reached, or no step along the Newton direction reduced the residual (the
    /// lengths are not reachable near the seed, e.g. just past a singularity).
    #[error(
        "forward kinematics did not converge after {iterations} iterations ({why}; {progress} of the way from the seed's lengths): largest leg-length residual {residual:e} m (tolerance {tolerance:e} m) at pose {pose:?}; the lengths may be unreachable near the seed (past a singularity or the workspace's edge), or the seed too far"
    )]
    NoConvergence {
        /// Newton iterations done.
        iterations: usize,
        /// `max_i |l_i(pose) − l_i|` at the last iterate, m.
        residual: f64,
        /// The tolerance it did not reach, m.
        tolerance: f64,
        /// Why it stopped: the iteration cap, a failed line search, a singular Newton
        /// matrix, or the continuation stalled.
        why: &'static str,
        /// How far the continuation got from the seed's lengths (0) to the target (1).
        progress: f64,
        /// The last iterate `[px, py, pz, ψ, θ, φ]`.
        pose: [f64; 6],
    },
    /// Newton converged to a pose whose `det(Jacob)` has the other sign than at the seed:
    /// another assembly mode, not the seed's branch. Under the continuation (the default)
    /// such a solve is retried in shorter steps, and a walk that cannot avoid it ends in
    /// [`ForwardKinematicsError::NoConvergence`].
    #[error(
        "forward kinematics left the seed's branch: det(Jacob) = {det:e} at the solution {pose:?}, {seed_det:e} at the seed; choose a seed on the wanted side of the singularity"
    )]
    BranchChange {
        /// `det(Jacob)` at the seed.
        seed_det: f64,
        /// `det(Jacob)` at the solution.
        det: f64,
        /// The solution `[px, py, pz, ψ, θ, φ]`.
        pose: [f64; 6],
    },
    /// Newton converged to a pose at a singularity (pivot ratio of `Jacob` below the
    /// threshold): its branch is undecided and its pose ill-determined by the lengths.
    #[error(
        "forward kinematics converged to a singular pose {pose:?} (det(Jacob) = {det:e}, pivot ratio {rcond:e} below {threshold:e}): the lengths are on the singularity, the pose is not determined by them"
    )]
    SingularSolution {
        /// `det(Jacob)` at the solution.
        det: f64,
        /// Smallest over largest LU pivot of `Jacob` at the solution.
        rcond: f64,
        /// The threshold it fell below.
        threshold: f64,
        /// The solution `[px, py, pz, ψ, θ, φ]`.
        pose: [f64; 6],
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
