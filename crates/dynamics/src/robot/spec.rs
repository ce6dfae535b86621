//! The robot file's description types (what `serde` reads), before validation.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::LegSpin;
use crate::joints::{BaseJointSpec, PlatformJointSpec};

/// An inertia tensor in a file: either the diagonal `[Ixx, Iyy, Izz]` or a full 3×3 matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "serde_json::Value")]
pub enum InertiaSpec {
    /// Principal moments `[Ixx, Iyy, Izz]`, kg·m².
    Diagonal([f64; 3]),
    /// Full symmetric matrix, row-major, kg·m².
    Full([[f64; 3]; 3]),
}

impl InertiaSpec {
    pub(crate) fn matrix(&self) -> Matrix3<f64> {
        match self {
            InertiaSpec::Diagonal(d) => Matrix3::from_diagonal(&Vector3::from(*d)),
            InertiaSpec::Full(m) => Matrix3::from_fn(|r, c| m[r][c]),
        }
    }
}

/// The moving platform: mass (kg) and inertia about its centre of gravity in the B frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of gravity, B frame, kg·m².
    pub inertia: InertiaSpec,
}

/// The lower (fixed) segment of a leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity from the base (universal) joint, leg frame, m.
    #[serde(deserialize_with = "crate::json::exact")]
    pub com: [f64; 3],
    /// Inertia about its centre of gravity, leg frame, kg·m².
    pub inertia: InertiaSpec,
    /// Capsule radius for the leg-interference check, m; absent = not checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Length of the housing's capsule from the base joint, m; absent = up to the upper
    /// segment's origin (the stroke). Only used with `radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
}

/// The upper (sliding) segment of a leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpperSegmentSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity from the segment's own origin `A_i2`, leg frame, m.
    #[serde(deserialize_with = "crate::json::exact")]
    pub com: [f64; 3],
    /// Inertia about its centre of gravity, leg frame, kg·m².
    pub inertia: InertiaSpec,
    /// Constant length `l_i2` from `A_i2` to the platform joint `B_i`, m.
    pub length: f64,
    /// Capsule radius for the leg-interference check, m; absent = not checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// One leg in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegSpec {
    /// Lower segment (segment 1).
    pub lower: SegmentSpec,
    /// Upper segment (segment 2).
    pub upper: UpperSegmentSpec,
    /// Mounting and limits of the base universal joint (default: first axis `[0, 0, 1]`,
    /// no limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_joint: Option<BaseJointSpec>,
    /// Neutral direction and cone limit of the platform spherical joint (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_joint: Option<PlatformJointSpec>,
    /// This leg's actuator data, field by field over the shared `actuator` (see
    /// [`actuator::ActuatorSpec`]); absent = the shared one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<actuator::ActuatorSpec>,
}

/// A robot file, as written in JSON (see the README for the format).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Optional human-readable name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Base joint centres `a_i` in the N frame, m (six).
    #[serde(deserialize_with = "crate::json::exact_points")]
    pub base_points: Vec<[f64; 3]>,
    /// Platform joint centres `b_i` in the B frame (origin at the platform's centre of
    /// gravity), m (six).
    #[serde(deserialize_with = "crate::json::exact_points")]
    pub platform_points: Vec<[f64; 3]>,
    /// The moving platform.
    pub platform: PlatformSpec,
    /// The six legs.
    pub legs: Vec<LegSpec>,
    /// Gravity vector in the N frame, m/s².
    #[serde(deserialize_with = "crate::json::exact")]
    pub gravity: [f64; 3],
    /// How the legs' spin about their own axes is modelled; default
    /// `"universal_joint"` (exact), `"neglected"` is the chapter's Eq. 7.
    #[serde(default, skip_serializing_if = "LegSpin::is_universal_joint")]
    pub leg_spin: LegSpin,
    /// Actuator data shared by all legs (SI, at the leg; see [`actuator::ActuatorSpec`]);
    /// absent (and no `legs[i].actuator`) = the chapter's ideal force source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<actuator::ActuatorSpec>,
}
