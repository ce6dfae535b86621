//! The JSON Schema of the robot file, generated from the serde types of [`RobotSpec`]
//! ([`robot_schema`]); `cargo xtask schema` writes it to `data/schema/robot.schema.json`.
//!
//! The fields that serde reads by hand (the exact-length vectors, the inertia of either
//! shape) say their schema next to their reader. Checks beyond the JSON types (six legs,
//! positive masses, unit axes) are the robot's validation, not the schema's.

use crate::spec::RobotSpec;

/// The robot file's JSON Schema (draft 2020-12), as written to
/// `data/schema/robot.schema.json`.
pub fn robot_schema() -> serde_json::Value {
    schemars::schema_for!(RobotSpec).to_value()
}
