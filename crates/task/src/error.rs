//! [`TaskError`]: a problem of a task file, naming the field.
//!
//! Architecture Invariant: the bottom of the crate; it imports nothing of it.

/// A task file problem, naming the field.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// The file could not be read.
    #[error("cannot read task file {path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Malformed JSON, unknown or missing field, wrong type.
    #[error("task JSON: {0}")]
    Parse(#[from] serde_json::Error),
    /// As [`TaskError::Parse`], at a known place in the file.
    #[error("task JSON, `{path}`: {source}")]
    ParseAt {
        /// Where, e.g. `optimizer.particles`.
        path: String,
        /// The problem.
        source: serde_json::Error,
    },
    /// A field has an invalid value.
    #[error("task field `{field}`: {problem}")]
    Invalid {
        /// Field path.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// The robot file named by `robot` failed to load.
    #[error("task field `robot` ({path}): {source}")]
    Robot {
        /// Resolved path.
        path: String,
        /// Cause.
        source: dynamics::RobotError,
    },
}

/// [`TaskError::Invalid`] of `field` with `problem`.
pub fn invalid(field: &str, problem: impl Into<String>) -> TaskError {
    TaskError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

/// A count of runs (basins, swarms) `field` must be in `1..=max`.
pub(crate) fn count_within(field: &str, v: usize, max: usize) -> Result<(), TaskError> {
    if (1..=max).contains(&v) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be between 1 and {max}, got {v}"),
        ))
    }
}
