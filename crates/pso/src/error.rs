//! Error type of the crate.

use std::convert::Infallible;

/// Everything that can go wrong when setting up or running the swarm.
///
/// `E` is the objective's error type ([`Objective::Error`](crate::Objective::Error));
/// errors that cannot involve the objective (settings and bounds validation)
/// use the default `E = Infallible` and can be converted with
/// [`PsoError::with_objective_error`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PsoError<E = Infallible> {
    /// A field of [`Settings`](crate::Settings) has an unusable value.
    #[error("invalid setting `{setting}`: {problem}")]
    InvalidSetting {
        /// Name of the offending setting, e.g. `"particles"` or `"stall.tolerance"`.
        setting: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The search box is unusable.
    #[error("invalid bounds{}: {problem}", dimension.map(|d| format!(" (dimension {d})")).unwrap_or_default())]
    InvalidBounds {
        /// The offending dimension, if the problem is specific to one.
        dimension: Option<usize>,
        /// What is wrong with it.
        problem: String,
    },
    /// An initial guess handed to [`Solver::initial_guess`](crate::Solver::initial_guess) is unusable.
    #[error("invalid initial guess #{index}: {problem}")]
    InvalidGuess {
        /// Index of the guess in the order it was added.
        index: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The objective returned an error; the run was aborted.
    #[error("objective function failed")]
    Objective(#[source] E),
}

impl PsoError<Infallible> {
    /// Re-types a validation error so that it can be returned where a
    /// `PsoError<E>` for some objective error `E` is expected.
    pub fn with_objective_error<E>(self) -> PsoError<E> {
        match self {
            PsoError::InvalidSetting { setting, problem } => {
                PsoError::InvalidSetting { setting, problem }
            }
            PsoError::InvalidBounds { dimension, problem } => {
                PsoError::InvalidBounds { dimension, problem }
            }
            PsoError::InvalidGuess { index, problem } => PsoError::InvalidGuess { index, problem },
            PsoError::Objective(never) => match never {},
        }
    }
}
