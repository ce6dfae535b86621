//! [`retime`]: the time-optimal re-timing itself, from the path's grid points through the
//! optional RMS, jerk and smooth stages to the sampled rows and their dense check.

use std::time::Instant;

use crate::base::error::RetimeError;
use crate::base::path_point::PathPoint;
use crate::check::dense;
use crate::check::dense::check;
use crate::model::problem::Problem;
use crate::model::problem::path::path_of;
use crate::model::problem::path::path_point;
use crate::model::problem::path::timing_error;
use crate::model::problem::path::timing_problem;
use crate::model::problem::path::uniform_points;
use crate::model::rms_cap;
use crate::model::thermal;
use crate::retime::jerk;
use crate::retime::jerk::JerkReport;
use crate::retime::rms_dp;
use crate::retime::sampling::check_intervals;
use crate::retime::sampling::interval_ratios;
use crate::retime::sampling::sample_uniform;
use crate::retime::smooth;
use crate::retime::types::MAX_RETIME_GRID;
use crate::retime::types::MAX_RETIME_ROWS;
use crate::retime::types::RetimeOptions;
use crate::retime::types::Retimed;
use crate::retime::types::SmoothReport;
use crate::retime::types::ThermalReport;

/// Re-time the path of `decision` time-optimally, sample it at `options.rate_hz` and
/// dense-check it; the check has its `time_scaling` (check/time_scaling.rs).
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
    dense::fill(problem, &r.rows, &mut r.check);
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
            let c = dense::check(problem, &r, f);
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
