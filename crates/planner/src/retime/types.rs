//! The re-timing's options, limits and results: what [`crate::retime::solve::retime`] takes and
//! returns.

use serde::Serialize;

use crate::base::trajectory::EvaluatedRow;
use crate::check::dense::DenseCheck;
use crate::retime::jerk::JerkReport;

/// Relative margin by which the re-timing tightens `l̇_max`, `l̈_max` and `f_max`, so that
/// the sampled trajectory stays within the true limits between grid points: the
/// first-order interpolation checks both ends of every interval, and the coefficients'
/// curvature inside an interval of a 1000-point grid moves a constraint by less than this
/// (measured: the worst sub-sampled excess without a margin, `interval_check` in
/// `summary.json`, is reported in docs/log/planner.md).
pub const DEFAULT_RETIME_MARGIN: f64 = 1e-3;

/// Largest `grid` of a re-timing: 10⁶ intervals, about 1 GB of path points and
/// constraints at ~1 KB each (the default is 1000).
pub const MAX_RETIME_GRID: usize = 1_000_000;

/// Largest number of output rows (`t_f · rate_hz`): as many as a task's dense check may
/// hold, [`task::MEMORY_LIMIT_BYTES`] at 1.5 KB per row (2.8·10⁶).
pub const MAX_RETIME_ROWS: f64 = task::MEMORY_LIMIT_BYTES / task::SAMPLE_BYTES;

/// Options of a re-timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RetimeOptions {
    /// Grid intervals in `s` (grid points = `grid + 1`).
    pub grid: usize,
    /// Output sampling rate, Hz.
    pub rate_hz: f64,
    /// Relative tightening of the rate, acceleration and force limits.
    pub margin: f64,
    /// `κ ≥ 1`: output the optimal timing slowed uniformly, `s(t) = s*(t/κ)` (the mixed
    /// cost's timing, docs/log/planner.md); 1 = time-optimal.
    pub slowdown: f64,
    /// The smooth option: average `ṡ²` over this window in `s` (in `(0, 0.5]`), then slow
    /// down just enough to keep the limits (see `smooth.rs`); `None` = bang-bang optimum.
    pub smooth: Option<f64>,
    /// The jerk-limited timing: the leg jerk limit, m/s³ (see `jerk.rs`); `None` =
    /// bang-bang optimum. Not together with `smooth`.
    pub jerk: Option<f64>,
}

/// What the smooth option did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SmoothReport {
    /// Window in `s`.
    pub window: f64,
    /// The time-optimal time it started from, s.
    pub t_optimal: f64,
    /// The slow-down that put the averaged timing back within the limits.
    pub kappa: f64,
    /// Travel time of the smooth timing (before any other slow-down), s.
    pub t_smooth: f64,
    /// Largest step of `s̈` between neighbouring grid intervals of the optimum, 1/s².
    pub max_sddot_step_optimal: f64,
    /// The same for the smooth timing (after `κ`), 1/s².
    pub max_sddot_step_smooth: f64,
}

/// Worst ratio of each limited quantity to its (true) limit found by sub-sampling every
/// grid interval, with the interval's own `s̈` (a check finer than the output rate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntervalCheck {
    /// Samples per interval (its ends excluded).
    pub samples_per_interval: usize,
    /// `max |l̇| / l̇_max`.
    pub ldot_ratio: f64,
    /// `max |l̈| / l̈_max`.
    pub lddot_ratio: f64,
    /// `max |f| / f_max`.
    pub f_ratio: f64,
    /// `s` of the worst `l̈` ratio.
    pub lddot_worst_s: f64,
}

/// A re-timed path.
#[derive(Debug, Clone)]
pub struct Retimed {
    /// The timing on the grid.
    pub solution: topp::Solution,
    /// Rows at the output rate, with inverse dynamics.
    pub rows: Vec<EvaluatedRow>,
    /// Dense check of the rows.
    pub check: DenseCheck,
    /// Sub-sampled check of every interval.
    pub interval_check: IntervalCheck,
    /// Rounds of halving the intervals that exceeded a limit inside (the final grid is
    /// `solution.s`).
    pub refinements: usize,
    /// Wall time of building the timing problem (inverse dynamics on the grid), s.
    pub setup_time_s: f64,
    /// Wall time of the time-optimal solve alone, s.
    pub solve_time_s: f64,
    /// The smooth option's result (then `solution` is the smoothed timing before `κ`).
    pub smooth: Option<SmoothReport>,
    /// The total uniform slow-down applied to `solution` in the rows (the option's times
    /// the smooth option's `κ`, times `thermal_slowdown`).
    pub slowdown: f64,
    /// The further slow-down that put every leg's RMS force within `continuous_force`
    /// (1 when it already was or when the robot has no actuator data; `thermal.rs`).
    pub thermal_slowdown: f64,
    /// Where the RMS limit bound the time-optimal timing: the uniform slow-down and the
    /// RMS-limited DP compared (then `thermal_slowdown` is the kept timing's own).
    pub thermal: Option<ThermalReport>,
    /// The jerk-limited timing's report (then `solution` is its
    /// [`topp::jerk::JerkSolution::grid_solution`], and the rows follow `jerk_solution`).
    pub jerk: Option<JerkReport>,
    /// The jerk-limited timing itself (continuous `s̈`), when asked for.
    pub jerk_solution: Option<topp::jerk::JerkSolution>,
}

impl Retimed {
    /// The timing the rows follow: the jerk-limited one if any, else `solution`.
    pub fn timing(&self) -> &dyn topp::Timing {
        match &self.jerk_solution {
            Some(j) => j,
            None => &self.solution,
        }
    }
}

/// How a re-timing met the RMS (thermal) limit where it bound the time-optimal timing
/// (`summary.json` `timing.thermal`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThermalReport {
    /// The kept timing: `uniform slow-down`, `force cap` or `rms-constrained dynamic
    /// programming`.
    pub method: String,
    /// Travel time of the time-optimal timing slowed uniformly to meet the rating, s
    /// (`None`: no uniform slow-down meets it).
    pub t_f_slowdown: Option<f64>,
    /// Travel time of the RMS-limited DP timing (after its own residual slow-down), s
    /// (`None`: no DP timing met the rating).
    pub t_f_dp: Option<f64>,
    /// Whether the DP timing passed the dense check (`None`: not sampled, it was slower).
    pub dp_feasible: Option<bool>,
    /// The kept DP timing's multiplier `ν`.
    pub multiplier: Option<f64>,
    /// The Lagrangian dual bound of the DP's coarse stage, s: no timing of that stage's
    /// family (its full-range levels of `ṡ²`) that meets the RMS rating is faster (weak
    /// duality). The refinement bands hold timings outside that family, so the kept DP
    /// timing may be faster than this.
    pub dual_bound: Option<f64>,
    /// DP solves of the multiplier's bisection.
    pub dp_solves: usize,
    /// Levels of `ṡ²` per grid point of the DP's coarse stage (each refinement band has
    /// 64 more around the fastest timing so far).
    pub dp_levels: usize,
    /// Wall time of the DP and its bisection, s.
    pub dp_time_s: f64,
    /// Travel time of the fastest force-capped optimum that meets the rating (after its
    /// slow-down), s (`None`: no member meets it).
    pub t_f_force_cap: Option<f64>,
    /// Its force cap `α` (fraction of the capped legs' force limits).
    pub force_cap_beta: Option<f64>,
    /// Whether it passed the dense check (`None`: not sampled).
    pub force_cap_feasible: Option<bool>,
    /// TOPP-RA solves of the force cap's bisection.
    pub force_cap_solves: usize,
}
