//! The `timing` section of `summary.json`.

use serde::Serialize;

use crate::retime::types::ThermalReport;

use crate::base::trajectory::EvaluatedRow;
use crate::retime::jerk::JerkReport;
use crate::retime::types::IntervalCheck;
use crate::retime::types::RetimeOptions;
use crate::retime::types::Retimed;
use crate::retime::types::SmoothReport;

/// The `timing` section of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingReport {
    /// `"time-optimal (TOPP-RA, first-order interpolation)"`.
    pub method: String,
    /// Initial grid intervals.
    pub grid: usize,
    /// Grid points after refinement.
    pub grid_points: usize,
    /// Rounds of halving intervals that exceeded a limit inside.
    pub refinements: usize,
    /// Relative tightening of `l̇_max`, `l̈_max`, `f_max`.
    pub margin: f64,
    /// Output sampling rate, Hz.
    pub rate_hz: f64,
    /// Travel time before this re-timing, s: the plan's (uniform-clock) `t_f` for
    /// `stewart retime`, the swarm's coarse-grid estimate for a time-optimal plan.
    pub t_f_before: f64,
    /// Travel time of the new timing, s (the optimum times `slowdown`).
    pub t_f_after: f64,
    /// `κ`: the timing slowed uniformly by this factor (1 = time-optimal).
    pub slowdown: f64,
    /// The part of `slowdown` that the RMS (thermal) limit asked for (1 = none).
    pub thermal_slowdown: f64,
    /// The smooth option's result.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smooth: Option<SmoothReport>,
    /// Where the RMS limit bound the time-optimal timing: the uniform slow-down and the
    /// RMS-limited DP timing, and which was kept.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal: Option<ThermalReport>,
    /// The jerk-limited timing's result (`--jerk`, `{"time-optimal": {"jerk": J}}`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk: Option<JerkReport>,
    /// Wall time of the inverse dynamics on the grid and the refinement checks, s.
    pub setup_time_s: f64,
    /// Wall time of the last time-optimal solve, s.
    pub solve_time_s: f64,
    /// Sub-sampled check of every grid interval.
    pub interval_check: IntervalCheck,
    /// `∫ Σ|f_i| dt` of the sampled trajectory (trapezoid), N·s.
    pub force_integral_ns: f64,
    /// `∫ Σ|f_i l̇_i| dt` of the sampled trajectory (trapezoid), J.
    pub actuator_energy_j: f64,
    /// Under the mixed cost: every timing of the final path that was compared, on its
    /// dense check (the kept one has the lowest cost among the feasible).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub candidates: Vec<TimingCandidate>,
}

/// One timing of the final path compared under the mixed cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingCandidate {
    /// `uniform`, `slowed time-optimal` or `mixed-cost optimal`.
    pub timing: String,
    /// Travel time, s.
    pub t_f: f64,
    /// Energy of the task's definition on the dense rows, J.
    pub energy_j: f64,
    /// `μλ·t_f + (1 − μ)·E`.
    pub cost: f64,
    /// Whether it passed the dense check.
    pub feasible: bool,
}

impl Retimed {
    /// The summary's `timing` section.
    pub fn report(&self, options: &RetimeOptions, t_f_before: f64) -> TimingReport {
        let trap = |f: &dyn Fn(&EvaluatedRow) -> f64| {
            self.rows
                .windows(2)
                .map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * (w[1].row.t - w[0].row.t))
                .sum::<f64>()
        };
        TimingReport {
            method: if self.jerk.is_some() {
                "jerk-limited minimum time (convex-concave SCP of conic steps, continuous sddot)"
                    .into()
            } else {
                "time-optimal (TOPP-RA, first-order interpolation)".into()
            },
            grid: options.grid,
            grid_points: self.solution.s.len(),
            refinements: self.refinements,
            margin: options.margin,
            rate_hz: options.rate_hz,
            t_f_before,
            t_f_after: self.solution.total_time * self.slowdown,
            slowdown: self.slowdown,
            thermal_slowdown: self.thermal_slowdown,
            smooth: self.smooth,
            thermal: self.thermal.clone(),
            jerk: self.jerk,
            setup_time_s: self.setup_time_s,
            solve_time_s: self.solve_time_s,
            interval_check: self.interval_check,
            force_integral_ns: trap(&|r| r.id.forces.abs().sum()),
            actuator_energy_j: trap(&|r| r.id.forces.component_mul(&r.id.rates).abs().sum()),
            candidates: Vec::new(),
        }
    }
}
