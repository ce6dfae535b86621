//! `cargo xtask schema [--check]`: write the JSON Schemas of the task file and the robot
//! file (`data/schema/task.schema.json`, `data/schema/robot.schema.json`) from the serde
//! types ([`task::schema`], [`dynamics::robot_schema`]); with `--check`, write nothing and
//! fail when a committed schema differs from the generated one (CI).

use std::process::ExitCode;

use anyhow::{Context, Result};

use crate::paths::workspace_root;

/// A schema's generator.
type Generator = fn() -> serde_json::Value;

/// The schema files, workspace-relative, and their generators.
const SCHEMAS: [(&str, Generator); 2] = [
    ("data/schema/task.schema.json", task::schema),
    ("data/schema/robot.schema.json", dynamics::robot_schema),
];

/// A schema as the file holds it: pretty JSON with a trailing newline.
fn text(schema: &serde_json::Value) -> Result<String> {
    Ok(serde_json::to_string_pretty(schema)? + "\n")
}

/// Write the schemas, or with `check` compare them with the files.
pub(crate) fn run(check: bool) -> Result<ExitCode> {
    let root = workspace_root();
    let mut stale = Vec::new();
    for (file, generate) in SCHEMAS {
        let path = root.join(file);
        let want = text(&generate())?;
        let current = std::fs::read_to_string(&path).ok();
        if current.as_deref() == Some(want.as_str()) {
            println!("{file} is up to date");
        } else if check {
            stale.push((file, current.is_some()));
        } else {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            std::fs::write(&path, want).with_context(|| format!("writing {}", path.display()))?;
            println!("wrote {file}");
        }
    }
    for (file, exists) in &stale {
        eprintln!(
            "check FAILED: {file} {} the schema the types generate; run `cargo xtask schema` \
             and commit it",
            if *exists {
                "differs from"
            } else {
                "is missing, expected"
            }
        );
    }
    Ok(if stale.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
