//! The RMS (thermal) limit of a re-timing: the one actuator limit that is an integral
//! over the whole motion, so not a constraint of the time-optimal problem. Slowing a
//! timing uniformly by `K` gives forces `f = c + g/K²` (`g = a s̈ + b ṡ²` of the unslowed
//! timing, `c` the static forces), so per leg
//! `RMS²(K) = (1/T)∫(c + g y)² dt = A y² + 2B y + C` with `y = 1/K²`, integrals over the
//! unslowed timing: a convex quadratic in `y`, whose sub-level set is an interval. The
//! fastest uniform slow-down that meets every leg's `continuous_force` is then the largest
//! `y` in the intersection of those intervals.

use crate::base::path_point::PathPoint;

/// The smallest total slow-down `K ≥ k0` (`k0` the one already asked for) at which every
/// leg's RMS force over the timing `sol` (trapezoid over its grid, node `j` with the `s̈`
/// of the interval it starts) is within `continuous_force·(1 − margin)`; `k0` itself
/// when it already is, or when no slow-down can meet it (then the dense check reports
/// the excess). `None` without actuator data.
pub(crate) fn thermal_slowdown(
    robot: &dynamics::Robot,
    sol: &topp::Solution,
    points: &[PathPoint],
    k0: f64,
    margin: f64,
) -> Option<f64> {
    let acts = robot.actuators()?;
    let n = sol.u.len();
    let t = sol.total_time;
    if n == 0 || t <= 0.0 || points.len() != n + 1 {
        return Some(k0);
    }
    // Per leg: ∫g², ∫g c, ∫c² over the unslowed timing.
    let mut q = [[0.0f64; 3]; 6];
    let node = |j: usize| {
        let pt = &points[j];
        let g = pt.a * sol.u[j.min(n - 1)] + pt.b * sol.x[j];
        (g, pt.at_rest.forces)
    };
    let mut prev = node(0);
    for j in 0..n {
        let next = node(j + 1);
        let dt = sol.t[j + 1] - sol.t[j];
        for i in 0..6 {
            q[i][0] += 0.5 * (prev.0[i] * prev.0[i] + next.0[i] * next.0[i]) * dt;
            q[i][1] += 0.5 * (prev.0[i] * prev.1[i] + next.0[i] * next.1[i]) * dt;
            q[i][2] += 0.5 * (prev.1[i] * prev.1[i] + next.1[i] * next.1[i]) * dt;
        }
        prev = next;
    }
    let y0 = 1.0 / (k0 * k0);
    let (mut lo, mut hi) = (0.0f64, y0);
    for i in 0..6 {
        let limit = acts[i].continuous_force * (1.0 - margin);
        let (a, b, c) = (q[i][0] / t, q[i][1] / t, q[i][2] / t - limit * limit);
        // a y² + 2 b y + c ≤ 0.
        if a <= 0.0 {
            // g ≡ 0: the static RMS alone.
            if c > 0.0 {
                return Some(k0);
            }
            continue;
        }
        let disc = b * b - a * c;
        if disc < 0.0 {
            return Some(k0);
        }
        let r = disc.sqrt();
        lo = lo.max((-b - r) / a);
        hi = hi.min((-b + r) / a);
    }
    if hi < lo || hi <= 0.0 {
        return Some(k0);
    }
    Some(1.0 / hi.sqrt())
}
