//! The RMS-limited minimum-time timing of a fixed path: minimise `T` subject to the
//! timing problem's step constraints and, per leg `i`, `∫ f_i² dt ≤ F_i² · T` (`F_i` the
//! leg's `continuous_force` tightened by the re-timing's margin).
//!
//! The RMS limit is an integral over the motion, so it is not a constraint of TOPP-RA's
//! problem. Its Lagrangian over the legs `S` that break it in the time-optimal timing,
//! with one common multiplier `ν` on the normalised constraints, is
//! `T + ν Σ_{i∈S} ∫ (f_i²/F_i² − 1) dt`: an integral of a stage cost, which the DP of
//! `retime/mixed.rs` ([`mixed::dp`]) minimises exactly over its (grid point, `ṡ²`
//! level) family, with the step's forces at both ends (trapezoid, the interval's `s̈`).
//! The `dt` coefficient `1 − ν|S|` stays positive for `ν < 1/|S|` (above it the DP would
//! buy slow, low-force steps for their own sake). `ν` is bisected until the worst leg's
//! RMS meets its rating; every DP timing on the way is made to meet it exactly by the
//! uniform slow-down of `thermal.rs` (at most a hair once `ν` is right) and the fastest
//! is kept.
//!
//! Coarse to fine: a single DP over equal levels quantises `s̈` (a level step at
//! neighbouring points is an `s̈` step of `δx/(2Δs)`), and its cost grows with the square
//! of the levels. So a coarse full-range stage is followed by stages over a narrow band
//! of levels around the fastest timing so far (that timing's own `ṡ²` included, so each
//! band's family holds it), each band half as wide as the one before, `ν` bisected
//! afresh in each. The caller compares the result with the time-optimal timing slowed
//! uniformly and with the force-capped family (`rms_cap.rs`), and keeps the fastest
//! that passes the dense check.

use crate::base::path_point::PathPoint;
use crate::model::problem::Problem;
use crate::model::thermal;
use crate::retime::mixed;

/// Levels of `ṡ²` per grid point of the RMS DP's coarse stage, per grid interval (at
/// least 200): a step between neighbouring levels `δx = top/K` at neighbouring points is
/// an `s̈` of `δx/(2Δs) ∝ N/K`, so on a fine grid few levels quantise `s̈` coarsely and
/// a single full-range DP loses far more than half a level step. Measured on the
/// uniform-clock `time` plan's path (seed 1, `t_f` 4.482 s, 1000 intervals, `stewart
/// retime`, release, machine loaded by other builds): one full-range DP at 401/802/1604
/// levels gave 3.683/3.531/3.485 s (2.8/10.2/33.1 s of DP); coarse to fine from 401
/// levels (0.4 per interval) with the bands below 3.457 s in 6.2 s, from 802 levels
/// 3.449 s in 11.6 s, from 200 levels 3.468 s in 3.0 s; with 96 levels per band 3.440 s
/// in 13.8 s.
pub(crate) const RMS_DP_LEVELS_PER_INTERVAL: f64 = 0.4;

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

/// Levels of `ṡ²` per band of a refinement stage (see [`fastest_within_rms`]).
pub(crate) const BAND_LEVELS: usize = 64;
/// Refinement stages after the coarse solve; stage `r` spans `±BAND_HALF_WIDTH / 2^r`
/// coarse level steps around the fastest timing so far, so its level step is
/// `2·BAND_HALF_WIDTH / (2^r · BAND_LEVELS)` coarse steps.
pub(crate) const REFINEMENTS: usize = 8;
/// Half-width of the first band, in coarse level steps.
pub(crate) const BAND_HALF_WIDTH: f64 = 64.0;

/// The fastest RMS-limited timing of the path points on `tp`'s grid found by the
/// Lagrangian DP (see the module doc), from the time-optimal timing `fastest` (whose
/// controllable sets bound the levels), coarse to fine: first `levels` equal levels of
/// `ṡ²` per grid point from 0 to the point's top, then `refinements` ([`REFINEMENTS`]) stages of
/// [`BAND_LEVELS`] levels in a band around the fastest timing so far (its own `ṡ²`
/// included, so each stage's family holds it), each band half as wide as the one
/// before; every stage bisects `ν` afresh and the fastest timing of all stages that
/// meets the rating is kept, so refining never makes it slower. `None` without actuator
/// data, when the time optimum already meets every rating, or when the DP finds no
/// timing.
pub(crate) fn fastest_within_rms(
    problem: &Problem,
    tp: &topp::Problem,
    fastest: &topp::Solution,
    points: &[PathPoint],
    margin: f64,
    levels: usize,
    refinements: usize,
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
    let coarse = mixed::levels(tp, fastest, levels, &[]);
    let (mut best, dual) = bisect(problem, tp, points, margin, &rating, &over, &coarse);
    let mut solves = best.as_ref().map_or(0, |b| b.solves);
    let n = coarse.len() - 1;
    for r in 0..refinements {
        let Some(b) = &best else { break };
        let w = BAND_HALF_WIDTH / f64::powi(2.0, r as i32);
        let xs: Vec<Vec<f64>> = (0..=n)
            .map(|j| {
                if j == 0 || j == n {
                    return coarse[j].clone();
                }
                let top = coarse[j].last().copied().unwrap_or(0.0);
                let step = top / (coarse[j].len().max(2) - 1) as f64;
                let x = b.solution.x[j];
                let (lo, hi) = ((x - w * step).max(0.0), (x + w * step).min(top));
                let mut v: Vec<f64> = (0..BAND_LEVELS)
                    .map(|k| lo + (hi - lo) * k as f64 / (BAND_LEVELS - 1) as f64)
                    .collect();
                v.push(x);
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            })
            .collect();
        let (stage, _) = bisect(problem, tp, points, margin, &rating, &over, &xs);
        solves += stage.as_ref().map_or(0, |s| s.solves);
        if let Some(s) = stage {
            if s.solution.total_time * s.slowdown < b.solution.total_time * b.slowdown {
                best = Some(s);
            }
        }
    }
    best.map(|b| RmsTiming {
        solves,
        dual_bound: dual,
        ..b
    })
}

/// One DP family `xs`: bisect `ν` (see the module doc) and return the fastest timing
/// that meets the rating (with its own solve count) and the largest DP cost seen (the
/// family's dual bound).
fn bisect(
    problem: &Problem,
    tp: &topp::Problem,
    points: &[PathPoint],
    margin: f64,
    rating: &[f64; 6],
    over: &[usize],
    xs: &[Vec<f64>],
) -> (Option<RmsTiming>, f64) {
    let inv: [f64; 6] = std::array::from_fn(|i| 1.0 / (rating[i] * rating[i]));
    let dual = std::cell::Cell::new(0.0f64);
    let solve = |nu: f64| -> Option<topp::Solution> {
        let (x, cost) = mixed::dp(tp, xs, |j, xa, xb, u, dt| {
            let (p, r) = (&points[j], &points[j + 1]);
            let mut pen = 0.0;
            for &i in over {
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
        if k == 1.0 && worst_ratio(points, &sol, rating) > 1.0 {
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
    let Some(top) = solve(nu_top) else {
        return (None, dual.get());
    };
    solves += 1;
    let top_ok = worst_ratio(points, &top, rating) <= 1.0;
    keep(top, nu_top, &mut best);
    if top_ok {
        for _ in 0..BISECTIONS {
            let nu = 0.5 * (lo + hi);
            let Some(sol) = solve(nu) else { break };
            solves += 1;
            if worst_ratio(points, &sol, rating) <= 1.0 {
                hi = nu;
            } else {
                lo = nu;
            }
            keep(sol, nu, &mut best);
        }
    }
    (best.map(|b| RmsTiming { solves, ..b }), dual.get())
}
