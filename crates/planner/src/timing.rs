//! The task option `"timing"`: the uniform clock (`t = s·t_f`, the chapter's) or the
//! time-optimal timing of each candidate path (issue 10), and the evaluation of a
//! decision vector under the latter.
//!
//! Under `"time-optimal"` the swarm still searches the free control points (and the
//! `t_f` coordinate of a free time); each candidate path is timed time-optimally on a
//! coarse grid (`grid`, default 150 intervals) under the leg-rate, leg-acceleration and
//! force limits (tightened by `resolution.node_margin`, as the uniform clock's node
//! checks are), and
//! - the `time` cost is that optimal time `T*(path)` (the decision's `t_f` is unused);
//! - the `mixed` cost uses the optimal timing slowed uniformly by `κ = max(1, t_f/T*)`
//!   (`s(t) = s*(t/κ)`: rates scale by `1/κ`, accelerations by `1/κ²`, so their limits
//!   still hold; forces move linearly in `1/κ²` from the optimal to the static ones, so
//!   they are checked again at the nodes): travel time `κ·T*`, energy that of the slowed
//!   timing. The decision's `t_f` is thus the requested travel time, raised to `T*` when
//!   it asks for less. Where the uniform clock at the requested `t_f` prices lower (a
//!   smooth uniform profile can spend less energy than a slowed bang-bang one), the path
//!   is scored, and the final plan timed, by the uniform clock instead, so the option is
//!   never worse than the uniform clock for the same path.
//!
//! Length limits and `det(Jacob)` do not depend on the timing; they are checked at the
//! grid points with the usual penalties. The final plan is re-timed on `final_grid`
//! (default 1000) intervals with interval refinement and dense-checked
//! ([`crate::retime::retime`]).

use serde::{Deserialize, Serialize};

use crate::Problem;
use crate::problem::{
    Evaluation, SIGN_FLIP_NODE_PENALTY, SINGULAR_NODE_PENALTY, ViolationCounts, penalty,
};
use crate::retime::{self, PathPoint};
use crate::task::{CostSpec, EnergyDefinition, LengthMeasure, Task, TaskError, invalid};

/// How the path is timed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum TimingSpec {
    /// `t = s·t_f` (the chapter's).
    #[default]
    Uniform,
    /// The time-optimal timing of every candidate path.
    TimeOptimal(TimeOptimalOptions),
}

/// Options of `{"time-optimal": {...}}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeOptimalOptions {
    /// Grid intervals for each candidate inside the swarm.
    pub grid: usize,
    /// Grid intervals for the final plan.
    pub final_grid: usize,
    /// The smooth option for the final plan (window in `s`, see
    /// [`crate::retime::RetimeOptions::smooth`]); the swarm scores the bang-bang optimum.
    pub smooth: Option<f64>,
    /// Mixed cost: levels of `ṡ` of the final plan's mixed-cost-optimal timing
    /// (dynamic programming, `timing/mixed.rs`); 0 = not used.
    pub mixed_levels: usize,
    /// Mixed cost: grid intervals of that dynamic programme.
    pub mixed_grid: usize,
}

/// Default `mixed_levels`: 80 levels of `ṡ` put the uniform clock's own level (always
/// added) among steps of 1.3 % of the fastest speed.
pub(crate) const DEFAULT_MIXED_LEVELS: usize = 80;
/// Default `mixed_grid`: 200 intervals (the programme's `N·K²` steps take about a tenth
/// of a second at the default levels).
pub(crate) const DEFAULT_MIXED_GRID: usize = 200;

impl Default for TimeOptimalOptions {
    fn default() -> Self {
        TimeOptimalOptions {
            grid: 150,
            final_grid: 1000,
            smooth: None,
            mixed_levels: DEFAULT_MIXED_LEVELS,
            mixed_grid: DEFAULT_MIXED_GRID,
        }
    }
}

impl Serialize for TimingSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            TimingSpec::Uniform => s.serialize_str("uniform"),
            TimingSpec::TimeOptimal(o) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("time-optimal", o)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for TimingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let v = serde_json::Value::deserialize(d)?;
        let expected = "expected \"uniform\", \"time-optimal\" or {\"time-optimal\": {\"grid\": .., \"final_grid\": ..}}";
        match &v {
            serde_json::Value::String(s) if s == "uniform" => Ok(TimingSpec::Uniform),
            serde_json::Value::String(s) if s == "time-optimal" => {
                Ok(TimingSpec::TimeOptimal(TimeOptimalOptions::default()))
            }
            serde_json::Value::Object(m) if m.len() == 1 && m.contains_key("time-optimal") => {
                let o = serde_json::from_value(m["time-optimal"].clone())
                    .map_err(|e| D::Error::custom(format!("timing.time-optimal: {e}")))?;
                Ok(TimingSpec::TimeOptimal(o))
            }
            other => Err(D::Error::custom(format!("timing: {expected}, got {other}"))),
        }
    }
}

/// Check the timing option against the rest of the task.
pub(crate) fn validate(task: &Task) -> Result<(), TaskError> {
    let TimingSpec::TimeOptimal(o) = task.timing else {
        return Ok(());
    };
    if !matches!(task.cost, CostSpec::Time | CostSpec::Mixed { .. }) {
        return Err(invalid(
            "timing",
            "\"time-optimal\" applies to the time and mixed costs (a force or energy cost at the fastest timing is not what either asks for)",
        ));
    }
    if !matches!(task.time, crate::TimeSpec::Free { .. }) {
        return Err(invalid(
            "timing",
            "\"time-optimal\" chooses the travel time: it needs \"time\": {\"free\": {...}}",
        ));
    }
    for (name, v) in [
        ("timing.time-optimal.grid", o.grid),
        ("timing.time-optimal.final_grid", o.final_grid),
        ("timing.time-optimal.mixed_grid", o.mixed_grid),
    ] {
        if !(2..=100_000).contains(&v) {
            return Err(invalid(name, format!("must be in [2, 100000], got {v}")));
        }
    }
    if o.mixed_levels == 1 || o.mixed_levels > 2000 {
        return Err(invalid(
            "timing.time-optimal.mixed_levels",
            format!("must be 0 (off) or in [2, 2000], got {}", o.mixed_levels),
        ));
    }
    if let Some(w) = o.smooth {
        if !(w > 0.0 && w <= 0.5) {
            return Err(invalid(
                "timing.time-optimal.smooth",
                format!("the window in s must be in (0, 0.5], got {w}"),
            ));
        }
    }
    Ok(())
}

/// The pseudo-cost of a decision under the `"time-optimal"` option: the optimal timing
/// (slowed to the requested `t_f` under the mixed cost); under the mixed cost, the
/// uniform clock at the requested `t_f` instead where it prices lower (see the module
/// docs).
pub(crate) fn evaluate(problem: &Problem, decision: &[f64], o: &TimeOptimalOptions) -> Evaluation {
    let optimal = evaluate_optimal(problem, decision, o);
    if uniform_is_better(problem, decision, &optimal) {
        return problem.evaluate_uniform(decision);
    }
    optimal
}

/// Under the mixed cost: does the uniform clock at the decision's `t_f` price lower than
/// the (slowed) optimal timing `optimal`? Always `false` for the time cost.
fn uniform_is_better(problem: &Problem, decision: &[f64], optimal: &Evaluation) -> bool {
    matches!(problem.task().cost, CostSpec::Mixed { .. })
        && problem.evaluate_uniform(decision).pseudo_cost < optimal.pseudo_cost
}

/// The pseudo-cost of a decision under the (slowed) optimal timing.
fn evaluate_optimal(problem: &Problem, decision: &[f64], o: &TimeOptimalOptions) -> Evaluation {
    let task = problem.task();
    let lim = task.limits;
    let m = task.resolution.node_margin;
    let w = task.penalty.weights;
    let style = task.penalty.style;
    let path = retime::path_of(problem, decision);
    let n = o.grid;
    let dim = problem.dim();
    let mut buf = [vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]];
    let mut v = ViolationCounts::default();
    let mut pen = 0.0;
    let mut grid = Vec::with_capacity(n + 1);
    let mut points: Vec<PathPoint> = Vec::with_capacity(n + 1);
    let offset = |i: usize| match lim.length_applies_to {
        LengthMeasure::Leg => 0.0,
        LengthMeasure::Stroke => problem.robot().legs()[i].upper_length,
    };
    let (mut min_len, mut max_len) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
    let mut static_excess: f64 = 0.0;
    // Joint-angle and leg-interference limits depend on the path only, not on its timing:
    // the grid points are grouped into the spline's segments and priced as the uniform
    // clock prices its Simpson nodes.
    let n_seg = problem.n_segments();
    let mut machine = crate::machine::NodeTracker::screened(problem.robot(), n_seg, m);
    // The timing grid: `n` equal intervals, and the constraint points (path parameters,
    // see `rounds.rs`) with their own margin. At the points only the timing's limits are
    // added here; their timing-independent limits are priced below, by `point_penalty`.
    let pm = problem.point_margin();
    let mut margins: Vec<f64> = Vec::with_capacity(n + 1);
    let mut kin = dynamics::Kinematics::default();
    for (s, is_point) in timing_grid(n, problem.constraint_points()) {
        match retime::path_point_with_kinematics(problem, &path, s, &mut buf, &mut kin) {
            Ok(pt) => {
                if !is_point {
                    if let Some(tracker) = &mut machine {
                        let seg = ((s * n_seg as f64) as usize).min(n_seg - 1);
                        tracker.observe_kinematics(problem.robot(), seg, &kin);
                    }
                    if pt.at_rest.det_jacobian.signum() != problem.det_sign() {
                        v.det_sign_flips += 1;
                    }
                    for i in 0..6 {
                        let l = pt.at_rest.lengths[i] - offset(i);
                        min_len[i] = min_len[i].min(l);
                        max_len[i] = max_len[i].max(l);
                    }
                }
                let mj = if is_point { pm } else { m };
                static_excess =
                    static_excess.max(pt.at_rest.forces.amax() - lim.f_max * (1.0 - mj));
                grid.push(s);
                points.push(pt);
                margins.push(mj);
            }
            Err(_) => v.singular_nodes += 1,
        }
    }
    pen += crate::constraints::point_penalty(
        problem,
        &path,
        crate::constraints::PointLimits::Geometric,
        &mut v,
    );
    for i in 0..6 {
        if min_len[i].is_finite() {
            pen += penalty(
                style,
                w[0],
                lim.l_min * (1.0 + m) - min_len[i],
                lim.l_max,
                &mut v.l_min,
            );
            pen += penalty(
                style,
                w[1],
                max_len[i] - lim.l_max * (1.0 - m),
                lim.l_max,
                &mut v.l_max,
            );
        }
    }
    if let Some(tracker) = &machine {
        pen += tracker.penalty(problem.robot(), style, m, &mut v);
    }
    pen += v.singular_nodes as f64 * SINGULAR_NODE_PENALTY
        + v.det_sign_flips as f64 * SIGN_FLIP_NODE_PENALTY;
    let t_cap = match task.time {
        crate::TimeSpec::Free { max, .. } => max,
        crate::TimeSpec::Fixed(t) => t,
    };
    let failed = |pen: f64, v: ViolationCounts| Evaluation {
        pseudo_cost: pen,
        cost: t_cap,
        penalty: pen,
        force_integral: f64::NAN,
        actuator_energy: f64::NAN,
        literal_energy: f64::NAN,
        electrical_energy: None,
        travel_time: t_cap,
        violations: v,
    };
    if v.singular_nodes > 0 || grid.len() < 2 {
        return failed(pen.max(SINGULAR_NODE_PENALTY), v);
    }
    // The tightening of the in-swarm node checks applies to the timing's limits too.
    let solution = retime::timing_problem_with(problem, &grid, &points, |j| margins[j])
        .ok()
        .and_then(|tp| topp::solve(&tp, &topp::Options::default()).ok());
    let Some(sol) = solution else {
        // No timing: priced like a force violation by the static excess (graded), and
        // never below a sign flip's penalty, so a timeable path always wins.
        v.f_max += 1;
        let p = penalty(style, w[4], static_excess.max(0.0), lim.f_max, &mut 0);
        return failed(pen + SIGN_FLIP_NODE_PENALTY + p, v);
    };
    let t_star = sol.total_time;
    let (mu, lambda) = match task.cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    let kappa = match task.cost {
        CostSpec::Mixed { .. } => (problem.travel_time(decision) / t_star).max(1.0),
        _ => 1.0,
    };
    let (force, act, lit, max_f) = integrals(&sol, &points, kappa);
    // Slowing moves the forces towards the static ones, which may exceed f_max where the
    // optimal timing needed its dynamic forces to stay within it: price that at the nodes.
    pen += penalty(
        style,
        w[4],
        max_f - lim.f_max * (1.0 - m),
        lim.f_max,
        &mut v.f_max,
    );
    let travel_time = kappa * t_star;
    let (electrical_energy, drive_pen) = crate::actuation::timed(
        problem.robot(),
        &sol,
        &points,
        kappa,
        m,
        style,
        w[4],
        &mut v,
    );
    pen += drive_pen;
    let energy = match problem.energy_definition() {
        EnergyDefinition::Mechanical => act,
        EnergyDefinition::Literal => lit,
        EnergyDefinition::Electrical => electrical_energy.unwrap_or(f64::NAN),
    };
    let cost = match task.cost {
        CostSpec::Mixed { .. } => mu * lambda * travel_time + (1.0 - mu) * energy,
        _ => travel_time,
    };
    let pseudo_cost = cost + pen;
    Evaluation {
        pseudo_cost: if pseudo_cost.is_nan() {
            f64::INFINITY
        } else {
            pseudo_cost
        },
        cost,
        penalty: pen,
        force_integral: force,
        actuator_energy: act,
        literal_energy: lit,
        electrical_energy,
        travel_time,
        violations: v,
    }
}

/// The swarm's timing grid: `n` equal intervals of `s`, merged with the constraint
/// points `extra` (clamped into `[0, 1]`; one closer than `1e-9` to a grid point is that
/// grid point, as a zero-length interval has no timing); `(s, is_constraint_point)` in
/// increasing `s`.
pub(crate) fn timing_grid(n: usize, extra: &[f64]) -> Vec<(f64, bool)> {
    let mut out: Vec<(f64, bool)> = (0..=n).map(|j| (j as f64 / n as f64, false)).collect();
    for &s in extra {
        let s = s.clamp(0.0, 1.0);
        let k = out.partition_point(|p| p.0 < s);
        let near = |q: usize| out.get(q).is_some_and(|p| (p.0 - s).abs() < 1e-9);
        if near(k) || (k > 0 && near(k - 1)) {
            continue;
        }
        out.insert(k, (s, true));
    }
    out
}

/// `∫Σ|f|dt`, `∫Σ|f l̇|dt`, `∫fᵀl̇ dt` of the optimal timing slowed by `κ`, trapezoid in
/// time over the grid (node `j` with the `s̈` of the interval it starts, the last node
/// with the last interval's), and the largest `|f_i|` at the nodes.
fn integrals(sol: &topp::Solution, points: &[PathPoint], kappa: f64) -> (f64, f64, f64, f64) {
    let k2 = 1.0 / (kappa * kappa);
    let n = sol.u.len();
    let node = |j: usize| {
        let pt = &points[j];
        let u = sol.u[j.min(n - 1)] * k2;
        let x = sol.x[j] * k2;
        let f = pt.a * u + pt.b * x + pt.at_rest.forces;
        let ld = pt.dl * x.sqrt();
        let p = f.component_mul(&ld);
        (f.abs().sum(), p.abs().sum(), p.sum(), f.amax())
    };
    let (mut acc, mut prev) = ((0.0, 0.0, 0.0), node(0));
    let mut max_f = prev.3;
    for j in 0..n {
        let next = node(j + 1);
        max_f = max_f.max(next.3);
        let dt = kappa * (sol.t[j + 1] - sol.t[j]);
        acc.0 += 0.5 * (prev.0 + next.0) * dt;
        acc.1 += 0.5 * (prev.1 + next.1) * dt;
        acc.2 += 0.5 * (prev.2 + next.2) * dt;
        prev = next;
    }
    (acc.0, acc.1, acc.2, max_f)
}

/// The final plan under the time-optimal timing: re-time the best path on `final_grid`
/// with refinement (slowed to the requested time under the mixed cost), sampled with as
/// many rows as the uniform check would have.
pub(crate) fn finish(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
) -> Result<(retime::Retimed, retime::TimingReport), retime::RetimeError> {
    let samples = problem.task().resolution.check_samples;
    // First a solve for the time, to set the rate so the rows number `check_samples`.
    let mut options = retime::RetimeOptions {
        grid: o.final_grid,
        rate_hz: 1.0,
        margin: retime::DEFAULT_RETIME_MARGIN,
        slowdown: 1.0,
        smooth: o.smooth,
    };
    let probe = retime::retime(problem, decision, &options)?;
    let t_star = probe.solution.total_time * probe.slowdown;
    // The mixed cost's timing: the requested travel time, raised to the optimum.
    if let CostSpec::Mixed { .. } = problem.task().cost {
        options.slowdown = (problem.travel_time(decision) / t_star).max(1.0);
    }
    options.rate_hz = (samples - 1) as f64 / (t_star * options.slowdown);
    let r = retime::retime(problem, decision, &options)?;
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
    Timed(topp::Solution, f64),
}

impl Clock {
    /// The path parameter at time `t`.
    pub(crate) fn s_at(&self, t: f64) -> f64 {
        match self {
            Clock::Uniform(tf) if *tf > 0.0 => (t / tf).clamp(0.0, 1.0),
            Clock::Uniform(_) => 0.0,
            Clock::Timed(sol, kappa) => sol.state_at(t / kappa).s,
        }
    }
}

/// The final rows of a plan, their dense check and the timing report.
type FinalRows = (
    Vec<crate::trajectory::EvaluatedRow>,
    crate::DenseCheck,
    Option<retime::TimingReport>,
);

/// Rows, dense check and timing report of the final plan under the time-optimal timing;
/// `None` under the uniform clock. If the best path cannot be re-timed (the swarm found
/// no timeable path), its uniform-clock rows are checked instead and the failure is
/// added to the violations.
pub(crate) fn final_rows(problem: &Problem, decision: &[f64]) -> Option<FinalRows> {
    final_rows_with_clock(problem, decision).map(|(rows, check, report, _)| (rows, check, report))
}

/// [`final_rows`] and the rows' clock.
fn final_rows_with_clock(
    problem: &Problem,
    decision: &[f64],
) -> Option<(
    Vec<crate::trajectory::EvaluatedRow>,
    crate::DenseCheck,
    Option<retime::TimingReport>,
    Clock,
)> {
    let TimingSpec::TimeOptimal(o) = problem.task().timing else {
        return None;
    };
    if let CostSpec::Mixed { .. } = problem.task().cost {
        return mixed_final(problem, decision, &o);
    }
    Some(match finish(problem, decision, &o) {
        Ok((r, report)) => {
            let clock = Clock::Timed(r.solution, r.slowdown);
            (r.rows, r.check, Some(report), clock)
        }
        Err(e) => {
            let n = problem.task().resolution.check_samples;
            let (rows, failed) = crate::sample(problem, decision, n);
            let mut check = crate::check(problem, &rows, failed);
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
/// [`uniform_is_better`], if none does). `None` = the uniform clock.
fn mixed_final(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
) -> Option<(
    Vec<crate::trajectory::EvaluatedRow>,
    crate::DenseCheck,
    Option<retime::TimingReport>,
    Clock,
)> {
    let (rows_u, check_u) = crate::rounds::dense_check(problem, decision);
    let tf_u = problem.travel_time(decision);
    let entry =
        |name: &str, rows: &[crate::trajectory::EvaluatedRow], check: &crate::DenseCheck| {
            retime::TimingCandidate {
                timing: name.into(),
                t_f: rows.last().map_or(0.0, |r| r.row.t),
                energy_j: dense_energy(problem, rows, check),
                cost: dense_cost(problem, rows, check),
                feasible: check.feasible,
            }
        };
    let mut compared = vec![entry("uniform", &rows_u, &check_u)];
    let mut best: Option<(f64, Option<(retime::Retimed, retime::TimingReport)>)> =
        check_u.feasible.then(|| (compared[0].cost, None));
    let candidates = [
        ("slowed time-optimal", finish(problem, decision, o).ok()),
        (
            "mixed-cost optimal",
            if o.mixed_levels > 0 && o.smooth.is_none() {
                mixed_timing(problem, decision, o).ok()
            } else {
                None
            },
        ),
    ];
    for (name, c) in candidates {
        let Some(mut c) = c else { continue };
        crate::constraints::apply_det_refinement(problem, decision, &mut c.0.check);
        let e = entry(name, &c.0.rows, &c.0.check);
        let cost = e.cost;
        compared.push(e);
        if !c.0.check.feasible {
            continue;
        }
        if best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((cost, Some(c)));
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
    chosen.map(|(r, report)| {
        let clock = Clock::Timed(r.solution, r.slowdown);
        (r.rows, r.check, Some(report), clock)
    })
}

/// The mixed cost `μλ·T + (1 − μ)·E` of sampled rows (trapezoid in time; electrical
/// energy from the dense actuator check).
pub(crate) fn dense_cost(
    problem: &Problem,
    rows: &[crate::trajectory::EvaluatedRow],
    check: &crate::DenseCheck,
) -> f64 {
    let (mu, lambda) = match problem.task().cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    let t = rows.last().map_or(0.0, |r| r.row.t) - rows.first().map_or(0.0, |r| r.row.t);
    mu * lambda * t + (1.0 - mu) * dense_energy(problem, rows, check)
}

/// The energy of the task's definition over sampled rows (trapezoid in time).
pub(crate) fn dense_energy(
    problem: &Problem,
    rows: &[crate::trajectory::EvaluatedRow],
    check: &crate::DenseCheck,
) -> f64 {
    let trap = |f: &dyn Fn(&crate::trajectory::EvaluatedRow) -> f64| {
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
) -> Result<(retime::Retimed, retime::TimingReport), retime::RetimeError> {
    let start = std::time::Instant::now();
    let path = retime::path_of(problem, decision);
    let (grid, points) = retime::uniform_points(problem, &path, o.mixed_grid)?;
    let m = problem.task().resolution.node_margin;
    let tp = retime::timing_problem(problem, &grid, &points, m)?;
    let fastest = topp::solve(&tp, &topp::Options::default()).map_err(retime::timing_error)?;
    let setup_time_s = start.elapsed().as_secs_f64();
    let top = fastest.x.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
    let tf = problem.travel_time(decision);
    let levels = mixed::levels(top, o.mixed_levels, &[1.0 / tf]);
    let (mu, lambda) = match problem.task().cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    let solve = std::time::Instant::now();
    let g =
        mixed::optimal(problem, &tp, &points, &levels, mu * lambda, 1.0 - mu).ok_or_else(|| {
            retime::RetimeError::Timing("no timing of this path on the levels of ṡ".into())
        })?;
    let solve_time_s = solve.elapsed().as_secs_f64();
    let samples = problem.task().resolution.check_samples;
    let rate_hz = (samples - 1) as f64 / g.solution.total_time;
    let (rows, failed) = retime::sample_uniform(problem, &path, &g.solution, rate_hz, 1.0);
    let check = crate::check(problem, &rows, failed);
    // Three inner samples per interval, as the re-timing's own interval check.
    let interval_check = retime::check_intervals(problem, &path, &g.solution, 3);
    let r = retime::Retimed {
        solution: g.solution,
        rows,
        check,
        interval_check,
        refinements: 0,
        setup_time_s,
        solve_time_s,
        smooth: None,
        slowdown: 1.0,
    };
    let options = retime::RetimeOptions {
        grid: o.mixed_grid,
        rate_hz,
        margin: m,
        slowdown: 1.0,
        smooth: None,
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
) -> (
    Vec<crate::trajectory::EvaluatedRow>,
    crate::DenseCheck,
    Clock,
) {
    match final_rows_with_clock(problem, decision) {
        Some((rows, mut check, _, clock)) => {
            crate::constraints::apply_det_refinement(problem, decision, &mut check);
            (rows, check, clock)
        }
        None => {
            let (rows, check) = crate::rounds::dense_check(problem, decision);
            (rows, check, Clock::Uniform(problem.travel_time(decision)))
        }
    }
}

pub(crate) mod mixed;
#[cfg(test)]
mod tests;
