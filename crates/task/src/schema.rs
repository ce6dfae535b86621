//! The JSON Schema of the task file, generated from the serde types ([`schema`]); `cargo
//! xtask schema` writes it to `data/schema/task.schema.json` for editors and other tools.
//!
//! The types derive `schemars::JsonSchema` beside `Deserialize`, with the serde attributes
//! read by both; the fields and sections that serde reads by hand (`start`, `goal`,
//! `penalty.weights`, `optimizer`, `refine`, `timing`) say their schema next to their
//! reader, so the schema accepts what the reader accepts. Checks of values beyond their
//! JSON type (finite, positive, in range) are [`Task::validate`]'s, not the schema's.

use crate::task::Task;

/// The task file's JSON Schema (draft 2020-12), as written to
/// `data/schema/task.schema.json`.
pub fn schema() -> serde_json::Value {
    schemars::schema_for!(Task).to_value()
}
