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
//! ([`crate::retime::solve::retime`]).

use crate::base::path_point::PathPoint;
use crate::base::penalty::Evaluation;
use crate::base::penalty::SIGN_FLIP_NODE_PENALTY;
use crate::base::penalty::SINGULAR_NODE_PENALTY;
use crate::base::penalty::ViolationCounts;
use crate::base::penalty::penalty;
use crate::base::penalty::pseudo_cost_of;
use crate::model::actuation;
use crate::model::machine::NodeTracker;
use crate::model::problem::Problem;
use crate::model::problem::path;
use crate::model::problem::points;
use crate::model::problem::points::PointLimits;
use crate::model::problem::price;
use crate::model::relaxation;
use crate::model::rms_cap;
use task::{CostSpec, EnergyDefinition, LengthMeasure, SwarmRms, TimeOptimalOptions};

impl Problem {
    /// The pseudo-cost of a decision under `"time-optimal"` ([`evaluate`]); what
    /// [`Problem::evaluate`] returns under that option.
    pub(crate) fn evaluate_time_optimal(
        &self,
        decision: &[f64],
        o: &TimeOptimalOptions,
    ) -> Evaluation {
        evaluate(self, decision, o)
    }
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
        price::price(problem, bound, &mut e);
    }
    e
}

/// Under the mixed cost: does the uniform clock at the decision's `t_f` price lower than
/// the (slowed) optimal timing `optimal`? Always `false` for the time cost.
pub(crate) fn uniform_is_better(problem: &Problem, decision: &[f64], optimal: &Evaluation) -> bool {
    matches!(problem.task().cost, CostSpec::Mixed { .. })
        && problem.evaluate_uniform(decision).pseudo_cost < optimal.pseudo_cost
}

/// The pseudo-cost of a decision under the (slowed) optimal timing.
pub(crate) fn evaluate_optimal(
    problem: &Problem,
    decision: &[f64],
    o: &TimeOptimalOptions,
) -> Evaluation {
    let task = problem.task();
    let lim = task.limits;
    let m = task.resolution.node_margin;
    let w = task.penalty.weights;
    let style = task.penalty.style;
    let path = path::path_of(problem, decision);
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
    let mut machine = NodeTracker::screened(problem.robot(), n_seg, m);
    // The timing grid: `n` equal intervals, and the constraint points (path parameters,
    // see `search/rounds.rs`) with their own margin. At the points only the timing's limits are
    // added here; their timing-independent limits are priced below, by `point_penalty`.
    let pm = problem.point_margin();
    let mut margins: Vec<f64> = Vec::with_capacity(n + 1);
    let mut kin = dynamics::Kinematics::default();
    // `sign·det(Jacob)` at the grid points (not the constraint points), for the
    // continuous singularity test below.
    let (mut det_s, mut det_v) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
    for (s, is_point) in timing_grid(n, problem.constraint_points()) {
        match path::path_point_with_kinematics(problem, &path, s, &mut buf, &mut kin) {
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
    pen += points::point_penalty(problem, &path, PointLimits::Geometric, &mut v);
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
        task::TimeSpec::Free { max, .. } => max,
        task::TimeSpec::Fixed(t) => t,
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
    let tp = path::timing_problem_with(problem, &grid, &points, |j| margins[j]).ok();
    let sol = tp
        .as_ref()
        .and_then(|tp| topp::solve(tp, &topp::Options::default()).ok());
    let (Some(sol), Some(tp)) = (sol, tp.as_ref()) else {
        // No timing: priced like a force violation by how far the force limits would
        // have to be raised for a timing to exist (model/relaxation.rs), and never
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
            match rms_cap::fastest_capped(problem.robot(), tp, &sol, &points, m) {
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
    let (electrical_energy, drive_pen) = actuation::timed(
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
        pseudo_cost: pseudo_cost_of(pseudo_cost),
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
/// (`time-optimal.json` seed 6 refined to such a path at 2.27 s; docs/log/planner.md, "The
/// singularity test between the timing grid's points").
fn det_dips(problem: &Problem, path: &spline::RestToRestSpline, ts: &[f64], vals: &[f64]) -> bool {
    let mut p = vec![0.0; problem.dim()];
    let g = |s: f64| points::det_signed_at(problem, path, s, &mut p);
    let (min, _, _) = points::refine_minima(ts, vals, g, DET_GOLDEN_ITERATIONS);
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

#[cfg(test)]
pub(crate) mod tests;
