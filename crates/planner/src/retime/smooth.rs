//! The smooth option: the optimal `ṡ²(s)` averaged over a window in `s`, then slowed
//! uniformly just enough to keep every limit at every grid point and interval end.
//!
//! The time-optimal answer is bang-bang: `s̈` jumps between its extremes, so `l̈` and the
//! forces jump. A moving average of `x = ṡ²` over `[s − h, s + h]` (`h = w/2`, shrunk
//! towards the ends so that both stay at rest) spreads every jump of `s̈ = ½ dx/ds` over
//! the window, leaving steps of at most a grid interval's share. Averaging can break the
//! limits (it raises `x` where the optimum dipped), so the result is slowed by the
//! smallest `κ ≥ 1` with every constraint met at both ends of every interval: slowing by
//! `κ` turns `a s̈ + b ṡ² + c` into `c + (a s̈ + b ṡ²)/κ²`, so each constraint gives
//! `κ²` in closed form.

use crate::base::error::RetimeError;
use crate::base::path_point;

/// `∫_{s_i}^{s} x dσ` for piecewise-linear `x` on the grid, given the node integrals `f`.
fn integral(sol: &topp::Solution, f: &[f64], s: f64) -> f64 {
    let n = sol.u.len();
    let i = sol.s.partition_point(|&v| v <= s).clamp(1, n) - 1;
    let (d, tau) = (sol.s[i + 1] - sol.s[i], s - sol.s[i]);
    f[i] + sol.x[i] * tau + (sol.x[i + 1] - sol.x[i]) * tau * tau / (2.0 * d)
}

/// The smoothed timing and its slow-down `κ` (see the module docs).
pub(crate) fn smooth(
    sol: &topp::Solution,
    tp: &topp::Problem,
    window: f64,
) -> Result<(topp::Solution, f64), RetimeError> {
    let n = sol.u.len();
    let mut f = vec![0.0; n + 1];
    for i in 0..n {
        f[i + 1] = f[i] + 0.5 * (sol.x[i] + sol.x[i + 1]) * (sol.s[i + 1] - sol.s[i]);
    }
    let (s0, s1) = (sol.s[0], sol.s[n]);
    let x: Vec<f64> = sol
        .s
        .iter()
        .zip(&sol.x)
        .map(|(&s, &xj)| {
            let h = (0.5 * window).min(s - s0).min(s1 - s);
            if h <= 0.0 {
                xj
            } else {
                (integral(sol, &f, s + h) - integral(sol, &f, s - h)) / (2.0 * h)
            }
        })
        .collect();
    let u: Vec<f64> = (0..n)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * (sol.s[i + 1] - sol.s[i])))
        .collect();
    let mut k2: f64 = 1.0;
    for i in 0..n {
        for (p, xp) in [(i, x[i]), (i + 1, x[i + 1])] {
            if tp.x_max(p).is_finite() && tp.x_max(p) > 0.0 {
                k2 = k2.max(xp / tp.x_max(p));
            }
            for (k, c) in tp.constraints(p).iter().enumerate() {
                let dynamic = c.a * u[i] + c.b * xp;
                let need = if dynamic > 0.0 {
                    dynamic / (c.hi - c.c)
                } else if dynamic < 0.0 {
                    dynamic / (c.lo - c.c)
                } else {
                    1.0
                };
                if !(need >= 0.0) || need.is_infinite() {
                    return Err(RetimeError::Timing(format!(
                        "the smoothed timing cannot be slowed into {} at s = {:.6}: its static part is at the limit",
                        path_point::constraint_name(k),
                        sol.s[p]
                    )));
                }
                k2 = k2.max(need);
            }
        }
    }
    let mut t = vec![0.0; n + 1];
    for i in 0..n {
        let v = x[i].sqrt() + x[i + 1].sqrt();
        if !(v > 0.0) {
            return Err(RetimeError::Timing(format!(
                "the smoothed timing stops at s = {:.6}",
                sol.s[i]
            )));
        }
        t[i + 1] = t[i] + 2.0 * (sol.s[i + 1] - sol.s[i]) / v;
    }
    Ok((
        topp::Solution {
            s: sol.s.clone(),
            total_time: t[n],
            x,
            u,
            t,
            controllable: sol.controllable.clone(),
        },
        k2.sqrt(),
    ))
}

/// Largest step of `s̈` between neighbouring intervals, 1/s².
pub(crate) fn max_sddot_step(sol: &topp::Solution) -> f64 {
    sol.u
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}
