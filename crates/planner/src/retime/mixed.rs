//! The mixed cost's own timing of a path (issue 10): the timing that minimises
//! `w_t·T + w_e·E` along a fixed path, by dynamic programming over (grid point, `ṡ`
//! level).
//!
//! The state at grid point `j` is `ṡ_j`, one of the shared levels `ṡ_k` (ascending,
//! the first 0); a step from `(j, a)` to `(j + 1, b)` has the constant `s̈ = (ṡ_b² −
//! ṡ_a²)/(2Δ_j)` of TOPP-RA's interpolation and takes `dt = 2Δ_j/(ṡ_a + ṡ_b)`. It is
//! allowed when the timing problem's constraints (leg accelerations, forces, and the
//! leg-rate bound on `ṡ²`, with their margins) hold at both ends with that `s̈`, as the
//! time-optimal timing's intervals must. Its cost is `w_t·dt` plus `w_e` times the
//! trapezoid of the node powers `P(s, ṡ², s̈)` (the energy definition's integrand: supply
//! power with regeneration, `Σ|f l̇|` or `Σ f l̇`). At the ends `ṡ` is 0 or the uniform
//! clock's `1/t_f`: the path's `x'(s)` vanishes there, so the robot is at rest whatever
//! `ṡ`, but larger end speeds only exploit the grid (see [`levels`]).
//!
//! The optimum over this family is exact (up to the levels): with `ṡ = 1/T` among the
//! levels, the uniform clock at `T` is a member, so the DP's cost is never above the
//! uniform clock's on the same grid ([`grid_timing`] prices any member the same way).
//! Cost: at most `N·K²` steps (only those within the acceleration window are tried),
//! each 12 power terms; the RMS (thermal) limit, an integral, is not
//! a step constraint: under this cost it is left to the dense check, and the re-timing
//! meets it with the same DP under a Lagrangian stage cost ([`dp`], `retime/rms_dp.rs`).

use dynamics::nalgebra::Vector6;

use crate::base::path_point::PathPoint;
use crate::model::problem::Problem;
use task::EnergyDefinition;

/// A timing on the grid and its parts.
#[derive(Debug, Clone)]
pub(crate) struct GridTiming {
    /// The timing in the form of a time-optimal solution (no controllable sets).
    pub(crate) solution: topp::Solution,
    /// `w_t·T + w_e·E` on the grid.
    pub(crate) cost: f64,
    /// Energy on the grid (trapezoid), J.
    #[cfg_attr(not(test), allow(dead_code))] // read by the tests
    pub(crate) energy: f64,
}

/// The power integrand at one node: `f = a s̈ + b ṡ² + c`, `l̇ = l'·ṡ`.
fn power(problem: &Problem, pt: &PathPoint, x: f64, u: f64) -> f64 {
    let f: Vector6<f64> = pt.a * u + pt.b * x + pt.at_rest.forces;
    let ld: Vector6<f64> = pt.dl * x.max(0.0).sqrt();
    match (problem.energy_definition(), problem.robot().actuators()) {
        (EnergyDefinition::Electrical, Some(acts)) => {
            (0..6).map(|i| acts[i].drawn(f[i], ld[i])).sum()
        }
        (EnergyDefinition::Literal, _) => f.dot(&ld),
        _ => f.component_mul(&ld).abs().sum(),
    }
}

/// The range of `s̈` the constraints of point `j` allow at `ṡ² = x` (`None`: none, or
/// `x` above the point's speed bound). A relative `1e-12` slack on the speed bound and
/// the constraint sides keeps a level exactly on a bound (the uniform clock's, say)
/// inside it against rounding.
fn u_range(tp: &topp::Problem, j: usize, x: f64) -> Option<(f64, f64)> {
    if x > tp.x_max(j) * (1.0 + 1e-12) {
        return None;
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for c in tp.constraints(j) {
        let rest = c.b * x + c.c;
        let slack = 1e-12 * (c.lo.abs().max(c.hi.abs()));
        let (l, h) = (c.lo - slack - rest, c.hi + slack - rest);
        if c.a == 0.0 {
            if l > 0.0 || h < 0.0 {
                return None;
            }
        } else if c.a > 0.0 {
            lo = lo.max(l / c.a);
            hi = hi.min(h / c.a);
        } else {
            lo = lo.max(h / c.a);
            hi = hi.min(l / c.a);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The timing of `tp`'s grid that minimises `w_t·T + w_e·E` over the levels `xs[j]`
/// (`ṡ²` values at grid point `j`, ascending, non-negative); `None` when no sequence of
/// levels satisfies the constraints.
pub(crate) fn optimal(
    problem: &Problem,
    tp: &topp::Problem,
    points: &[PathPoint],
    xs: &[Vec<f64>],
    w_t: f64,
    w_e: f64,
) -> Option<GridTiming> {
    let (x, best) = dp(tp, xs, |j, xa, xb, u, dt| {
        let mut c = w_t * dt;
        if w_e != 0.0 {
            let p = power(problem, &points[j], xa, u) + power(problem, &points[j + 1], xb, u);
            c += w_e * 0.5 * p * dt;
        }
        c
    })?;
    let timing = grid_timing(problem, tp.grid(), points, &x, w_t, w_e);
    debug_assert!((timing.cost - best).abs() <= 1e-9 * best.abs().max(1.0));
    Some(timing)
}

/// The DP over (grid point, level) shared by the mixed cost's timing and the RMS-limited
/// minimum-time timing (`retime/rms_dp.rs`): the sequence of levels `xs[j][·]` that
/// minimises the sum of `stage(j, x_a, x_b, s̈, dt)` over the steps from point `j` to
/// `j + 1` that the constraints of both ends allow (see the module doc). Returns the
/// chosen `ṡ²` per grid point and the total cost; `None` when no sequence is allowed.
/// The graph has no cycles, so any finite stage costs are fine.
pub(crate) fn dp(
    tp: &topp::Problem,
    xs: &[Vec<f64>],
    mut stage: impl FnMut(usize, f64, f64, f64, f64) -> f64,
) -> Option<(Vec<f64>, f64)> {
    let s = tp.grid();
    let n = s.len() - 1;
    let ranges: Vec<Vec<Option<(f64, f64)>>> = (0..=n)
        .map(|j| xs[j].iter().map(|&x| u_range(tp, j, x)).collect())
        .collect();
    let mut cost: Vec<f64> = ranges[0]
        .iter()
        .map(|r| if r.is_some() { 0.0 } else { f64::INFINITY })
        .collect();
    let mut parent: Vec<Vec<usize>> = xs.iter().map(|l| vec![usize::MAX; l.len()]).collect();
    for j in 0..n {
        let d = s[j + 1] - s[j];
        let (xa, xb) = (&xs[j], &xs[j + 1]);
        let mut next = vec![f64::INFINITY; xb.len()];
        for a in 0..xa.len() {
            let (Some((lo_a, hi_a)), true) = (ranges[j][a], cost[a].is_finite()) else {
                continue;
            };
            // Only the levels reachable with an s̈ point j allows: x_b within
            // x_a + 2Δ·[lo_a, hi_a] (the levels are ascending, so a window of them).
            let first = xb.partition_point(|&x| x < xa[a] + 2.0 * d * lo_a);
            let last = xb.partition_point(|&x| x <= xa[a] + 2.0 * d * hi_a);
            for b in first..last {
                let Some((lo_b, hi_b)) = ranges[j + 1][b] else {
                    continue;
                };
                let v = xa[a].sqrt() + xb[b].sqrt();
                if v <= 0.0 {
                    continue;
                }
                let u = (xb[b] - xa[a]) / (2.0 * d);
                if u < lo_a.max(lo_b) || u > hi_a.min(hi_b) {
                    continue;
                }
                let dt = 2.0 * d / v;
                let c = cost[a] + stage(j, xa[a], xb[b], u, dt);
                if c < next[b] {
                    next[b] = c;
                    parent[j + 1][b] = a;
                }
            }
        }
        cost = next;
    }
    let (mut b, best) = cost
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, c)| c.is_finite())
        .min_by(|p, q| p.1.total_cmp(&q.1))?;
    let mut x = vec![0.0; n + 1];
    for j in (0..=n).rev() {
        x[j] = xs[j][b];
        if j > 0 {
            b = parent[j][b];
        }
    }
    Some((x, best))
}

/// The timing with `ṡ² = x_j` at the grid points `s` (constant `s̈` per interval) and
/// its cost `w_t·T + w_e·E`, priced as [`optimal`] prices its steps.
pub(crate) fn grid_timing(
    problem: &Problem,
    s: &[f64],
    points: &[PathPoint],
    x: &[f64],
    w_t: f64,
    w_e: f64,
) -> GridTiming {
    let n = s.len() - 1;
    let mut t = vec![0.0; n + 1];
    let mut u = vec![0.0; n];
    let (mut energy, mut cost) = (0.0, 0.0);
    for j in 0..n {
        let d = s[j + 1] - s[j];
        u[j] = (x[j + 1] - x[j]) / (2.0 * d);
        let dt = 2.0 * d / (x[j].sqrt() + x[j + 1].sqrt());
        t[j + 1] = t[j] + dt;
        let p =
            power(problem, &points[j], x[j], u[j]) + power(problem, &points[j + 1], x[j + 1], u[j]);
        let e = 0.5 * p * dt;
        energy += e;
        cost += w_t * dt;
        if w_e != 0.0 {
            cost += w_e * e;
        }
    }
    GridTiming {
        solution: topp::Solution {
            s: s.to_vec(),
            x: x.to_vec(),
            u,
            total_time: t[n],
            t,
            controllable: Vec::new(),
        },
        cost,
        energy,
    }
}

/// The cost of the uniform clock at `T` priced on the grid: [`grid_timing`] with
/// `ṡ = 1/T` everywhere.
#[cfg(test)]
pub(crate) fn uniform_grid_cost(
    problem: &Problem,
    s: &[f64],
    points: &[PathPoint],
    t_f: f64,
    w_t: f64,
    w_e: f64,
) -> GridTiming {
    let x = vec![1.0 / (t_f * t_f); s.len()];
    grid_timing(problem, s, points, &x, w_t, w_e)
}

/// The levels of `ṡ²` at each grid point of `tp`: `count` equal steps from 0 to the
/// point's top, with `extra` (e.g. the uniform clock's `1/t_f²`) added when within it;
/// at the two ends only 0 and `extra`.
/// The top is the point's leg-rate bound, lowered to the largest `ṡ²` from which the
/// time-optimal timing `fastest` could still stop at the end (its controllable set), but
/// never below `extra`. Levels per point, not shared: on fast paths the feasible band of
/// `ṡ²` is narrow in the middle (the leg-rate bound, and forces that only a positive `s̈`
/// keeps within `f_max`), and shared levels spaced for the whole range left no sequence
/// of levels through it.
pub(crate) fn levels(
    tp: &topp::Problem,
    fastest: &topp::Solution,
    count: usize,
    extra: &[f64],
) -> Vec<Vec<f64>> {
    let count = count.max(2);
    let x_extra = extra.iter().copied().fold(0.0f64, f64::max);
    let n = tp.grid().len() - 1;
    (0..=n)
        .map(|j| {
            if j == 0 || j == n {
                // The ends: at rest in s, or the extra levels (the uniform clock's). A
                // free end speed let the programme start at a huge ṡ where x'(s) ~ s²
                // makes the constraints vanish at the point but not inside the first
                // interval (the dense check found l̈ at twice its limit there).
                let mut v = vec![0.0];
                v.extend(extra.iter().copied().filter(|e| *e >= 0.0 && e.is_finite()));
                v.sort_by(f64::total_cmp);
                v.dedup();
                return v;
            }
            let ctrl = fastest.controllable.get(j).map_or(f64::INFINITY, |c| c[1]);
            let top = tp.x_max(j).min(ctrl.max(x_extra));
            let top = if top.is_finite() { top } else { x_extra };
            let mut v: Vec<f64> = (0..count)
                .map(|k| top * k as f64 / (count - 1) as f64)
                .collect();
            v.extend(extra.iter().copied().filter(|e| (0.0..=top).contains(e)));
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
        .collect()
}
