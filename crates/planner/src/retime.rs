//! Time-optimal re-timing of a planned path (issue 10): the path `x(s)`, `s ∈ [0, 1]`,
//! of a decision vector, timed as fast as the leg-rate, leg-acceleration and
//! actuator-force limits allow by the generic `topp` crate, then sampled uniformly in
//! time and dense-checked.
//!
//! Along a fixed path `ẋ = x'(s)·ṡ`, `ẍ = x'(s)·s̈ + x''(s)·ṡ²`, and the inverse dynamics
//! are affine in `ẍ` and quadratic in `ẋ`, so every leg force is
//! `f(s, ṡ, s̈) = a(s)·s̈ + b(s)·ṡ² + c(s)`. The three coefficients come exactly from
//! three calls of [`dynamics::Robot::inverse_dynamics`]: `c` at `(ṡ, s̈) = (0, 0)`,
//! `a + c` at `(0, 1)` and `b + c` at `(1, 0)`. The same calls give `l'(s)` (the leg rates
//! at `ṡ = 1`) and `l''(s)` (the leg accelerations at `(1, 0)`), so
//! `l̇ = l'·ṡ` and `l̈ = l'·s̈ + l''·ṡ²`.
//!
//! Files, bottom to top: `types` (options and results), `mixed` (the mixed cost's DP),
//! `sampling`, `smooth`, `jerk`, `rms_dp`, `report`, `solve` ([`retime`]), `summary`
//! (`summary.json` of a plan and of a re-timing), `final_plan` (the planner's final
//! timing of a decision under each `timing` option).

pub(crate) mod final_plan;
pub(crate) mod jerk;
pub(crate) mod mixed;
pub(crate) mod report;
pub(crate) mod rms_dp;
#[cfg(test)]
mod rms_tests;
pub(crate) mod sampling;
pub(crate) mod smooth;
pub(crate) mod solve;
pub(crate) mod summary;
#[cfg(test)]
pub(crate) mod tests;
pub(crate) mod types;

pub use crate::base::error::RetimeError;
pub use jerk::{JERK_EXTRA_MARGIN, JERK_MARGIN, JerkReport, MAX_JERK};
pub use report::{TimingCandidate, TimingReport};
pub use sampling::{check_intervals, sample_uniform};
pub use solve::retime;
pub use summary::{PlanSummary, PlanSummaryError, RetimeSummary};
pub use types::{
    DEFAULT_RETIME_MARGIN, IntervalCheck, MAX_RETIME_GRID, MAX_RETIME_ROWS, RetimeOptions, Retimed,
    SmoothReport, ThermalReport,
};
