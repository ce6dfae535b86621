//! A cheap family of timings of a fixed path that meet the actuators' RMS (thermal)
//! rating: the time-optimal timing with the *dynamic* force `g = a s̈ + b ṡ²` of the legs
//! that break the rating capped at `β` times its reach in the uncapped optimum, each
//! slowed uniformly by the exact `thermal.rs` factor until every leg meets the rating.
//!
//! On the chapter's machine the legs carry most of their RMS force statically (the
//! platform's weight: static forces reach 97 % of the force limit on the `time` paths),
//! and the rated legs' force limits do not bind in the optimum, so capping the force
//! itself (`|f| ≤ α f_max`) changes nothing until `α` is below the static force; capping
//! what the motion adds is what lowers `∫f²dt`. Two modes, each with `β` bisected on
//! `(0, 1]` for the largest `β` whose capped optimum meets the rating unslowed: both
//! signs of `g` capped, or only the sign that moves `|f|` away from zero (where
//! `g` has the static force's sign, `f²` grows; the other sign lowers it). Every member
//! tried is kept at its own slowed time and the fastest is returned; the uncapped
//! optimum slowed uniformly is a member, so the family is never slower than the uniform
//! slow-down, and never faster than the pure optimum (capping only removes timings,
//! slowing only adds time). Measured on the uniform-clock `time` plan's path (seed 1,
//! 1000 intervals): 3.704 s, against 4.877 s for the uniform slow-down and 3.457 s for
//! the RMS DP (`rms_dp.rs`), in 16 TOPP-RA solves. Cheap enough to price every
//! candidate path of the swarm with (`{"time-optimal": {"swarm_rms": "force-cap"}}`,
//! `model/problem/timed.rs`), and a third candidate of the final re-timing.

use crate::base::path_point::CONSTRAINTS_PER_POINT;
use crate::base::path_point::PathPoint;
use crate::model::thermal;

/// Bisection steps on `β` per mode (each one TOPP-RA solve): `β` to `2⁻⁸`; on the seed-1
/// path above, the last steps moved the family's time by 0.3 %.
pub(crate) const CAP_BISECTIONS: usize = 8;

/// A member of the family.
#[derive(Debug, Clone)]
pub(crate) struct CappedTiming {
    /// The capped time-optimal timing (before `slowdown`).
    pub(crate) solution: topp::Solution,
    /// Uniform slow-down that makes it meet every rating on the grid (≥ 1).
    pub(crate) slowdown: f64,
    /// The cap `β` (fraction of each capped leg's dynamic-force reach in the optimum).
    pub(crate) beta: f64,
    /// TOPP-RA solves made.
    pub(crate) solves: usize,
}

impl CappedTiming {
    /// Travel time after the slow-down.
    pub(crate) fn time(&self) -> f64 {
        self.solution.total_time * self.slowdown
    }
}

/// Per leg `∫f_i²dt / T` of a grid timing (trapezoid, node `j` with the `s̈` of the
/// interval it starts, the last node the last interval's: `thermal.rs`'s rule).
pub(crate) fn mean_squares(points: &[PathPoint], sol: &topp::Solution) -> [f64; 6] {
    let n = sol.u.len();
    let node = |j: usize| {
        let pt = &points[j];
        let f = pt.a * sol.u[j.min(n - 1)] + pt.b * sol.x[j] + pt.at_rest.forces;
        f.component_mul(&f)
    };
    let mut q = [0.0; 6];
    let mut prev = node(0);
    for j in 0..n {
        let next = node(j + 1);
        let dt = sol.t[j + 1] - sol.t[j];
        for i in 0..6 {
            q[i] += 0.5 * (prev[i] + next[i]) * dt;
        }
        prev = next;
    }
    q.map(|v| v / sol.total_time)
}

/// The fastest member of the family (see the module doc) on `tp`'s grid, from its
/// time-optimal timing `fastest`; ratings `continuous_force·(1 − margin)`. `None`
/// without actuator data, when `fastest` already meets every rating, or when no member
/// meets it.
pub(crate) fn fastest_capped(
    robot: &dynamics::Robot,
    tp: &topp::Problem,
    fastest: &topp::Solution,
    points: &[PathPoint],
    margin: f64,
) -> Option<CappedTiming> {
    let acts = robot.actuators()?;
    let rating: [f64; 6] = std::array::from_fn(|i| acts[i].continuous_force * (1.0 - margin));
    let q = mean_squares(points, fastest);
    let over: Vec<usize> = (0..6).filter(|&i| q[i] > rating[i] * rating[i]).collect();
    // The nominal force constraints are 6..12 of each point; a clock tolerance's follow
    // them and are kept as they are.
    if over.is_empty() || tp.per_point() < CONSTRAINTS_PER_POINT {
        return None;
    }
    let n = tp.grid().len();
    let m = fastest.u.len();
    // Force constraint of leg i: index 6 + i of each point (retime::push_constraints).
    let force = |j: usize, i: usize| &tp.constraints(j)[6 + i];
    // The largest dynamic force g = a s̈ + b ṡ² of each leg in the optimum, each sign.
    let mut reach = [[0.0f64; 2]; 6];
    for j in 0..n {
        for i in 0..6 {
            let c = force(j, i);
            let g = c.a * fastest.u[j.min(m - 1)] + c.b * fastest.x[j];
            reach[i][0] = reach[i][0].max(g);
            reach[i][1] = reach[i][1].max(-g);
        }
    }
    let mut solver = topp::Solver::default();
    let mut solves = 0;
    let mut member = |beta: f64, raise_only: bool| -> Member {
        let mut cons = Vec::with_capacity(n * CONSTRAINTS_PER_POINT);
        let mut x_max = Vec::with_capacity(n);
        for j in 0..n {
            let start = cons.len();
            cons.extend_from_slice(tp.constraints(j));
            for &i in &over {
                let c = &mut cons[start + 6 + i];
                // Dynamic force within β of its reach in the optimum: both signs, or
                // (raise_only) only the sign that moves |f| away from zero.
                if !raise_only || c.c >= 0.0 {
                    c.hi = c.hi.min(c.c + beta * reach[i][0]);
                }
                if !raise_only || c.c < 0.0 {
                    c.lo = c.lo.max(c.c - beta * reach[i][1]);
                }
                if c.lo > c.hi {
                    return Member::NoTiming;
                }
            }
            x_max.push(tp.x_max(j));
        }
        let Ok(capped) = topp::Problem::new(tp.grid().to_vec(), cons, x_max) else {
            return Member::NoTiming;
        };
        solves += 1;
        let Ok(sol) = solver.solve(&capped, &topp::Options::default()) else {
            return Member::NoTiming;
        };
        let q = mean_squares(points, &sol);
        let meets = (0..6).all(|i| q[i] <= rating[i] * rating[i]);
        match thermal::thermal_slowdown(robot, &sol, points, 1.0, margin) {
            // thermal_slowdown returns 1 both when the timing meets the ratings and when
            // no slow-down can: only the first is a member.
            Some(k) if meets || k > 1.0 => Member::Timed(sol, k, meets),
            _ => Member::Breaks,
        }
    };
    let mut best: Option<CappedTiming> = None;
    let keep = |sol: topp::Solution, k: f64, beta: f64, best: &mut Option<CappedTiming>| {
        if best.as_ref().is_none_or(|b| sol.total_time * k < b.time()) {
            *best = Some(CappedTiming {
                solution: sol,
                slowdown: k,
                beta,
                solves: 0,
            });
        }
    };
    // β = 1 (no cap): the uncapped optimum, slowed.
    if let Some(k) = thermal::thermal_slowdown(robot, fastest, points, 1.0, margin) {
        if k > 1.0 {
            keep(fastest.clone(), k, 1.0, &mut best);
        }
    }
    // Per mode, the largest β whose capped optimum meets the rating unslowed: a tighter
    // cap (lo) where it does or where no timing exists, a looser one (hi) where it
    // breaks it.
    for raise_only in [false, true] {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..CAP_BISECTIONS {
            let beta = 0.5 * (lo + hi);
            match member(beta, raise_only) {
                Member::Timed(sol, k, meets) => {
                    keep(sol, k, beta, &mut best);
                    if meets {
                        lo = beta;
                    } else {
                        hi = beta;
                    }
                }
                Member::NoTiming => lo = beta,
                Member::Breaks => hi = beta,
            }
        }
    }
    best.map(|b| CappedTiming { solves, ..b })
}

/// One capped optimum: timed (with its slow-down and whether it met the rating
/// unslowed), without a timing (the cap is below what the path needs), or above the
/// rating with no slow-down that helps.
enum Member {
    Timed(topp::Solution, f64, bool),
    NoTiming,
    Breaks,
}
