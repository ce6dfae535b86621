//! `search.continuation`: refine the basins on the task with a relaxed force limit, then
//! refine the lowest of those points again on the task itself.
//!
//! Where the best paths pass close to poses whose static forces exceed `f_max` (on
//! `time-optimal`, near the singularity that the straight start–goal line crosses), the
//! feasible part of their class is a thin sheet beside a cliff of the penalty, and a
//! refinement from outside it rarely lands on it. With `f_max` raised by
//! `f_max_factor` the class is wide, and its relaxed optimum lies just beside the
//! feasible sheet (docs/planner.md, "Continuation from a relaxed force limit"). A short
//! run on the task itself then only has to step onto it, which the penalty of a path
//! with no timing guides (`timing/relaxation.rs`). With `swarm_f_max_factor` the swarms
//! that find the basins price a relaxed limit too (`plan/global.rs`): where the swarms'
//! bests under the task's limit all lie outside the fast class, no refinement from them
//! reaches it (docs/planner.md, "Relaxed swarms").

use serde::{Deserialize, Serialize};

use crate::task::{TaskError, invalid};

/// Largest accepted `search.continuation.f_max_factor`.
pub const MAX_F_MAX_FACTOR: f64 = 10.0;

/// Default `search.continuation.runs`.
pub const DEFAULT_CONTINUATION_RUNS: usize = 4;

/// Default `search.continuation.sigma`.
pub const DEFAULT_CONTINUATION_SIGMA: f64 = 0.01;

/// `search.continuation` (absent = off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// Factor on `limits.f_max` of the first stage: every basin and step is refined on
    /// the task with `f_max · f_max_factor` (a drive's envelope and rating are not
    /// relaxed). In `(1, MAX_F_MAX_FACTOR]`.
    pub f_max_factor: f64,
    /// The lowest relaxed points (by their relaxed pseudo-cost; ties: the earlier run)
    /// refined again on the task itself. In `1..=MAX_BASINS`; default
    /// [`DEFAULT_CONTINUATION_RUNS`].
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Evaluations of each second run; absent = `refine.evaluations`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<u64>,
    /// Initial step of each second run, a fraction of every box width; in `(0, 1]`;
    /// default [`DEFAULT_CONTINUATION_SIGMA`].
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// Factor on `limits.f_max` for the swarms of the global stage (every swarm:
    /// `search.starts`, `search.restarts`), whose bests are the basins; absent = the
    /// swarms price the task itself. In `(1, MAX_F_MAX_FACTOR]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swarm_f_max_factor: Option<f64>,
}

fn default_runs() -> usize {
    DEFAULT_CONTINUATION_RUNS
}

fn default_sigma() -> f64 {
    DEFAULT_CONTINUATION_SIGMA
}

impl ContinuationSpec {
    /// Check the fields, naming the first bad one; `refine_on`: whether the refinement
    /// it belongs to runs.
    ///
    /// # Errors
    /// [`TaskError::Invalid`] naming `search.continuation.<field>` (or
    /// `search.continuation` when the refinement is off).
    pub(crate) fn validate(&self, refine_on: bool) -> Result<(), TaskError> {
        let field = |f: &str| format!("search.continuation.{f}");
        let factors = std::iter::once(("f_max_factor", self.f_max_factor))
            .chain(self.swarm_f_max_factor.map(|k| ("swarm_f_max_factor", k)));
        for (name, k) in factors {
            if !(k > 1.0 && k <= MAX_F_MAX_FACTOR) {
                return Err(invalid(
                    &field(name),
                    format!(
                        "must be in (1, {MAX_F_MAX_FACTOR}] (a factor on limits.f_max), got {k}"
                    ),
                ));
            }
        }
        if !(1..=crate::task::MAX_BASINS).contains(&self.runs) {
            return Err(invalid(
                &field("runs"),
                format!(
                    "must be in 1..={} (each is a refinement run of its own), got {}",
                    crate::task::MAX_BASINS,
                    self.runs
                ),
            ));
        }
        if self.evaluations == Some(0) {
            return Err(invalid(&field("evaluations"), "must be at least 1, got 0"));
        }
        if !(self.sigma > 0.0 && self.sigma <= 1.0) {
            return Err(invalid(
                &field("sigma"),
                format!(
                    "must be in (0, 1] (a fraction of each box width), got {}",
                    self.sigma
                ),
            ));
        }
        if !refine_on {
            return Err(invalid(
                "search.continuation",
                "a stage of the refinement, which is off (\"refine\": false)",
            ));
        }
        Ok(())
    }

    /// Evaluations of the second stage (for the work estimate), given the refinement's
    /// own per run.
    pub(crate) fn budget(&self, refine_evaluations: u64) -> f64 {
        (self.runs as f64) * self.evaluations.unwrap_or(refine_evaluations) as f64
    }
}

/// The indices of the `n` lowest of `costs` (ties: the earlier), lowest first.
pub(super) fn lowest(costs: &[f64], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    order.truncate(n);
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lowest_come_first_and_ties_keep_the_earlier() {
        assert_eq!(lowest(&[3.0, 1.0, 2.0, 1.0], 3), [1, 3, 2]);
        assert_eq!(lowest(&[3.0, 1.0], 5), [1, 0]);
        assert_eq!(lowest(&[f64::NAN, 1.0], 1), [1]);
    }
}
