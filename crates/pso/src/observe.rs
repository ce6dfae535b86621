//! Progress reporting: per-iteration observer and recorded history, and the result.

use std::time::Duration;

use serde::{Deserialize, Serialize};

/// Snapshot handed to an [`Observer`] after the initial evaluation
/// (`iteration == 0`) and after every iteration.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct IterationInfo<'a> {
    /// Iterations completed (0 = only the initial swarm evaluated).
    pub iteration: usize,
    /// Objective evaluations so far.
    pub evaluations: u64,
    /// Best cost found so far (`+∞` while no finite cost was seen; never NaN).
    pub best_cost: f64,
    /// Position of the best cost.
    pub best_position: &'a [f64],
    /// Wall time since the start of the run.
    pub elapsed: Duration,
}

/// Whether the run should go on after an observer call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep going.
    Continue,
    /// Stop after this iteration with [`StopReason::Observer`].
    Stop,
}

/// Receives an [`IterationInfo`] per iteration, e.g. to draw a progress bar or
/// to cancel a run. The library itself never prints.
///
/// Any `FnMut(&IterationInfo<'_>)` closure is an observer that never stops
/// the run; wrap a closure returning [`Control`] in [`ControlFn`] to be able to.
pub trait Observer {
    /// Called after the initial evaluation and after each iteration.
    fn observe(&mut self, info: &IterationInfo<'_>) -> Control;
}

impl<F> Observer for F
where
    F: FnMut(&IterationInfo<'_>),
{
    fn observe(&mut self, info: &IterationInfo<'_>) -> Control {
        self(info);
        Control::Continue
    }
}

/// Adapter for an observer closure that may stop the run.
#[derive(Clone, Copy, Debug)]
pub struct ControlFn<F>(pub F);

impl<F> Observer for ControlFn<F>
where
    F: FnMut(&IterationInfo<'_>) -> Control,
{
    fn observe(&mut self, info: &IterationInfo<'_>) -> Control {
        (self.0)(info)
    }
}

/// The do-nothing observer.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    #[inline]
    fn observe(&mut self, _info: &IterationInfo<'_>) -> Control {
        Control::Continue
    }
}

/// One line of the recorded history (see [`Settings::record_history`](crate::Settings::record_history)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryEntry {
    /// Iterations completed (0 = initial swarm).
    pub iteration: usize,
    /// Objective evaluations so far.
    pub evaluations: u64,
    /// Best cost so far.
    pub best_cost: f64,
}

/// Which rule ended the run. When several fire in the same iteration, the
/// first in declaration order is reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The best cost reached [`Settings::target_cost`](crate::Settings::target_cost).
    TargetCost,
    /// [`Settings::max_evaluations`](crate::Settings::max_evaluations) were used up.
    MaxEvaluations,
    /// [`Settings::max_iterations`](crate::Settings::max_iterations) were done.
    MaxIterations,
    /// [`Settings::stall`](crate::Settings::stall) fired.
    Stall,
    /// [`Settings::chapter_stop`](crate::Settings::chapter_stop) fired.
    ChapterRule,
    /// The observer returned [`Control::Stop`].
    Observer,
}

/// A particle's best position and its cost ([`PsoResult::personal_bests`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PersonalBest {
    /// The best position the particle visited (inside the bounds).
    pub position: Vec<f64>,
    /// Its cost (`+∞` for a non-finite one, never NaN).
    pub cost: f64,
}

/// Outcome of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PsoResult {
    /// Best position found (inside the bounds).
    pub best_position: Vec<f64>,
    /// Its cost; `+∞` if the objective never returned a finite cost, never NaN.
    pub best_cost: f64,
    /// Iterations done after the initial evaluation.
    pub iterations: usize,
    /// Objective evaluations, including the initial swarm.
    pub evaluations: u64,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// Per-iteration history, starting with the initial swarm, if requested.
    pub history: Option<Vec<HistoryEntry>>,
    /// Every particle's best position and its cost at the end of the run, in particle
    /// order (the global best is one of them), e.g. to refine several distinct optima
    /// rather than the best one only.
    pub personal_bests: Vec<PersonalBest>,
    /// The archive of distinct good points visited during the run, cheapest first
    /// ([`Settings::archive`](crate::Settings::archive); empty when it is off). Its first
    /// point is the best one.
    pub archive: Vec<PersonalBest>,
    /// Wall time of the run.
    pub elapsed: Duration,
}
