//! How far a plan's clock may run slow or fast: the uniform time-scalings of the plan
//! (the same path run `κ` times slower, or faster, at a constant rate) under which every
//! dense sample stays within `l̇_max`, `l̈_max` and `f_max` (`summary.json`
//! `check.time_scaling`).
//!
//! A time-optimal plan can pass a pose near a singularity where holding the platform
//! still would take many times `f_max` and the motion's own inertial forces cancel the
//! rest almost exactly (docs/log/planner.md, "How robust a plan's timing is"). It is feasible
//! as timed, but a clock 1 % slow breaks `f_max` there. This is the measure of that.
//!
//! The forces are affine in `u = 1/κ²`: with `ẋ/κ` and `ẍ/κ²`, each leg force is
//! `f(u) = f_s + u·(f − f_s)` (`f_s` the force at rest at that pose, `f` the planned one),
//! since every motion term of the inverse dynamics is quadratic in the rates or linear in
//! the accelerations. So at each sample and leg the scalings that keep `|f(u)| ≤ f_max`
//! are an interval of `u`, found exactly; leg rates scale with `1/κ` and accelerations
//! with `1/κ²`, so they only bind when the clock runs faster.

use dynamics::nalgebra::Vector6;
use rayon::prelude::*;
use serde::Serialize;

use crate::base::extreme::Extreme;
use crate::base::trajectory::EvaluatedRow;
use crate::model::problem::Problem;

/// `check.time_scaling` of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeScaling {
    /// The largest factor by which the clock may run slower with every sample within
    /// the limits; absent when any slow-down is (the forces at rest are within `f_max`
    /// everywhere: `holds_at_rest`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_slowdown: Option<f64>,
    /// Where [`TimeScaling::max_slowdown`] binds (leg and time; value = the force at rest
    /// there, N). Absent with it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slowdown_bound: Option<Extreme>,
    /// The largest factor by which the clock may run faster with every sample within
    /// `l̇_max`, `l̈_max` and `f_max` (1 for a plan at one of those limits).
    pub max_speedup: f64,
    /// Every pose of the path can be held at rest within `f_max`: the plan may be slowed,
    /// or stopped, anywhere.
    pub holds_at_rest: bool,
    /// The largest force at rest along the path (the force that holding the platform
    /// still at that pose takes), N.
    pub static_max_force: Extreme,
}

/// The limits the scaling keeps: `l̇_max`, `l̈_max`, `f_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingLimits {
    /// `l̇_max`, m/s.
    pub ldot_max: f64,
    /// `l̈_max`, m/s².
    pub lddot_max: f64,
    /// `f_max`, N.
    pub f_max: f64,
}

/// The time scalings of the rows, or `None` when a row is already beyond one of the
/// limits as planned (there is no interval around the plan's own clock to report), or a
/// pose's forces at rest cannot be computed (a singular pose), or there are no rows.
///
/// The forces at rest are computed at every row, in parallel (rayon; the result is the
/// same for any thread count: each is a function of its own pose only, reduced in time
/// order).
pub fn time_scaling(
    robot: &dynamics::Robot,
    rows: &[EvaluatedRow],
    limits: ScalingLimits,
) -> Option<TimeScaling> {
    let zero = Vector6::zeros();
    let at_rest: Vec<Option<Vector6<f64>>> = rows
        .par_iter()
        .map(|r| {
            robot
                .inverse_dynamics(&r.row.x, &zero, &zero)
                .ok()
                .map(|id| id.forces)
        })
        .collect();
    scaling_of(rows, &at_rest, limits)
}

/// [`time_scaling`] with the problem's limits.
pub(crate) fn of_problem(problem: &Problem, rows: &[EvaluatedRow]) -> Option<TimeScaling> {
    let lim = problem.task().limits;
    let limits = ScalingLimits {
        ldot_max: lim.ldot_max,
        lddot_max: lim.lddot_max,
        f_max: lim.f_max,
    };
    time_scaling(problem.robot(), rows, limits)
}

/// [`time_scaling`] with the forces at rest given (`at_rest[k]` of row `k`).
fn scaling_of(
    rows: &[EvaluatedRow],
    at_rest: &[Option<Vector6<f64>>],
    limits: ScalingLimits,
) -> Option<TimeScaling> {
    if rows.is_empty() {
        return None;
    }
    let f_max = limits.f_max;
    // The interval [u_lo, u_hi] of u = 1/κ² that every sample allows; 1 is the plan.
    let (mut u_lo, mut u_hi) = (0.0f64, f64::INFINITY);
    let mut bound: Option<Extreme> = None;
    let mut static_max = Extreme {
        value: f64::NEG_INFINITY,
        leg: 0,
        t: 0.0,
    };
    for (r, rest) in rows.iter().zip(at_rest) {
        let rest = (*rest)?;
        let t = r.row.t;
        for i in 0..6 {
            let (f, fs) = (r.id.forces[i], rest[i]);
            if fs.abs() > static_max.value {
                static_max = Extreme {
                    value: fs.abs(),
                    leg: i + 1,
                    t,
                };
            }
            // A sample at a limit as planned may be an ulp beyond it (the check's 1e-9).
            if f.abs() > f_max * (1.0 + 1e-9) {
                return None;
            }
            // |fs + u·d| ≤ f_max, an interval of u around 1 (d = 0: every u).
            let d = f - fs;
            if d != 0.0 {
                let (a, b) = ((-f_max - fs) / d, (f_max - fs) / d);
                let (lo, hi) = if d > 0.0 { (a, b) } else { (b, a) };
                if lo > u_lo {
                    u_lo = lo;
                    bound = Some(Extreme {
                        value: fs.abs(),
                        leg: i + 1,
                        t,
                    });
                }
                u_hi = u_hi.min(hi);
            }
            // Rates scale with √u, accelerations with u.
            let (ld, ldd) = (r.id.rates[i].abs(), r.id.accelerations[i].abs());
            if ld > limits.ldot_max * (1.0 + 1e-9) || ldd > limits.lddot_max * (1.0 + 1e-9) {
                return None;
            }
            if ld > 0.0 {
                u_hi = u_hi.min((limits.ldot_max / ld).powi(2));
            }
            if ldd > 0.0 {
                u_hi = u_hi.min(limits.lddot_max / ldd);
            }
        }
    }
    // Round-off can put a bound a hair on the wrong side of 1 for a sample at a limit.
    let (u_lo, u_hi) = (u_lo.min(1.0), u_hi.max(1.0));
    let holds_at_rest = u_lo <= 0.0;
    Some(TimeScaling {
        max_slowdown: (!holds_at_rest).then(|| 1.0 / u_lo.sqrt()),
        slowdown_bound: if holds_at_rest { None } else { bound },
        max_speedup: u_hi.sqrt(),
        holds_at_rest,
        static_max_force: static_max,
    })
}

#[cfg(test)]
mod tests;
