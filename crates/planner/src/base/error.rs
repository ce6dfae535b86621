//! The planner's error types: a task or robot that cannot be planned ([`PlanError`]),
//! a path that cannot be re-timed ([`RetimeError`]).

use task::TaskError;

/// Errors of planning.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The task is invalid (names the field).
    #[error(transparent)]
    Task(#[from] TaskError),
}

/// Why a path cannot be re-timed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RetimeError {
    /// The path passes a pose where the inverse dynamics fail (singular `Jacob`).
    #[error("the path is singular at s = {s}: {source}")]
    Singular {
        /// Path parameter.
        s: f64,
        /// The failure.
        source: dynamics::DynamicsError,
    },
    /// No timing exists (or the options are invalid); the message names the grid point
    /// and the leg limit.
    #[error("{0}")]
    Timing(String),
    /// Invalid options.
    #[error("{field}: {problem}")]
    Invalid {
        /// Option.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
}
