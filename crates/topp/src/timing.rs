//! A timing: the piecewise-constant-`s̈` [`Solution`] of [`solve`](crate::solve), the
//! path state it yields and the [`Timing`] trait it shares with the jerk-limited one.

/// The time-optimal timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The grid `s_0 … s_N`.
    pub s: Vec<f64>,
    /// `x_i = ṡ²` at every grid point (`N + 1` values).
    pub x: Vec<f64>,
    /// `u_i = s̈` on interval `[s_i, s_{i+1}]` (`N` values; `s̈` jumps at grid points).
    pub u: Vec<f64>,
    /// Time at every grid point, `t_0 = 0`.
    pub t: Vec<f64>,
    /// `t_N`, s.
    pub total_time: f64,
    /// The controllable sets `K_i = [lo, hi]` of `x_i` from the backward pass.
    pub controllable: Vec<[f64; 2]>,
}

/// Path state at one time: `(s, ṡ, s̈)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// `s`.
    pub s: f64,
    /// `ṡ`.
    pub sd: f64,
    /// `s̈` (the value of the interval the time falls in; the right one at a grid point).
    pub sdd: f64,
}

impl Solution {
    /// `(s, ṡ, s̈)` at time `t`, exact for the piecewise-constant `s̈` (times outside
    /// `[0, total_time]` are clamped).
    pub fn state_at(&self, t: f64) -> PathState {
        let n = self.u.len();
        let t = t.clamp(0.0, self.total_time);
        // Interval i with t_i ≤ t < t_{i+1} (the last one for t = total_time).
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n) - 1;
        let tau = t - self.t[i];
        let sd0 = self.x[i].sqrt();
        let u = self.u[i];
        let s = (self.s[i] + sd0 * tau + 0.5 * u * tau * tau).clamp(self.s[i], self.s[i + 1]);
        let sd = (sd0 + u * tau).max(0.0);
        PathState { s, sd, sdd: u }
    }
}

/// A timing of a path on a grid: the path state at any time and anywhere inside a grid
/// interval. [`Solution`] (piecewise-constant `s̈`) and [`JerkSolution`](crate::jerk::JerkSolution) (continuous
/// `s̈`) both are one, so a user samples and checks either the same way.
pub trait Timing {
    /// The grid `s_0 … s_N`.
    fn grid(&self) -> &[f64];
    /// Travel time, s.
    fn total_time(&self) -> f64;
    /// `(s, ṡ, s̈)` at time `t` (clamped to `[0, total_time]`).
    fn state_at(&self, t: f64) -> PathState;
    /// `(s, ṡ, s̈)` where the path is at `s`, inside grid interval `i`
    /// (`s_i ≤ s ≤ s_{i+1}`; `s̈` of that interval where it jumps at a grid point).
    fn state_in(&self, i: usize, s: f64) -> PathState;
}

impl Timing for Solution {
    fn grid(&self) -> &[f64] {
        &self.s
    }

    fn total_time(&self) -> f64 {
        self.total_time
    }

    fn state_at(&self, t: f64) -> PathState {
        Solution::state_at(self, t)
    }

    fn state_in(&self, i: usize, s: f64) -> PathState {
        let u = self.u[i];
        let x = (self.x[i] + 2.0 * u * (s - self.s[i])).max(0.0);
        PathState {
            s,
            sd: x.sqrt(),
            sdd: u,
        }
    }
}
