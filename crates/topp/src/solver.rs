//! The TOPP-RA passes: controllable sets backwards, then the greedy forward pass.

use crate::error::{Conflict, Source, ToppError};
use crate::problem::{Options, Problem};
use crate::stage::{Stage, StageKind};
use crate::timing::Solution;

/// Solve with fresh buffers; see [`Solver`] to reuse them.
///
/// # Errors
/// [`ToppError::Invalid`] for unusable end speeds; [`ToppError::Infeasible`] naming the
/// grid point and the constraint(s) when no timing exists.
pub fn solve(problem: &Problem, options: &Options) -> Result<Solution, ToppError> {
    Solver::default().solve(problem, options)
}

/// Scratch space reused across solves (the per-interval half-planes), so repeated solves
/// allocate only their [`Solution`].
#[derive(Debug, Clone, Default)]
pub struct Solver {
    stage: Stage,
}

impl Solver {
    /// The time-optimal timing of `problem`: backward controllable sets, then a forward
    /// greedy pass.
    ///
    /// # Errors
    /// See [`solve`].
    pub fn solve(&mut self, problem: &Problem, options: &Options) -> Result<Solution, ToppError> {
        for (name, v) in [
            ("start_speed", options.start_speed),
            ("end_speed", options.end_speed),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ToppError::invalid(
                    name,
                    format!("must be non-negative and finite, got {v}"),
                ));
            }
        }
        let grid = problem.grid();
        let n = grid.len() - 1;
        let x_start = options.start_speed.powi(2);
        let x_end = options.end_speed.powi(2);
        let infeasible = |index: usize, reason: Conflict| ToppError::Infeasible {
            index,
            s: grid[index],
            reason,
        };
        // K_N: the end speed, if the last point admits it with some s̈.
        let st = &mut self.stage;
        st.reset_hint();
        st.build(problem, n, StageKind::Last, options.discretisation);
        st.restrict_x(x_end, x_end, Source::EndSpeed);
        let x_n = st.min_x().map_err(|c| infeasible(n, c))?;
        let mut k = vec![[0.0; 2]; n + 1];
        k[n] = [x_n, x_n];
        for i in (0..n).rev() {
            st.build(
                problem,
                i,
                StageKind::Interval { next: k[i + 1] },
                options.discretisation,
            );
            let lo = st.min_x().map_err(|c| infeasible(i, c))?;
            let hi = st.max_x(lo).map_err(|c| infeasible(i, c))?;
            k[i] = [lo, hi];
        }
        // A relative tolerance of 1e-9 on the start: K_0's ends carry the rounding of N
        // backward steps, and a start speed exactly at its edge must be accepted.
        let tol0 = 1e-9 * k[0][1].max(1.0);
        if x_start < k[0][0] - tol0 || x_start > k[0][1] + tol0 {
            return Err(infeasible(
                0,
                Conflict::StartSpeed {
                    x: x_start,
                    reachable: k[0],
                },
            ));
        }
        let mut x = vec![0.0; n + 1];
        let mut u = vec![0.0; n];
        let mut t = vec![0.0; n + 1];
        x[0] = x_start.clamp(k[0][0], k[0][1]);
        for i in 0..n {
            let ui = Stage::max_u(problem, i, x[i], k[i + 1], options.discretisation);
            if !ui.is_finite() {
                return Err(infeasible(i, Conflict::Unbounded));
            }
            let d = grid[i + 1] - grid[i];
            let xn = (x[i] + 2.0 * d * ui)
                .clamp(k[i + 1][0], k[i + 1][1])
                .max(0.0);
            // Keep u consistent with the clamped x (the clamp only removes rounding).
            u[i] = (xn - x[i]) / (2.0 * d);
            x[i + 1] = xn;
            let v = x[i].sqrt() + xn.sqrt();
            if !(v > 0.0) {
                return Err(infeasible(i, Conflict::Standstill));
            }
            t[i + 1] = t[i] + 2.0 * d / v;
        }
        Ok(Solution {
            s: grid.to_vec(),
            total_time: t[n],
            x,
            u,
            t,
            controllable: k,
        })
    }
}
