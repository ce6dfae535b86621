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

use std::time::Instant;

use serde::Serialize;

use crate::Problem;
use crate::check::{DenseCheck, check};
use crate::trajectory::EvaluatedRow;

/// Relative margin by which the re-timing tightens `l̇_max`, `l̈_max` and `f_max`, so that
/// the sampled trajectory stays within the true limits between grid points: the
/// first-order interpolation checks both ends of every interval, and the coefficients'
/// curvature inside an interval of a 1000-point grid moves a constraint by less than this
/// (measured: the worst sub-sampled excess without a margin, `interval_check` in
/// `summary.json`, is reported in docs/planner.md).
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
    /// cost's timing, docs/planner.md); 1 = time-optimal.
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

/// Re-time the path of `decision` time-optimally, sample it at `options.rate_hz` and
/// dense-check it; the check has its `time_scaling` (time_scaling.rs).
///
/// # Errors
/// [`RetimeError`]: invalid options, a singular pose on the path, or no timing (naming
/// the grid point and the leg limit).
pub fn retime(
    problem: &Problem,
    decision: &[f64],
    options: &RetimeOptions,
) -> Result<Retimed, RetimeError> {
    let mut r = retime_with(problem, decision, options, RmsStage::default())?;
    crate::time_scaling::fill(problem, &r.rows, &mut r.check);
    Ok(r)
}

/// How a re-timing meets a binding RMS rating beyond the uniform slow-down and the
/// force-capped family (`rms_cap.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RmsStage {
    /// Run the RMS DP (`rms_dp.rs`) too.
    pub(crate) dp: bool,
    /// Its levels of `ṡ²` per grid point (`None`: [`rms_dp::rms_dp_levels`]).
    pub(crate) levels: Option<usize>,
}

impl Default for RmsStage {
    fn default() -> Self {
        RmsStage {
            dp: true,
            levels: None,
        }
    }
}

impl RmsStage {
    /// The DP's levels of `ṡ²` per grid point on `points`.
    fn levels_for(&self, points: &[PathPoint]) -> usize {
        self.levels
            .unwrap_or_else(|| rms_dp::rms_dp_levels(points.len() - 1))
    }

    /// The RMS-limited DP timing of the grid `tp` from its optimum `fastest`
    /// (`rms_dp::fastest_within_rms`); `None` when the stage leaves the DP out or it finds
    /// no timing that meets the rating.
    fn run(
        &self,
        problem: &Problem,
        tp: &topp::Problem,
        fastest: &topp::Solution,
        points: &[PathPoint],
        margin: f64,
    ) -> Option<rms_dp::RmsTiming> {
        if !self.dp {
            return None;
        }
        rms_dp::fastest_within_rms(
            problem,
            tp,
            fastest,
            points,
            margin,
            self.levels_for(points),
            rms_dp::REFINEMENTS,
        )
    }
}

/// [`retime`] with the RMS stage chosen.
pub(crate) fn retime_with(
    problem: &Problem,
    decision: &[f64],
    options: &RetimeOptions,
    rms: RmsStage,
) -> Result<Retimed, RetimeError> {
    if options.grid < 2 {
        return Err(RetimeError::Invalid {
            field: "grid",
            problem: format!("needs at least 2 intervals, got {}", options.grid),
        });
    }
    if options.grid > MAX_RETIME_GRID {
        return Err(RetimeError::Invalid {
            field: "grid",
            problem: format!("at most {MAX_RETIME_GRID} intervals, got {}", options.grid),
        });
    }
    if !(options.rate_hz > 0.0 && options.rate_hz.is_finite()) {
        return Err(RetimeError::Invalid {
            field: "rate",
            problem: format!("must be positive and finite, got {}", options.rate_hz),
        });
    }
    if !(0.0..0.5).contains(&options.margin) {
        return Err(RetimeError::Invalid {
            field: "margin",
            problem: format!("must be in [0, 0.5), got {}", options.margin),
        });
    }
    if !(options.slowdown >= 1.0 && options.slowdown.is_finite()) {
        return Err(RetimeError::Invalid {
            field: "slowdown",
            problem: format!("must be at least 1 and finite, got {}", options.slowdown),
        });
    }
    if let Some(w) = options.smooth {
        if !(w > 0.0 && w <= 0.5) {
            return Err(RetimeError::Invalid {
                field: "smooth",
                problem: format!("the window must be in (0, 0.5], got {w}"),
            });
        }
    }
    if let Some(j) = options.jerk {
        if !(j > 0.0 && j <= jerk::MAX_JERK) {
            return Err(RetimeError::Invalid {
                field: "jerk",
                problem: format!(
                    "the leg jerk limit must be in (0, {:e}] m/s^3, got {j}",
                    jerk::MAX_JERK
                ),
            });
        }
        if options.smooth.is_some() {
            return Err(RetimeError::Invalid {
                field: "jerk",
                problem: "a jerk limit and the smooth option exclude each other (the jerk-limited timing is already smooth)".into(),
            });
        }
    }
    let t0 = Instant::now();
    let path = path_of(problem, decision);
    let (mut grid, mut points) = uniform_points(problem, &path, options.grid)?;
    let mut setup_time_s = t0.elapsed().as_secs_f64();
    let mut solve_time_s;
    let mut refinements = 0;
    let d = problem.dim();
    let mut buf = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    let (solution, tp) = loop {
        let t1 = Instant::now();
        let tp = timing_problem(problem, &grid, &points, options.margin)?;
        let t2 = Instant::now();
        let solution = topp::solve(&tp, &topp::Options::default()).map_err(timing_error)?;
        solve_time_s = t2.elapsed().as_secs_f64();
        setup_time_s += (t2 - t1).as_secs_f64();
        // Intervals whose inside exceeds the limits by more than half the margin (the
        // coefficients curve there, most near a rest end where x'(s) ~ s²) are halved.
        let worst = interval_ratios(problem, &path, &solution, INNER_SAMPLES);
        let bad: Vec<usize> = (0..worst.len())
            .filter(|&i| worst[i] > 1.0 - 0.5 * options.margin)
            .collect();
        if bad.is_empty() || refinements == MAX_REFINEMENTS {
            break (solution, tp);
        }
        refinements += 1;
        let t3 = Instant::now();
        for &i in bad.iter().rev() {
            let s = 0.5 * (grid[i] + grid[i + 1]);
            let pt = path_point(problem, &path, s, &mut buf)?;
            grid.insert(i + 1, s);
            points.insert(i + 1, pt);
        }
        setup_time_s += t3.elapsed().as_secs_f64();
    };
    let mut jerk_solution = None;
    let mut jerk_pre = None;
    let (solution, smooth, slowdown) = match options.smooth {
        None if options.jerk.is_some() => {
            let limit = options.jerk.unwrap_or(f64::INFINITY);
            let t = Instant::now();
            let mut rounds = 0;
            // Where the bang-bang optimum breaks the actuators' RMS rating (an integral the
            // jerk solve cannot hold), its RMS-limited DP timing caps ṡ² at every point
            // (jerk.rs `rms_envelope`): the jerk-limited timing below it is then slowed
            // far less by the exact thermal slow-down after it than the jerk-limited
            // optimum would be (on the chapter machine's `time` path 1.59 → ≈1).
            let envelope = if options.slowdown == 1.0
                && rms_dp::breaks_rating(problem.robot(), &solution, &points, options.margin)
            {
                rms.run(problem, &tp, &solution, &points, options.margin)
            } else {
                None
            };
            // Solve, then halve the intervals whose inside exceeds a limit by more than
            // half the margin (as for the bang-bang timing above) and solve again.
            let js = loop {
                let third = jerk::third_order(&grid, &points, limit * (1.0 - jerk::JERK_MARGIN));
                let solve = |margin: f64| -> Result<_, RetimeError> {
                    let mut tpj = timing_problem(problem, &grid, &points, margin)?;
                    if let Some(rt) = &envelope {
                        tpj = jerk::rms_envelope(&tpj, rt).map_err(timing_error)?;
                    }
                    topp::jerk::solve(
                        &tpj,
                        &third,
                        &topp::Options::default(),
                        &topp::jerk::JerkOptions::default(),
                    )
                    .map_err(timing_error)
                };
                // The extra tightening, and the plain margin where a path has no timing
                // under it (one that passes poses it must cross at speed can have a
                // feasible band too narrow for 0.2 % less; the interval refinement and
                // the rows' checks below still hold the limits).
                let js = solve(options.margin + jerk::JERK_EXTRA_MARGIN)
                    .or_else(|_| solve(options.margin))?;
                let worst = interval_ratios(problem, &path, &js, INNER_SAMPLES);
                let bad: Vec<usize> = (0..worst.len())
                    .filter(|&i| worst[i] > 1.0 - 0.5 * options.margin)
                    .collect();
                if bad.is_empty() || rounds == MAX_REFINEMENTS {
                    break (js, third);
                }
                rounds += 1;
                refinements += 1;
                for &i in bad.iter().rev() {
                    let s = 0.5 * (grid[i] + grid[i + 1]);
                    let pt = path_point(problem, &path, s, &mut buf)?;
                    grid.insert(i + 1, s);
                    points.insert(i + 1, pt);
                }
            };
            let (js, third) = js;
            let time = t.elapsed().as_secs_f64();
            jerk_pre = Some((
                limit,
                solution.total_time,
                js.total_time,
                js.iterations,
                js.slowdown,
                time,
                jerk::grid_jerk(&js, &third),
                envelope
                    .as_ref()
                    .map(|rt| rt.solution.total_time * rt.slowdown),
            ));
            let gs = js.grid_solution();
            jerk_solution = Some(js);
            (gs, None, options.slowdown)
        }
        None => (solution, None, options.slowdown),
        Some(window) => {
            let (sm, kappa) = smooth::smooth(&solution, &tp, window)?;
            let report = SmoothReport {
                window,
                t_optimal: solution.total_time,
                kappa,
                t_smooth: sm.total_time * kappa,
                max_sddot_step_optimal: smooth::max_sddot_step(&solution),
                max_sddot_step_smooth: smooth::max_sddot_step(&sm) / (kappa * kappa),
            };
            (sm, Some(report), options.slowdown * kappa)
        }
    };
    // The RMS (thermal) limit, an integral the timing problem cannot hold: the fastest
    // further uniform slow-down that meets it (thermal.rs), never faster than asked.
    let asked = slowdown;
    let slowdown = thermal::thermal_slowdown(
        problem.robot(),
        &solution,
        &points,
        slowdown,
        options.margin,
    )
    .unwrap_or(slowdown);
    let n_rows = solution.total_time * slowdown * options.rate_hz;
    if n_rows > MAX_RETIME_ROWS {
        return Err(RetimeError::Invalid {
            field: "rate",
            problem: format!(
                "{n_rows:.3e} rows at {} Hz over t_f = {:.4} s, more than the {MAX_RETIME_ROWS:.3e} \
                 the memory limit holds",
                options.rate_hz,
                solution.total_time * slowdown
            ),
        });
    }
    let (mut rows, mut failed) = match &jerk_solution {
        Some(js) => sample_uniform(problem, &path, js, options.rate_hz, slowdown),
        None => sample_uniform(problem, &path, &solution, options.rate_hz, slowdown),
    };
    // The jerk on the rows (finite differences of l̈) may still exceed the limit where it
    // varies inside an interval more than the solve's margin: the smallest further
    // uniform slow-down that brings it back (slowing by k scales the jerk by 1/k³).
    let mut slowdown = slowdown;
    let mut rows_slowdown = 1.0;
    if let (Some(js), Some(limit)) = (&jerk_solution, options.jerk) {
        // The rows fall at other points of the slowed timing, so their largest mean
        // jerk is not exactly 1/k³ of the old one: up to 4 rounds, 1e-3 above the cube
        // root each.
        for _ in 0..4 {
            let (rj, _) = jerk::row_jerk(&rows);
            if rj <= limit {
                break;
            }
            let k = (rj / limit).cbrt() * (1.0 + 1e-3);
            rows_slowdown *= k;
            slowdown *= k;
            (rows, failed) = sample_uniform(problem, &path, js, options.rate_hz, slowdown);
        }
    }
    let thermal_slowdown = slowdown / asked / rows_slowdown;
    let mut check = check(problem, &rows, failed);
    let jerk = jerk_pre.map(
        |(
            limit,
            t_f_before,
            t_f_after,
            iterations,
            solver_slowdown,
            solve_time_s,
            grid,
            rms_envelope_t_f,
        )| {
            let (max_leg_jerk_rows, max_lddot_step) = jerk::row_jerk(&rows);
            if max_leg_jerk_rows > limit {
                check.feasible = false;
                check.violations.push(format!(
                    "leg jerk {max_leg_jerk_rows:.4} m/s^3 between rows above the limit {limit} m/s^3"
                ));
            }
            JerkReport {
                limit,
                margin: jerk::JERK_MARGIN,
                t_f_before,
                t_f_after: t_f_after * rows_slowdown,
                rows_slowdown,
                iterations,
                solver_slowdown,
                solve_time_s,
                max_leg_jerk_grid: grid,
                max_leg_jerk_rows,
                max_lddot_step,
                rms_envelope_t_f,
            }
        },
    );
    // Where the RMS limit binds on the time-optimal timing itself (no smooth option, no
    // requested slow-down), two more timings of the same grid that meet it: the fastest
    // force-capped optimum (rms_cap.rs) and the RMS-limited minimum-time DP (rms_dp.rs);
    // the fastest of the three that passes the dense check is kept.
    let mut thermal = None;
    let (solution, slowdown, thermal_slowdown, rows, check) = if options.smooth.is_none()
        && options.jerk.is_none()
        && options.slowdown == 1.0
        && rms_dp::breaks_rating(problem.robot(), &solution, &points, options.margin)
    {
        // thermal_slowdown stays 1 where no uniform slow-down meets the rating.
        let t_f_slowdown = (thermal_slowdown > 1.0).then_some(solution.total_time * slowdown);
        let cap = rms_cap::fastest_capped(problem.robot(), &tp, &solution, &points, options.margin);
        let levels = rms.levels_for(&points);
        let t_dp = Instant::now();
        let dp = rms.run(problem, &tp, &solution, &points, options.margin);
        let dp_time_s = t_dp.elapsed().as_secs_f64();
        let mut report = ThermalReport {
            method: "uniform slow-down".into(),
            t_f_slowdown,
            t_f_dp: None,
            dp_feasible: None,
            multiplier: None,
            dual_bound: None,
            dp_solves: dp.as_ref().map_or(0, |d| d.solves),
            dp_levels: levels,
            dp_time_s,
            t_f_force_cap: cap.as_ref().map(|c| c.time()),
            force_cap_beta: cap.as_ref().map(|c| c.beta),
            force_cap_feasible: None,
            force_cap_solves: cap.as_ref().map_or(0, |c| c.solves),
        };
        let mut chosen = (solution, slowdown, thermal_slowdown, rows, check);
        let mut alternatives: Vec<(f64, bool, topp::Solution, f64)> = Vec::new();
        if let Some(c) = cap {
            alternatives.push((c.time(), false, c.solution, c.slowdown));
        }
        if let Some(d) = dp {
            report.t_f_dp = Some(d.solution.total_time * d.slowdown);
            report.multiplier = Some(d.multiplier);
            report.dual_bound = Some(d.dual_bound);
            alternatives.push((
                d.solution.total_time * d.slowdown,
                true,
                d.solution,
                d.slowdown,
            ));
        }
        // Fastest first (the DP first on a tie: it was the only one before the cap).
        alternatives.sort_by(|p, q| p.0.total_cmp(&q.0).then(q.1.cmp(&p.1)));
        let mut replaced = false;
        for (t, is_dp, sol, k) in alternatives {
            // Sorted, so every later one is no faster than the uniform slow-down either.
            if t_f_slowdown.is_some_and(|ts| t >= ts) {
                break;
            }
            let (r, f) = sample_uniform(problem, &path, &sol, options.rate_hz, k);
            let c = crate::check::check(problem, &r, f);
            if is_dp {
                report.dp_feasible = Some(c.feasible);
            } else {
                report.force_cap_feasible = Some(c.feasible);
            }
            // An infeasible one only replaces an infeasible slow-down, and only the first
            // (fastest) such.
            if c.feasible || (!chosen.4.feasible && !replaced) {
                replaced = true;
                report.method = if is_dp {
                    "rms-constrained dynamic programming"
                } else {
                    "force cap"
                }
                .into();
                let feasible = c.feasible;
                chosen = (sol, k, k, r, c);
                if feasible {
                    break;
                }
            }
        }
        thermal = Some(report);
        chosen
    } else {
        (solution, slowdown, thermal_slowdown, rows, check)
    };
    let interval_check = match &jerk_solution {
        Some(js) => check_intervals(problem, &path, js, INNER_SAMPLES),
        None => check_intervals(problem, &path, &solution, INNER_SAMPLES),
    };
    Ok(Retimed {
        solution,
        rows,
        check,
        interval_check,
        refinements,
        setup_time_s,
        solve_time_s,
        smooth,
        slowdown,
        thermal_slowdown,
        thermal,
        jerk,
        jerk_solution,
    })
}

/// Inner samples per interval of the interval check (and of the refinement test).
const INNER_SAMPLES: usize = 3;
/// Rounds of halving the intervals that exceed the limits inside.
const MAX_REFINEMENTS: usize = 8;

mod path;
#[cfg(test)]
pub(crate) use path::TOLERANCE_CONSTRAINTS;
pub(crate) use path::{
    CONSTRAINTS_PER_POINT, PathPoint, constraint_name, geometry, is_force_constraint, path_of,
    path_point, path_point_with_kinematics, timing_error, timing_problem, timing_problem_with,
    uniform_points,
};
mod report;
mod sampling;
pub use report::{ThermalReport, TimingCandidate, TimingReport};
use sampling::interval_ratios;
#[cfg(test)]
use sampling::state;
pub use sampling::{check_intervals, sample_uniform};
mod summary;
pub use summary::{PlanSummary, PlanSummaryError, RetimeSummary};
mod rms_cap;
pub(crate) use rms_cap::fastest_capped;
mod jerk;
pub use jerk::{JERK_EXTRA_MARGIN, JERK_MARGIN, JerkReport, MAX_JERK};
mod rms_dp;
#[cfg(test)]
mod rms_tests;
mod smooth;
#[cfg(test)]
pub(crate) mod tests;
mod thermal;
