//! The final plan under `"timing": "time-optimal"`: its timing (re-timed on
//! `final_grid`; under the mixed cost the cheapest on the dense check of the uniform
//! clock, the slowed optimum and the mixed-cost optimum of `mixed.rs`), its rows and
//! dense check, and the check the constraint-point rounds work from.

use crate::base::error;
use crate::base::trajectory::EvaluatedRow;
use crate::check::dense;
use crate::check::dense::DenseCheck;
use crate::check::instants;
use crate::model::problem::Problem;
use crate::model::problem::path;
use crate::model::problem::price;
use crate::model::problem::timed::evaluate_optimal;
use crate::model::problem::timed::uniform_is_better;
use crate::retime::mixed;
use crate::retime::{report, sampling, solve, types};
use task::{CostSpec, EnergyDefinition};
use task::{TimeOptimalOptions, TimingSpec};

/// Re-timings [`finish`] may spend slowing a time-optimal timing whose dense check finds
/// `l̇` or `l̈` above the limit.
const DENSE_SLOWDOWN_TRIES: usize = 3;
/// The slow-down aims this far below the limit the ratio names.
pub(crate) const DENSE_SLOWDOWN_AIM: f64 = 1e-3;

/// The uniform slow-down that brings a dense check's worst `l̇` and `l̈` to their limits:
/// `l̇` scales with `1/κ` and `l̈` with `1/κ²` (≤ 1 when both hold).
pub(crate) fn rate_overshoot(check: &DenseCheck, limits: &task::Limits) -> f64 {
    (check.max_ldot.value / limits.ldot_max).max((check.max_lddot.value / limits.lddot_max).sqrt())
}
/// A larger ratio is no between-point overshoot but a timing that is wrong; left to the
/// dense check to report.
const MAX_DENSE_SLOWDOWN: f64 = 1.05;

/// The final plan under the time-optimal timing: re-time the best path on `final_grid`
/// with refinement (slowed to the requested time under the mixed cost), sampled with as
/// many rows as the uniform check would have; under the time cost slowed uniformly
/// where the dense check finds `l̇` or `l̈` above the limit between the grid points.
pub(crate) fn finish(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
) -> Result<(types::Retimed, report::TimingReport), error::RetimeError> {
    let samples = problem.task().resolution.check_samples;
    // First a solve for the time, to set the rate so the rows number `check_samples`.
    let mut options = types::RetimeOptions {
        grid: o.final_grid,
        rate_hz: 1.0,
        margin: types::DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: o.smooth,
        jerk: o.jerk,
    };
    // The probe leaves out the RMS DP (seconds on a fine grid): its force-capped timing
    // sets the rate, so where the DP then wins the rows number a little fewer.
    let probe = solve::retime_with(
        problem,
        decision,
        &options,
        solve::RmsStage {
            dp: false,
            levels: None,
        },
    )?;
    let t_star = probe.solution.total_time * probe.slowdown;
    // The mixed cost's timing: the requested travel time, raised to the optimum.
    if let CostSpec::Mixed { .. } = problem.task().cost {
        options.slowdown = (problem.travel_time(decision) / t_star).max(1.0);
    }
    // The rate that gives `check_samples` rows at a slow-down.
    let rate_hz = |slowdown: f64| (samples - 1) as f64 / (t_star * slowdown);
    options.rate_hz = rate_hz(options.slowdown);
    let stage = solve::RmsStage {
        dp: true,
        levels: (o.rms_levels > 0).then_some(o.rms_levels),
    };
    let mut r = solve::retime_with(problem, decision, &options, stage)?;
    // The dense check can find `l̇` or `l̈` above their limits between the final grid's
    // points (the timing is bang-bang there). A uniform slow-down by `κ` scales `l̇` by
    // `1/κ` and `l̈` by `1/κ²`, so the check's worst ratios give the `κ` that removes
    // them; forces move towards the static ones. The time cost only (the mixed cost sets
    // its own slow-down); at most [`DENSE_SLOWDOWN_TRIES`] re-timings, the last that
    // succeeded kept.
    if !matches!(problem.task().cost, CostSpec::Mixed { .. }) && o.smooth.is_none() {
        let limits = problem.task().limits;
        for _ in 0..DENSE_SLOWDOWN_TRIES {
            let ratio = rate_overshoot(&r.check, &limits);
            if r.check.feasible || !(ratio > 1.0 && ratio < MAX_DENSE_SLOWDOWN) {
                break;
            }
            let mut slower = options;
            slower.slowdown *= ratio * (1.0 + DENSE_SLOWDOWN_AIM);
            slower.rate_hz = rate_hz(slower.slowdown);
            // A re-timing that fails (none has been seen to) keeps the one before.
            match solve::retime_with(problem, decision, &slower, stage) {
                Ok(next) => (r, options) = (next, slower),
                Err(_) => break,
            }
        }
    }
    // "Before": the swarm's own estimate (coarse grid, node margin).
    let report = r.report(&options, problem.evaluate(decision).travel_time);
    Ok((r, report))
}

/// How a plan's rows map time to the path parameter.
#[derive(Debug, Clone)]
pub(crate) enum Clock {
    /// `s = t / t_f`.
    Uniform(f64),
    /// A timing on the grid, slowed uniformly by the factor (`s(t) = s*(t/κ)`).
    Timed(GridTiming, f64),
}

/// The timing of [`Clock::Timed`].
#[derive(Debug, Clone)]
pub(crate) enum GridTiming {
    /// Piecewise-constant `s̈` (TOPP-RA, the mixed-cost programme).
    Steps(topp::Solution),
    /// The jerk-limited timing (continuous `s̈`).
    Jerk(topp::jerk::JerkSolution),
}

impl GridTiming {
    /// The timing the rows of `r` follow.
    pub(crate) fn of(r: types::Retimed) -> Self {
        match r.jerk_solution {
            Some(j) => GridTiming::Jerk(j),
            None => GridTiming::Steps(r.solution),
        }
    }
}

impl Clock {
    /// The path parameter at time `t`.
    pub(crate) fn s_at(&self, t: f64) -> f64 {
        match self {
            Clock::Uniform(tf) if *tf > 0.0 => (t / tf).clamp(0.0, 1.0),
            Clock::Uniform(_) => 0.0,
            Clock::Timed(GridTiming::Steps(sol), kappa) => sol.state_at(t / kappa).s,
            Clock::Timed(GridTiming::Jerk(sol), kappa) => topp::Timing::state_at(sol, t / kappa).s,
        }
    }
}

/// The final rows of a plan, their dense check and the timing report.
type FinalRows = (Vec<EvaluatedRow>, DenseCheck, Option<report::TimingReport>);

/// Rows, dense check and timing report of the final plan under the time-optimal timing;
/// `None` under the uniform clock. If the best path cannot be re-timed (the swarm found
/// no timeable path), its uniform-clock rows are checked instead and the failure is
/// added to the violations.
pub(crate) fn final_rows(problem: &Problem, decision: &[f64]) -> Option<FinalRows> {
    final_rows_with_clock(problem, decision).map(|(rows, check, report, _)| (rows, check, report))
}

/// [`FinalRows`] and the clock of the rows.
type ClockedRows = (
    Vec<EvaluatedRow>,
    DenseCheck,
    Option<report::TimingReport>,
    Clock,
);

/// [`final_rows`] and the rows' clock.
fn final_rows_with_clock(problem: &Problem, decision: &[f64]) -> Option<ClockedRows> {
    let TimingSpec::TimeOptimal(o) = problem.task().timing else {
        return None;
    };
    if let CostSpec::Mixed { .. } = problem.task().cost {
        return mixed_final(problem, decision, &o);
    }
    Some(match finish(problem, decision, &o) {
        Ok((mut r, report)) => {
            let (rows, check, slowdown) =
                (std::mem::take(&mut r.rows), r.check.clone(), r.slowdown);
            let clock = Clock::Timed(GridTiming::of(r), slowdown);
            (rows, check, Some(report), clock)
        }
        Err(e) => {
            let n = problem.task().resolution.check_samples;
            let (rows, failed) = dense::sample(problem, decision, n);
            let mut check = dense::check(problem, &rows, failed);
            check.feasible = false;
            check
                .violations
                .push(format!("time-optimal timing failed: {e}"));
            (
                rows,
                check,
                None,
                Clock::Uniform(problem.travel_time(decision)),
            )
        }
    })
}

/// The mixed cost's final timing: of the uniform clock at the requested `t_f`, the
/// slowed optimal timing and the mixed-cost-optimal timing (`mixed.rs`), the one with the
/// lowest cost on the dense check's rows among those that pass it (by the swarm's rule,
/// [`uniform_is_better`], if none does; under `dominate_uniform` those no worse than the
/// uniform-clock plan first). `None` = the uniform clock.
fn mixed_final(problem: &Problem, decision: &[f64], o: &TimeOptimalOptions) -> Option<ClockedRows> {
    let (rows_u, check_u) = instants::dense_check(problem, decision);
    let tf_u = problem.travel_time(decision);
    let entry = |name: &str, rows: &[EvaluatedRow], check: &DenseCheck| report::TimingCandidate {
        timing: name.into(),
        t_f: rows.last().map_or(0.0, |r| r.row.t),
        energy_j: dense_energy(problem, rows, check),
        cost: dense_cost(problem, rows, check),
        feasible: check.feasible,
    };
    // Under `dominate_uniform` a candidate no slower and no costlier in energy than the
    // uniform-clock plan beats any that is not (`plan/dominance.rs`); the cost decides among
    // equals. Without it every candidate dominates.
    let key = |e: &report::TimingCandidate| (!price::dominates(problem, e.t_f, e.energy_j), e.cost);
    let mut compared = vec![entry("uniform", &rows_u, &check_u)];
    let mut best: Option<((bool, f64), Option<Candidate>)> =
        check_u.feasible.then(|| (key(&compared[0]), None));
    let candidates = [
        ("slowed time-optimal", finish(problem, decision, o).ok()),
        (
            "mixed-cost optimal",
            if o.mixed_levels > 0 && o.smooth.is_none() && o.jerk.is_none() {
                mixed_timing(problem, decision, o).ok()
            } else {
                None
            },
        ),
    ];
    for (name, c) in candidates {
        let Some(mut c) = c else { continue };
        instants::apply_det_refinement(problem, decision, &mut c.0.check);
        let e = entry(name, &c.0.rows, &c.0.check);
        let k = key(&e);
        compared.push(e);
        if !c.0.check.feasible {
            continue;
        }
        if best.as_ref().is_none_or(|b| k < b.0) {
            best = Some((k, Some(c)));
        }
    }
    // Under `dominate_uniform`, where no candidate passing the dense check is no worse
    // than the uniform-clock plan (at high μ the mixed-cost optimum buys time with a
    // little more energy than the bound allows): the same programme with less weight on
    // time, bisected, the cheapest dominating member kept (`plan/dominance.rs`).
    let dp_allowed = o.mixed_levels > 0 && o.smooth.is_none() && o.jerk.is_none();
    if let (Some(_), CostSpec::Mixed { mu, .. }, true) =
        (problem.dominance(), problem.task().cost, dp_allowed)
        && best.as_ref().is_none_or(|b| b.0.0)
    {
        let (mut lo, mut hi) = (0.0, mu);
        for _ in 0..price::BISECTION_STEPS {
            let m = 0.5 * (lo + hi);
            let Ok(mut c) =
                mixed_timing_weighted(problem, decision, o, m * problem.lambda(), 1.0 - m)
            else {
                hi = m;
                continue;
            };
            instants::apply_det_refinement(problem, decision, &mut c.0.check);
            c.1.method = format!(
                "mixed-cost optimal at mu {m:.4} (dynamic programming, energy bound of dominate_uniform)"
            );
            let e = entry("mixed-cost optimal (dominance)", &c.0.rows, &c.0.check);
            let k = key(&e);
            compared.push(e);
            if c.0.check.feasible && !k.0 {
                lo = m;
                if best.as_ref().is_none_or(|b| k < b.0) {
                    best = Some((k, Some(c)));
                }
            } else {
                hi = m;
            }
        }
    }
    let best = best.map(|(c, r)| {
        (
            c,
            r.map(|(r, mut report)| {
                report.candidates = compared.clone();
                (r, report)
            }),
        )
    });
    let chosen = match best {
        Some((_, c)) => c,
        None if uniform_is_better(problem, decision, &evaluate_optimal(problem, decision, o)) => {
            None
        }
        None => match finish(problem, decision, o) {
            Ok(c) => Some(c),
            Err(e) => {
                let mut check = check_u;
                check.feasible = false;
                check
                    .violations
                    .push(format!("time-optimal timing failed: {e}"));
                return Some((rows_u, check, None, Clock::Uniform(tf_u)));
            }
        },
    };
    chosen.map(|(mut r, report)| {
        let (rows, check, slowdown) = (std::mem::take(&mut r.rows), r.check.clone(), r.slowdown);
        let clock = Clock::Timed(GridTiming::of(r), slowdown);
        (rows, check, Some(report), clock)
    })
}

/// A re-timing of the final path and its report.
type Candidate = (types::Retimed, report::TimingReport);

/// The mixed cost `μλ·T + (1 − μ)·E` of sampled rows (trapezoid in time; electrical
/// energy from the dense actuator check).
pub(crate) fn dense_cost(problem: &Problem, rows: &[EvaluatedRow], check: &DenseCheck) -> f64 {
    let (mu, lambda) = match problem.task().cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    let t = rows.last().map_or(0.0, |r| r.row.t) - rows.first().map_or(0.0, |r| r.row.t);
    mu * lambda * t + (1.0 - mu) * dense_energy(problem, rows, check)
}

/// The energy of the task's definition over sampled rows (trapezoid in time).
pub(crate) fn dense_energy(problem: &Problem, rows: &[EvaluatedRow], check: &DenseCheck) -> f64 {
    let trap = |f: &dyn Fn(&EvaluatedRow) -> f64| {
        rows.windows(2)
            .map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * (w[1].row.t - w[0].row.t))
            .sum::<f64>()
    };
    match problem.energy_definition() {
        EnergyDefinition::Electrical => check
            .actuator
            .as_ref()
            .map_or(f64::NAN, |a| a.electrical_energy_j),
        EnergyDefinition::Mechanical => {
            trap(&|r| r.id.forces.component_mul(&r.id.rates).abs().sum())
        }
        EnergyDefinition::Literal => trap(&|r| r.id.forces.dot(&r.id.rates)),
    }
}

/// The mixed-cost-optimal timing of the decision's path (`mixed.rs`) on `mixed_grid`
/// intervals with `mixed_levels` levels of `ṡ` (and the uniform clock's `1/t_f`), the
/// constraints tightened by the node margin; sampled and dense-checked like a re-timing.
pub(crate) fn mixed_timing(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
) -> Result<(types::Retimed, report::TimingReport), error::RetimeError> {
    let (mu, lambda) = match problem.task().cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    mixed_timing_weighted(problem, decision, o, mu * lambda, 1.0 - mu)
}

/// [`mixed_timing`] minimising `w_t·T + w_e·E` instead of the task's mixed cost.
fn mixed_timing_weighted(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
    w_t: f64,
    w_e: f64,
) -> Result<(types::Retimed, report::TimingReport), error::RetimeError> {
    let start = std::time::Instant::now();
    let path = path::path_of(problem, decision);
    let (grid, points) = path::uniform_points(problem, &path, o.mixed_grid)?;
    let m = problem.task().resolution.node_margin;
    let tp = path::timing_problem(problem, &grid, &points, m)?;
    let fastest = topp::solve(&tp, &topp::Options::default()).map_err(path::timing_error)?;
    let setup_time_s = start.elapsed().as_secs_f64();
    let tf = problem.travel_time(decision);
    let levels = mixed::levels(&tp, &fastest, o.mixed_levels, &[1.0 / (tf * tf)]);
    let solve = std::time::Instant::now();
    let g = mixed::optimal(problem, &tp, &points, &levels, w_t, w_e).ok_or_else(|| {
        error::RetimeError::Timing("no timing of this path on the levels of ṡ".into())
    })?;
    let solve_time_s = solve.elapsed().as_secs_f64();
    let samples = problem.task().resolution.check_samples;
    let rate_hz = (samples - 1) as f64 / g.solution.total_time;
    let (rows, failed) = sampling::sample_uniform(problem, &path, &g.solution, rate_hz, 1.0);
    let check = dense::check(problem, &rows, failed);
    // Three inner samples per interval, as the re-timing's own interval check.
    let interval_check = sampling::check_intervals(problem, &path, &g.solution, 3);
    let r = types::Retimed {
        solution: g.solution,
        rows,
        check,
        interval_check,
        refinements: 0,
        setup_time_s,
        solve_time_s,
        smooth: None,
        slowdown: 1.0,
        thermal_slowdown: 1.0,
        thermal: None,
        jerk: None,
        jerk_solution: None,
    };
    let options = types::RetimeOptions {
        grid: o.mixed_grid,
        rate_hz,
        margin: m,
        slowdown: 1.0,
        smooth: None,
        jerk: None,
    };
    let mut report = r.report(&options, problem.evaluate(decision).travel_time);
    report.method = "mixed-cost optimal (dynamic programming over (s, ṡ) levels)".into();
    Ok((r, report))
}

/// The dense check the constraint-point rounds work from, on the clock the plan will be
/// written with: under the time-optimal option the final timing's rows (with the
/// continuous singularity test), otherwise (or where the mixed cost keeps the uniform
/// clock) the uniform clock's. Returns the rows, the check and their clock.
pub(crate) fn rounds_check(
    problem: &Problem,
    decision: &[f64],
) -> (Vec<EvaluatedRow>, DenseCheck, Clock) {
    match final_rows_with_clock(problem, decision) {
        Some((rows, mut check, _, clock)) => {
            instants::apply_det_refinement(problem, decision, &mut check);
            (rows, check, clock)
        }
        None => {
            let (rows, check) = instants::dense_check(problem, decision);
            (rows, check, Clock::Uniform(problem.travel_time(decision)))
        }
    }
}
