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
    /// The jerk-limited timing for the final plan: the leg jerk limit, m/s³ (see
    /// [`crate::retime::RetimeOptions::jerk`]); the swarm scores the bang-bang optimum.
    /// Not written when absent, so task echoes stay as they were.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk: Option<f64>,
    /// Mixed cost: levels of `ṡ` of the final plan's mixed-cost-optimal timing
    /// (dynamic programming, `timing/mixed.rs`); 0 = not used.
    pub mixed_levels: usize,
    /// Mixed cost: grid intervals of that dynamic programme.
    pub mixed_grid: usize,
    /// Time cost: how the swarm prices a candidate path whose time-optimal timing breaks
    /// the actuators' RMS rating (`retime/rms_cap.rs`).
    pub swarm_rms: SwarmRms,
    /// Levels of `ṡ²` per grid point of the final re-timing's RMS dynamic programme
    /// (`retime/rms_dp.rs`); 0 = its default rule.
    pub rms_levels: usize,
    /// Mixed cost: plan the uniform-clock plan first and return a plan no worse than it in
    /// both travel time and energy (`dominance.rs`). Not written when off.
    #[serde(skip_serializing_if = "is_false")]
    pub dominate_uniform: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// How the swarm prices the RMS (thermal) rating under the time cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwarmRms {
    /// The pure time-optimal `T*`, with the RMS excess of that timing as a penalty.
    #[default]
    Penalty,
    /// The fastest member of the force-capped family that meets the rating
    /// (`retime/rms_cap.rs`): the path's RMS-limited time within that family.
    ForceCap,
}

/// Default `mixed_levels`: 600 levels of `ṡ²`, so that one step between neighbours at
/// the default grid is an `s̈` of about 2.5 % of the largest the time-optimal timing
/// reaches on the chapter's paths (the uniform clock's own level is always added).
pub(crate) const DEFAULT_MIXED_LEVELS: usize = 600;
/// Default `mixed_grid`: 200 intervals.
pub(crate) const DEFAULT_MIXED_GRID: usize = 200;

impl<'de> Deserialize<'de> for SwarmRms {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        match String::deserialize(d)?.as_str() {
            "penalty" => Ok(SwarmRms::Penalty),
            "force-cap" => Ok(SwarmRms::ForceCap),
            other => Err(D::Error::custom(format!(
                "swarm_rms: expected \"penalty\" or \"force-cap\", got \"{other}\""
            ))),
        }
    }
}

impl Default for TimeOptimalOptions {
    fn default() -> Self {
        TimeOptimalOptions {
            grid: 150,
            final_grid: 1000,
            smooth: None,
            jerk: None,
            mixed_levels: DEFAULT_MIXED_LEVELS,
            mixed_grid: DEFAULT_MIXED_GRID,
            swarm_rms: SwarmRms::default(),
            rms_levels: 0,
            dominate_uniform: false,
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
    if o.rms_levels == 1 || o.rms_levels > 20_000 {
        return Err(invalid(
            "timing.time-optimal.rms_levels",
            format!(
                "must be 0 (the default rule) or in [2, 20000], got {}",
                o.rms_levels
            ),
        ));
    }
    if o.dominate_uniform {
        match task.cost {
            CostSpec::Mixed { mu, .. } if mu > 0.0 && mu < 1.0 => {}
            _ => {
                return Err(invalid(
                    "timing.time-optimal.dominate_uniform",
                    "applies to the mixed cost with 0 < mu < 1 (the time and energy it compares are the mixed cost's two terms)",
                ));
            }
        }
    }
    if let Some(w) = o.smooth {
        if !(w > 0.0 && w <= 0.5) {
            return Err(invalid(
                "timing.time-optimal.smooth",
                format!("the window in s must be in (0, 0.5], got {w}"),
            ));
        }
    }
    if let Some(j) = o.jerk {
        if !(j > 0.0 && j <= retime::MAX_JERK) {
            return Err(invalid(
                "timing.time-optimal.jerk",
                format!(
                    "the leg jerk limit must be in (0, {:e}] m/s^3, got {j}",
                    retime::MAX_JERK
                ),
            ));
        }
        if o.smooth.is_some() {
            return Err(invalid(
                "timing.time-optimal.jerk",
                "a jerk limit and \"smooth\" exclude each other (the jerk-limited timing is already smooth)",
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
    let mut e = if uniform_is_better(problem, decision, &optimal) {
        problem.evaluate_uniform(decision)
    } else {
        optimal
    };
    if let Some(bound) = problem.dominance() {
        crate::dominance::price(problem, bound, &mut e);
    }
    e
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
    // `sign·det(Jacob)` at the grid points (not the constraint points), for the
    // continuous singularity test below.
    let (mut det_s, mut det_v) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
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
                    det_s.push(s);
                    det_v.push(pt.at_rest.det_jacobian * problem.det_sign());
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
    if v.det_sign_flips == 0 && v.singular_nodes == 0 && det_dips(problem, &path, &det_s, &det_v) {
        v.det_dips = 1;
    }
    pen += v.singular_nodes as f64 * SINGULAR_NODE_PENALTY
        + (v.det_sign_flips + v.det_dips) as f64 * SIGN_FLIP_NODE_PENALTY;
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
    let tp = retime::timing_problem_with(problem, &grid, &points, |j| margins[j]).ok();
    let sol = tp
        .as_ref()
        .and_then(|tp| topp::solve(tp, &topp::Options::default()).ok());
    let (Some(sol), Some(tp)) = (sol, tp.as_ref()) else {
        // No timing: priced like a force violation by how far the force limits would
        // have to be raised for a timing to exist (timing/relaxation.rs), and never
        // below a sign flip's penalty, so a timeable path always wins. Beyond the
        // largest factor tried, by that factor and the static excess on top.
        v.f_max += 1;
        let excess = match tp.as_ref().and_then(relaxation::timeable_force_factor) {
            Some(k) => (k - 1.0) * lim.f_max,
            None => (relaxation::MAX_FORCE_FACTOR - 1.0) * lim.f_max + static_excess.max(0.0),
        };
        let p = penalty(style, w[4], excess, lim.f_max, &mut 0);
        return failed(pen + SIGN_FLIP_NODE_PENALTY + p, v);
    };
    let (mu, lambda) = match task.cost {
        CostSpec::Mixed { mu, .. } => (mu, problem.lambda()),
        _ => (1.0, 1.0),
    };
    let (sol, kappa) = match task.cost {
        CostSpec::Mixed { .. } => {
            let kappa = (problem.travel_time(decision) / sol.total_time).max(1.0);
            (sol, kappa)
        }
        // The path's RMS-limited time within the force-capped family, where the optimum
        // breaks the rating (the thermal penalty below then sees a timing that meets it).
        _ if o.swarm_rms == SwarmRms::ForceCap => {
            match retime::fastest_capped(problem.robot(), tp, &sol, &points, m) {
                // A hair slower than the exact slow-down, so that rounding leaves the
                // RMS at or below the rating rather than 1e-16 above it (a penalty).
                Some(c) => (c.solution, c.slowdown * (1.0 + 1e-9)),
                None => (sol, 1.0),
            }
        }
        _ => (sol, 1.0),
    };
    let t_star = sol.total_time;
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
        pseudo_cost: crate::problem::pseudo_cost_of(pseudo_cost),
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

/// Golden-section steps per local minimum of `sign·det(Jacob)` on the timing grid: the
/// bracket (two grid intervals, 1/75 of the path at the default 150) shrinks by
/// `0.618^30 ≈ 5e-7` of itself, to about 1e-8 of the path, finer than the dense check's
/// 20,001 samples (5e-5).
const DET_GOLDEN_ITERATIONS: usize = 30;

/// Whether the path's `sign·det(Jacob)` (samples `vals` at the grid points `ts`, none of
/// them singular or of the other sign) falls below the dense check's near-zero threshold
/// ([`Problem::near_zero_det`]) at a grid point or between two: the continuous
/// singularity test of the dense check (`constraints::refine_det`) on the timing grid.
/// Without it a path may cross a singularity and come back between two grid points,
/// where its forces peak in an instant no grid point sees, and price as fast
/// (`time-optimal.json` seed 6 refined to such a path at 2.27 s; docs/planner.md, "The
/// singularity test between the timing grid's points").
fn det_dips(problem: &Problem, path: &spline::RestToRestSpline, ts: &[f64], vals: &[f64]) -> bool {
    let mut p = vec![0.0; problem.dim()];
    let g = |s: f64| crate::constraints::det_signed_at(problem, path, s, &mut p);
    let (min, _, _) = crate::constraints::refine_minima(ts, vals, g, DET_GOLDEN_ITERATIONS);
    min < problem.near_zero_det()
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

mod final_plan;
mod relaxation;
#[cfg(test)]
use final_plan::mixed_timing;
pub(crate) use final_plan::{Clock, dense_cost, dense_energy, final_rows, rounds_check};
pub(crate) mod mixed;
#[cfg(test)]
mod tests;
