//! One runner for every stage of a plan: the [`Stage`] trait and the [`Runner`] that owns
//! the stop flag and the progress observer, so that each stage is started, reported and
//! cut short by the same rule.
//!
//! **Invariants.**
//! - A stage never reads the stop flag or calls the progress observer itself: it asks the
//!   runner ([`Runner::stopped`], [`Runner::report`]).
//! - The runner starts no stage once the flag is set, and returns `None` for a stage that
//!   ran while it was set: a plan cut short is not a plan. With the flag never set,
//!   running the stages through the runner gives the result of calling them in order,
//!   bit for bit (the runner evaluates nothing).
//! - Every stage is reported when it starts ([`Progress::stage`]), so a progress bar shows
//!   where a long plan is after the swarm, too.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

/// The stages of a plan, in the order the pipeline runs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum StageName {
    /// The swarms and the local refinement of their best (`search::global`).
    Global,
    /// The constraint-point rounds (`search::rounds`).
    Rounds,
    /// The global stage again with the rounds' points priced, after infeasible rounds.
    GlobalRestart,
    /// The rounds from the swarm's other distinct optima, after infeasible rounds.
    BasinFallback,
    /// The rounds from a cheaper distinct optimum, after feasible rounds.
    CheaperBasin,
    /// `search.polish`: refinement passes after the rounds.
    Polish,
    /// The final timing of the decision and its dense check.
    FinalTiming,
}

impl StageName {
    /// The stage's name as a progress bar shows it.
    pub fn as_str(self) -> &'static str {
        match self {
            StageName::Global => "global",
            StageName::Rounds => "rounds",
            StageName::GlobalRestart => "global-restart",
            StageName::BasinFallback => "basin-fallback",
            StageName::CheaperBasin => "cheaper-basin",
            StageName::Polish => "polish",
            StageName::FinalTiming => "final-timing",
        }
    }
}

impl std::fmt::Display for StageName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Progress of a plan, for a progress bar: reported once per swarm iteration of the
/// global stage and once at the start of every stage.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// The stage running.
    pub stage: StageName,
    /// Iteration of the main swarm (0 = initial swarm); after the global stage, its last.
    pub iteration: usize,
    /// Maximum iterations.
    pub max_iterations: usize,
    /// Best pseudo-cost of the main swarm so far (under
    /// `search.continuation.swarm_f_max_factor` priced with the swarms' relaxed `f_max`).
    pub best: f64,
    /// Whether that best path has no penalty at the Simpson nodes (of the task itself,
    /// also under a relaxed swarm).
    pub feasible: bool,
    /// Evaluations of the main swarm so far.
    pub evaluations: u64,
}

/// A stage of a plan: one step of the pipeline, run by a [`Runner`].
pub(crate) trait Stage {
    /// What the stage hands to the next one.
    type Output;
    /// Its name in [`Progress`].
    fn name(&self) -> StageName;
    /// Run it; a stage that runs long (the swarms) polls [`Runner::stopped`] and reports
    /// through [`Runner::report`].
    ///
    /// # Errors
    /// [`pso::PsoError`] for invalid optimiser settings.
    fn run(self, runner: &mut Runner<'_>) -> Result<Self::Output, pso::PsoError>;
}

/// Runs the stages of one plan: owns the stop flag and the progress observer.
pub(crate) struct Runner<'a> {
    stop: &'a AtomicBool,
    observer: &'a mut dyn FnMut(&Progress),
    last: Progress,
}

impl<'a> Runner<'a> {
    /// A runner that reports to `observer` and stops when `stop` is set; `max_iterations`
    /// of the main swarm for the progress reports.
    pub(crate) fn new(
        stop: &'a AtomicBool,
        observer: &'a mut dyn FnMut(&Progress),
        max_iterations: usize,
    ) -> Self {
        Runner {
            stop,
            observer,
            last: Progress {
                stage: StageName::Global,
                iteration: 0,
                max_iterations,
                best: f64::INFINITY,
                feasible: false,
                evaluations: 0,
            },
        }
    }

    /// Whether the plan is to stop.
    pub(crate) fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The stop flag, for an optimiser that polls it between its own steps.
    pub(crate) fn stop_flag(&self) -> &'a AtomicBool {
        self.stop
    }

    /// Update the progress of the running stage and report it.
    pub(crate) fn report(&mut self, update: impl FnOnce(&mut Progress)) {
        update(&mut self.last);
        (self.observer)(&self.last);
    }

    /// Run `stage` unless the plan is stopped: `None` when it is stopped before the stage
    /// or while it ran.
    ///
    /// # Errors
    /// The stage's.
    pub(crate) fn run<S: Stage>(&mut self, stage: S) -> Result<Option<S::Output>, pso::PsoError> {
        if self.stopped() {
            return Ok(None);
        }
        let name = stage.name();
        self.report(|p| p.stage = name);
        let out = stage.run(self)?;
        Ok((!self.stopped()).then_some(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stage that records that it ran and sets the stop flag when told to.
    struct Probe<'s> {
        name: StageName,
        ran: &'s mut Vec<StageName>,
        stop_after: Option<&'s AtomicBool>,
    }

    impl Stage for Probe<'_> {
        type Output = StageName;
        fn name(&self) -> StageName {
            self.name
        }
        fn run(self, runner: &mut Runner<'_>) -> Result<StageName, pso::PsoError> {
            self.ran.push(self.name);
            runner.report(|p| p.iteration += 1);
            if let Some(flag) = self.stop_after {
                flag.store(true, Ordering::Relaxed);
            }
            Ok(self.name)
        }
    }

    #[test]
    fn every_stage_is_reported_when_it_starts_and_its_output_passed_on() {
        let stop = AtomicBool::new(false);
        let mut seen = Vec::new();
        let mut observer = |p: &Progress| seen.push((p.stage, p.iteration));
        let mut ran = Vec::new();
        let mut runner = Runner::new(&stop, &mut observer, 10);
        for name in [StageName::Global, StageName::Rounds, StageName::FinalTiming] {
            let out = runner.run(Probe {
                name,
                ran: &mut ran,
                stop_after: None,
            });
            assert_eq!(out.unwrap(), Some(name));
        }
        assert_eq!(
            ran,
            [StageName::Global, StageName::Rounds, StageName::FinalTiming]
        );
        // Start report, then the stage's own report, per stage; the iteration carries on.
        assert_eq!(
            seen,
            [
                (StageName::Global, 0),
                (StageName::Global, 1),
                (StageName::Rounds, 1),
                (StageName::Rounds, 2),
                (StageName::FinalTiming, 2),
                (StageName::FinalTiming, 3),
            ]
        );
    }

    #[test]
    fn a_stop_during_a_stage_discards_it_and_starts_no_other() {
        let stop = AtomicBool::new(false);
        let mut observer = |_: &Progress| {};
        let mut ran = Vec::new();
        let mut runner = Runner::new(&stop, &mut observer, 10);
        let first = runner.run(Probe {
            name: StageName::Global,
            ran: &mut ran,
            stop_after: Some(&stop),
        });
        assert_eq!(
            first.unwrap(),
            None,
            "the stage that saw the stop is discarded"
        );
        let second = runner.run(Probe {
            name: StageName::Rounds,
            ran: &mut ran,
            stop_after: None,
        });
        assert_eq!(second.unwrap(), None);
        assert_eq!(ran, [StageName::Global], "no stage starts once stopped");
        assert!(runner.stopped());
    }
}
