//! The continuous-`s̈` timing of the jerk-limited solver: node values of `ṡ²` and `s̈`,
//! `s̈` linear in `s` inside each interval (so `ṡ²` quadratic), and at a rest end the
//! constant-path-jerk start (or stop) `s = j t³/6`.
//!
//! Times come from `∫ ds/ṡ`: in closed form in a rest interval (`t = 3(s − s_0)/ṡ`),
//! by adaptive Gauss–Legendre quadrature of `1/√(ṡ²)` (a polynomial under the root, so
//! smooth where `ṡ² > 0`) elsewhere; `state_at` inverts it by safeguarded Newton steps.

use crate::timing::{PathState, Solution, Timing};

/// A jerk-limited timing (see [`crate::jerk::solve`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JerkSolution {
    /// The grid `s_0 … s_N`.
    pub s: Vec<f64>,
    /// `ṡ²` at every grid point.
    pub x: Vec<f64>,
    /// `s̈` at every grid point (`s̈` is continuous and linear in `s` inside an interval;
    /// 0 at a rest end).
    pub sdd: Vec<f64>,
    /// Time at every grid point, `t_0 = 0`.
    pub t: Vec<f64>,
    /// `t_N`, s.
    pub total_time: f64,
    /// The first interval starts at rest with constant path jerk (`s̈ = 0` at `s_0`).
    pub rest_start: bool,
    /// The last interval stops at rest with constant path jerk (`s̈ = 0` at `s_N`).
    pub rest_end: bool,
    /// The uniform slow-down `κ ≥ 1` that the final exact check applied (1: none needed).
    pub slowdown: f64,
    /// Sequential convex programming iterations (conic solves).
    pub iterations: usize,
    /// Largest `|q⃛| / limit` over both ends of every interval (exact, after `slowdown`).
    pub max_jerk_ratio: f64,
    /// The unlimited time-optimal time of the same problem (TOPP-RA), s.
    pub time_optimal: f64,
}

/// Gauss–Legendre nodes and weights on `[-1, 1]`, 5 points (exact for degree 9).
const GL_X: [f64; 5] = [
    0.0,
    -0.538_469_310_105_683_1,
    0.538_469_310_105_683_1,
    -0.906_179_845_938_664,
    0.906_179_845_938_664,
];
const GL_W: [f64; 5] = [
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_47,
    0.478_628_670_499_366_47,
    0.236_926_885_056_189_08,
    0.236_926_885_056_189_08,
];

fn gl(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    h * GL_X
        .iter()
        .zip(GL_W)
        .map(|(x, w)| w * f(m + h * x))
        .sum::<f64>()
}

/// `∫_a^b f` by recursive halving until the two halves agree with the whole to `tol`
/// (depth-limited: 30 halvings reach a 1e-9 share of the interval).
fn adaptive(f: &impl Fn(f64) -> f64, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let (l, r) = (gl(f, a, m), gl(f, m, b));
    if depth == 0 || (l + r - whole).abs() <= tol {
        l + r
    } else {
        adaptive(f, a, m, l, 0.5 * tol, depth - 1) + adaptive(f, m, b, r, 0.5 * tol, depth - 1)
    }
}

impl JerkSolution {
    /// Number of intervals.
    fn n(&self) -> usize {
        self.s.len() - 1
    }

    fn is_rest_start(&self, i: usize) -> bool {
        i == 0 && self.rest_start
    }

    fn is_rest_end(&self, i: usize) -> bool {
        i + 1 == self.n() && self.rest_end
    }

    /// `(ṡ², s̈)` at `τ = s − s_i` inside interval `i` (see the module docs).
    pub(crate) fn xa_in(&self, i: usize, tau: f64) -> (f64, f64) {
        let d = self.s[i + 1] - self.s[i];
        let tau = tau.clamp(0.0, d);
        if self.is_rest_start(i) {
            let r = tau / d;
            (self.x[1] * r.powf(4.0 / 3.0), self.sdd[1] * r.cbrt())
        } else if self.is_rest_end(i) {
            let r = 1.0 - tau / d;
            (self.x[i] * r.powf(4.0 / 3.0), self.sdd[i] * r.cbrt())
        } else {
            let g = (self.sdd[i + 1] - self.sdd[i]) / d;
            let x = self.x[i] + 2.0 * self.sdd[i] * tau + g * tau * tau;
            (x.max(0.0), self.sdd[i] + g * tau)
        }
    }

    /// Path jerk `s⃛` at `τ = s − s_i` inside interval `i`.
    pub fn sddd_in(&self, i: usize, tau: f64) -> f64 {
        let d = self.s[i + 1] - self.s[i];
        if self.is_rest_start(i) {
            // s = j t³/6 with t_1 = 3Δ/ṡ_1 and s̈_1 = j t_1.
            self.sdd[1] * self.x[1].sqrt() / (3.0 * d)
        } else if self.is_rest_end(i) {
            -self.sdd[i] * self.x[i].sqrt() / (3.0 * d)
        } else {
            let (x, _) = self.xa_in(i, tau);
            x.sqrt() * (self.sdd[i + 1] - self.sdd[i]) / d
        }
    }

    /// Time from `s_i` to `s_i + τ` inside interval `i`.
    pub(crate) fn time_in(&self, i: usize, tau: f64) -> f64 {
        let d = self.s[i + 1] - self.s[i];
        let tau = tau.clamp(0.0, d);
        if self.is_rest_start(i) {
            let (x, _) = self.xa_in(i, tau);
            if tau == 0.0 {
                0.0
            } else {
                3.0 * tau / x.sqrt()
            }
        } else if self.is_rest_end(i) {
            let whole = 3.0 * d / self.x[i].sqrt();
            let (x, _) = self.xa_in(i, tau);
            let rest = d - tau;
            if rest <= 0.0 {
                whole
            } else {
                whole - 3.0 * rest / x.sqrt()
            }
        } else {
            if tau == 0.0 {
                return 0.0;
            }
            let f = |v: f64| 1.0 / self.xa_in(i, v).0.sqrt();
            let whole = gl(&f, 0.0, tau);
            // Relative 1e-12 of the estimate: far below the output's timing resolution.
            adaptive(&f, 0.0, tau, whole, 1e-12 * whole.abs().max(1e-300), 30)
        }
    }

    /// Node times from the node values (fills `t` and `total_time`). `Err(i)` if interval
    /// `i` never ends (its speed vanishes or its time is not finite).
    pub(crate) fn compute_times(&mut self) -> Result<(), usize> {
        let n = self.n();
        self.t = vec![0.0; n + 1];
        for i in 0..n {
            let dt = self.time_in(i, self.s[i + 1] - self.s[i]);
            if !(dt.is_finite() && dt > 0.0) {
                return Err(i);
            }
            self.t[i + 1] = self.t[i] + dt;
        }
        self.total_time = self.t[n];
        Ok(())
    }

    /// The same node speeds as a [`Solution`] of the piecewise-constant-`s̈` kind (each
    /// interval's `s̈` its mean over `s`, `(ṡ²_{i+1} − ṡ²_i)/(2Δ_i)`), with this timing's
    /// node times: for sums and integrals over the grid nodes. Its `state_at` is the
    /// piecewise-constant approximation, not this timing: sample with [`Timing`] on `self`.
    pub fn grid_solution(&self) -> Solution {
        let n = self.n();
        Solution {
            s: self.s.clone(),
            x: self.x.clone(),
            u: (0..n)
                .map(|i| (self.x[i + 1] - self.x[i]) / (2.0 * (self.s[i + 1] - self.s[i])))
                .collect(),
            t: self.t.clone(),
            total_time: self.total_time,
            controllable: Vec::new(),
        }
    }

    /// This timing slowed uniformly by `k` (`ṡ/k`, `s̈/k²`, times `k·t`).
    pub(crate) fn slowed(&self, k: f64) -> JerkSolution {
        let k2 = k * k;
        JerkSolution {
            x: self.x.iter().map(|v| v / k2).collect(),
            sdd: self.sdd.iter().map(|v| v / k2).collect(),
            t: self.t.iter().map(|v| v * k).collect(),
            total_time: self.total_time * k,
            slowdown: self.slowdown * k,
            ..self.clone()
        }
    }
}

impl Timing for JerkSolution {
    fn grid(&self) -> &[f64] {
        &self.s
    }

    fn total_time(&self) -> f64 {
        self.total_time
    }

    fn state_at(&self, t: f64) -> PathState {
        let n = self.n();
        let t = t.clamp(0.0, self.total_time);
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n) - 1;
        let d = self.s[i + 1] - self.s[i];
        let target = t - self.t[i];
        let dt = self.t[i + 1] - self.t[i];
        let tau = if self.is_rest_start(i) {
            // t = 3Δ r^{1/3} / ṡ_1 with r = τ/Δ.
            d * (target * self.x[1].sqrt() / (3.0 * d)).powi(3)
        } else if self.is_rest_end(i) {
            let left = (dt - target).max(0.0);
            d * (1.0 - (left * self.x[i].sqrt() / (3.0 * d)).powi(3))
        } else {
            // Newton on time_in(τ) = target (time_in' = 1/ṡ > 0, convex or concave by
            // the sign of s̈), kept inside a bracket that bisection shrinks if a step
            // leaves it.
            let (mut lo, mut hi) = (0.0, d);
            let mut tau = d * (target / dt).clamp(0.0, 1.0);
            for _ in 0..60 {
                let f = self.time_in(i, tau) - target;
                if f.abs() <= 1e-13 * dt.max(1e-300) {
                    break;
                }
                if f > 0.0 {
                    hi = tau;
                } else {
                    lo = tau;
                }
                let sd = self.xa_in(i, tau).0.sqrt();
                let next = tau - f * sd;
                tau = if next > lo && next < hi {
                    next
                } else {
                    0.5 * (lo + hi)
                };
                if hi - lo <= 1e-15 * d {
                    break;
                }
            }
            tau
        };
        self.state_in(i, self.s[i] + tau)
    }

    fn state_in(&self, i: usize, s: f64) -> PathState {
        let (x, a) = self.xa_in(i, s - self.s[i]);
        PathState {
            s: s.clamp(self.s[i], self.s[i + 1]),
            sd: x.sqrt(),
            sdd: a,
        }
    }
}
