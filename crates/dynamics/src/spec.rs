//! The robot file's description types (what `serde` reads and writes), before
//! validation: [`RobotSpec`] and its parts, the joint mountings and limits, the leg-spin
//! model, and the reader of an inertia that says what shape it got.
//!
//! Architecture Invariant: the spec types know nothing of validation or of the resolved
//! robot; they import only the JSON readers (`json`). Every serde-facing type of the
//! robot file (but the actuator crate's `ActuatorSpec`) is here.

use nalgebra::{Matrix3, Vector3};
use std::borrow::Cow;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};

use crate::json::{exact, exact_points};

/// An inertia tensor in a file: either the diagonal `[Ixx, Iyy, Izz]` or a full 3×3 matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "serde_json::Value")]
pub enum InertiaSpec {
    /// Principal moments `[Ixx, Iyy, Izz]`, kg·m².
    Diagonal([f64; 3]),
    /// Full symmetric matrix, row-major, kg·m².
    Full([[f64; 3]; 3]),
}

/// `[Ixx, Iyy, Izz]` or a 3×3 matrix, as [`InertiaSpec`]'s `TryFrom<Value>` reads.
impl JsonSchema for InertiaSpec {
    fn schema_name() -> Cow<'static, str> {
        "InertiaSpec".into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "Principal moments [Ixx, Iyy, Izz] or a full symmetric 3×3 matrix (rows), kg·m².",
            "anyOf": [
                generator.subschema_for::<[f64; 3]>(),
                generator.subschema_for::<[[f64; 3]; 3]>(),
            ],
        })
    }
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of gravity, B frame, kg·m².
    pub inertia: InertiaSpec,
}

/// The lower (fixed) segment of a leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity from the base (universal) joint, leg frame, m.
    #[serde(deserialize_with = "exact")]
    #[schemars(with = "[f64; 3]")]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UpperSegmentSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity from the segment's own origin `A_i2`, leg frame, m.
    #[serde(deserialize_with = "exact")]
    #[schemars(with = "[f64; 3]")]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Optional human-readable name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Base joint centres `a_i` in the N frame, m (six).
    #[serde(deserialize_with = "exact_points")]
    #[schemars(with = "Vec<[f64; 3]>")]
    pub base_points: Vec<[f64; 3]>,
    /// Platform joint centres `b_i` in the B frame (origin at the platform's centre of
    /// gravity), m (six).
    #[serde(deserialize_with = "exact_points")]
    #[schemars(with = "Vec<[f64; 3]>")]
    pub platform_points: Vec<[f64; 3]>,
    /// The moving platform.
    pub platform: PlatformSpec,
    /// The six legs.
    pub legs: Vec<LegSpec>,
    /// Gravity vector in the N frame, m/s².
    #[serde(deserialize_with = "exact")]
    #[schemars(with = "[f64; 3]")]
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

/// How the legs' rotation about their own axes is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LegSpin {
    /// Exact: each leg frame `R_i = Rz(α) Ry(β)` of the universal joint turns with its
    /// true angular velocity, which has a spin `σ = −sin β · α̇` about the leg axis. The
    /// model is then an exact multibody model of the 13 bodies.
    #[default]
    UniversalJoint,
    /// The chapter's Eq. 7: the spin is set to zero (`ω_iᵀ s_i = 0`) in the legs'
    /// angular velocities and their derivatives. An approximation; see `docs/dynamics.md`.
    Neglected,
}

impl LegSpin {
    /// Whether this is the exact model (the default; robot files may leave it out).
    pub fn is_universal_joint(&self) -> bool {
        *self == LegSpin::UniversalJoint
    }
}

/// The base universal joint of a leg in a robot file (every key optional).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseJointSpec {
    /// Unit vector in N: the joint's fixed first axis. Default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_axis: Option<[f64; 3]>,
    /// Unit vector in N: the leg's direction (base joint → platform joint) at zero bend;
    /// not along the first axis. Needed by the limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutral: Option<[f64; 3]>,
    /// Largest angle between the leg and `neutral`, rad, in (0, π).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_bend: Option<f64>,
    /// Largest `|Δα|`, `|Δβ|` of the joint's two angles from their values at `neutral`
    /// (about the first axis, about the second axis), rad, each in (0, π).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_angles: Option<[f64; 2]>,
}

/// The platform spherical joint of a leg in a robot file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlatformJointSpec {
    /// Unit vector in B: the leg's direction (base → platform joint) seen in the platform
    /// frame at zero cone angle. Needed by `max_cone`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutral: Option<[f64; 3]>,
    /// Largest angle between `R_Bᵀ u_i` and `neutral`, rad, in (0, π).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_cone: Option<f64>,
}

fn shape(v: &serde_json::Value) -> String {
    use serde_json::Value;
    match v {
        Value::Null => "null".into(),
        Value::Bool(_) => "a boolean".into(),
        Value::Number(_) => "a single number".into(),
        Value::String(_) => "a string".into(),
        Value::Object(_) => "an object".into(),
        Value::Array(rows) if rows.iter().all(Value::is_number) => {
            format!("a list of {} numbers", rows.len())
        }
        Value::Array(rows) if rows.iter().all(Value::is_array) => {
            let lens: Vec<usize> = rows
                .iter()
                .map(|r| r.as_array().map_or(0, Vec::len))
                .collect();
            if lens.iter().all(|&l| l == lens[0]) && !lens.is_empty() {
                format!("a {}×{} matrix", rows.len(), lens[0])
            } else {
                format!("rows of lengths {lens:?}")
            }
        }
        Value::Array(_) => "a list mixing numbers and other values".into(),
    }
}

impl TryFrom<serde_json::Value> for InertiaSpec {
    type Error = String;

    fn try_from(v: serde_json::Value) -> Result<Self, String> {
        let numbers = |row: &serde_json::Value| -> Option<[f64; 3]> {
            let row = row.as_array()?;
            let r: Vec<f64> = row
                .iter()
                .map(serde_json::Value::as_f64)
                .collect::<Option<_>>()?;
            r.try_into().ok()
        };
        if let Some(d) = numbers(&v) {
            return Ok(InertiaSpec::Diagonal(d));
        }
        if let Some(rows) = v.as_array().filter(|r| r.len() == 3) {
            if let Some(m) = rows.iter().map(numbers).collect::<Option<Vec<_>>>() {
                return Ok(InertiaSpec::Full([m[0], m[1], m[2]]));
            }
        }
        Err(format!(
            "inertia must be the principal moments [Ixx, Iyy, Izz] or a 3×3 matrix \
             [[..], [..], [..]], got {}",
            shape(&v)
        ))
    }
}
