//! The RMS-limited minimum-time timing of a fixed path: minimise `T` subject to the
//! timing problem's step constraints and, per leg `i`, `∫ f_i² dt ≤ F_i² · T` (`F_i` the
//! leg's `continuous_force` tightened by the re-timing's margin).
//!
//! The RMS limit is an integral over the motion, so it is not a constraint of TOPP-RA's
//! problem. Its Lagrangian over the legs `S` that break it in the time-optimal timing,
//! with one common multiplier `ν` on the normalised constraints, is
//! `T + ν Σ_{i∈S} ∫ (f_i²/F_i² − 1) dt`: an integral of a stage cost, which the DP of
//! `timing/mixed.rs` ([`mixed::dp`]) minimises exactly over its (grid point, `ṡ²`
//! level) family, with the step's forces at both ends (trapezoid, the interval's `s̈`).
//! The `dt` coefficient `1 − ν|S|` stays positive for `ν < 1/|S|` (above it the DP would
//! buy slow, low-force steps for their own sake). `ν` is bisected until the worst leg's
//! RMS meets its rating; every DP timing on the way is made to meet it exactly by the
//! uniform slow-down of `thermal.rs` (at most a hair once `ν` is right) and the fastest
//! is kept. The caller compares it with the time-optimal timing slowed uniformly and
//! keeps the faster one that passes the dense check.

use super::{PathPoint, thermal};
use crate::Problem;
use crate::timing::mixed;

/// Levels of `ṡ²` per grid point of the RMS DP, per grid interval (at least 200): a step
/// between neighbouring levels `δx = top/K` at neighbouring points is an `s̈` of
/// `δx/(2Δs) ∝ N/K`, so on a fine grid few levels quantise `s̈` coarsely and the DP loses
/// far more than half a level step. Keeping `K ∝ N` keeps that quantisation fixed.
/// Measured on the shipped `time` plan's path (seed 1, 1000 intervals, `stewart retime`):
/// 200 levels 4.183 s, 400 3.718 s, 800 3.546 s, 1600 3.489 s (each step about a third
/// of the one before, so the limit is near 3.46 s); 1.6 per interval is the last of those,
/// at 21 s of DP in a debug-profile binary on the loaded machine.
pub(crate) const RMS_DP_LEVELS_PER_INTERVAL: f64 = 1.6;

/// The levels of the RMS DP on a grid of `intervals`.
pub(crate) fn rms_dp_levels(intervals: usize) -> usize {
    ((RMS_DP_LEVELS_PER_INTERVAL * intervals as f64).ceil() as usize).max(200)
}

/// Bisection steps on `ν` (each one DP solve): `ν` to `2⁻¹⁰` of its range.
const BISECTIONS: usize = 10;

/// The result of the RMS DP.
#[derive(Debug, Clone)]
pub(crate) struct RmsTiming {
    /// The timing (on the caller's grid), before `slowdown`.
    pub(crate) solution: topp::Solution,
    /// Uniform slow-down that makes it meet every rating on the grid (≥ 1).
    pub(crate) slowdown: f64,
    /// The multiplier of the kept timing.
    pub(crate) multiplier: f64,
    /// DP solves.
    pub(crate) solves: usize,
    /// The largest DP cost over the multipliers tried, `max_ν min_timing L(ν)`: by weak
    /// duality a lower bound on the fastest timing of the DP's family that meets the
    /// summed normalised RMS constraint, so (up to the levels) on the RMS-limited optimum.
    pub(crate) dual_bound: f64,
}

/// Per leg `∫ f_i² dt` of a grid timing, the trapezoid the DP's stage cost uses.
fn force_squares(points: &[PathPoint], sol: &topp::Solution) -> [f64; 6] {
    let mut q = [0.0; 6];
    for j in 0..sol.u.len() {
        let dt = sol.t[j + 1] - sol.t[j];
        let u = sol.u[j];
        let (p, r) = (&points[j], &points[j + 1]);
        let fa = p.a * u + p.b * sol.x[j] + p.at_rest.forces;
        let fb = r.a * u + r.b * sol.x[j + 1] + r.at_rest.forces;
        for i in 0..6 {
            q[i] += 0.5 * (fa[i] * fa[i] + fb[i] * fb[i]) * dt;
        }
    }
    q
}

/// Whether some leg's RMS force over the grid timing `sol` is above its
/// `continuous_force·(1 − margin)` (false without actuator data).
pub(crate) fn breaks_rating(
    robot: &dynamics::Robot,
    sol: &topp::Solution,
    points: &[PathPoint],
    margin: f64,
) -> bool {
    let Some(acts) = robot.actuators() else {
        return false;
    };
    let rating: [f64; 6] = std::array::from_fn(|i| acts[i].continuous_force * (1.0 - margin));
    worst_ratio(points, sol, &rating) > 1.0
}

/// Worst `RMS_i / F_i` of a grid timing.
fn worst_ratio(points: &[PathPoint], sol: &topp::Solution, rating: &[f64; 6]) -> f64 {
    let q = force_squares(points, sol);
    (0..6)
        .map(|i| (q[i] / sol.total_time).sqrt() / rating[i])
        .fold(0.0, f64::max)
}

/// The fastest RMS-limited timing of the path points on `tp`'s grid found by the
/// Lagrangian DP (see the module doc), from the time-optimal timing `fastest` (whose
/// controllable sets bound the levels). `None` without actuator data, when the time
/// optimum already meets every rating, or when the DP finds no timing.
pub(crate) fn fastest_within_rms(
    problem: &Problem,
    tp: &topp::Problem,
    fastest: &topp::Solution,
    points: &[PathPoint],
    margin: f64,
    levels: usize,
) -> Option<RmsTiming> {
    let acts = problem.robot().actuators()?;
    let rating: [f64; 6] = std::array::from_fn(|i| acts[i].continuous_force * (1.0 - margin));
    let q = force_squares(points, fastest);
    let over: Vec<usize> = (0..6)
        .filter(|&i| q[i] / fastest.total_time > rating[i] * rating[i])
        .collect();
    if over.is_empty() {
        return None;
    }
    let xs = mixed::levels(tp, fastest, levels, &[]);
    let inv: [f64; 6] = std::array::from_fn(|i| 1.0 / (rating[i] * rating[i]));
    let dual = std::cell::Cell::new(0.0f64);
    let solve = |nu: f64| -> Option<topp::Solution> {
        let (x, cost) = mixed::dp(tp, &xs, |j, xa, xb, u, dt| {
            let (p, r) = (&points[j], &points[j + 1]);
            let mut pen = 0.0;
            for &i in &over {
                let fa = p.a[i] * u + p.b[i] * xa + p.at_rest.forces[i];
                let fb = r.a[i] * u + r.b[i] * xb + r.at_rest.forces[i];
                pen += (0.5 * (fa * fa + fb * fb) * inv[i] - 1.0) * dt;
            }
            dt + nu * pen
        })?;
        dual.set(dual.get().max(cost));
        Some(mixed::grid_timing(problem, tp.grid(), points, &x, 1.0, 0.0).solution)
    };
    // ν in [0, ν_top]: the dt coefficient 1 − ν|S| stays at least 1 % of its value at 0.
    let nu_top = 0.99 / over.len() as f64;
    let mut best: Option<RmsTiming> = None;
    let mut solves = 0;
    // Every DP timing, slowed uniformly to meet the ratings where that helps; kept only
    // if it then meets them.
    let keep = |sol: topp::Solution, nu: f64, best: &mut Option<RmsTiming>| {
        let k = thermal::thermal_slowdown(problem.robot(), &sol, points, 1.0, margin)?;
        // thermal_slowdown returns 1 both when the timing meets the ratings and when no
        // slow-down can: tell them apart.
        if k == 1.0 && worst_ratio(points, &sol, &rating) > 1.0 {
            return None;
        }
        let t = sol.total_time * k;
        if best
            .as_ref()
            .is_none_or(|b| t < b.solution.total_time * b.slowdown)
        {
            *best = Some(RmsTiming {
                solution: sol,
                slowdown: k,
                multiplier: nu,
                solves: 0,
                dual_bound: 0.0,
            });
        }
        Some(())
    };
    let (mut lo, mut hi) = (0.0, nu_top);
    let top = solve(nu_top)?;
    solves += 1;
    let top_ok = worst_ratio(points, &top, &rating) <= 1.0;
    keep(top, nu_top, &mut best);
    if top_ok {
        for _ in 0..BISECTIONS {
            let nu = 0.5 * (lo + hi);
            let Some(sol) = solve(nu) else { break };
            solves += 1;
            if worst_ratio(points, &sol, &rating) <= 1.0 {
                hi = nu;
            } else {
                lo = nu;
            }
            keep(sol, nu, &mut best);
        }
    }
    best.map(|b| RmsTiming {
        solves,
        dual_bound: dual.get(),
        ..b
    })
}
