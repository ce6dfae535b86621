//! The jerk-limited re-timing (`--jerk J`, `{"time-optimal": {"jerk": J}}`): the leg
//! jerk `l⃛ = l'·s⃛ + 3l''·ṡs̈ + l'''·ṡ³` bounded by `J` with the generic
//! [`topp::jerk::solve`], on the re-timing's grid and constraints.
//!
//! `l'` and `l''` come exactly from the inverse dynamics at each grid point (`PathPoint`);
//! `l'''` by central differences of `l''` over the neighbouring grid points (one-sided at
//! the ends). The path is a cubic B-spline in `s`, so `l''` is smooth between knots and
//! the difference has an `O(Δ²)` error there; at a knot `x'''` jumps and the difference
//! takes the mean of the two sides. The solver bounds the jerk at both ends of every
//! interval under `J·(1 − JERK_MARGIN)`; the written rows are then checked by finite
//! differences of their `l̈` (the mean jerk between two rows, never above the largest
//! jerk between them since `l̈` is continuous in time).

use serde::Serialize;

use crate::base::path_point::PathPoint;
use crate::base::trajectory::EvaluatedRow;
use crate::retime::rms_dp::RmsTiming;

/// Relative tightening of the jerk limit inside the solve: the jerk varies inside an
/// interval (with `ṡ` and the path's `l'''`), and the solve bounds it at the interval
/// ends only. 2 %: on the shipped `time` path at 1000 intervals the rows' largest
/// finite-difference jerk stayed below the limit with it (`timing.jerk` in
/// `summary.json`, docs/log/planner.md).
pub const JERK_MARGIN: f64 = 0.02;

/// Extra relative tightening of `l̇_max`, `l̈_max`, `f_max` for the jerk-limited solve (on
/// top of the re-timing's margin): its `s̈` is linear in `s` between grid points (and
/// `∝ s^(1/3)` in a rest interval), so a constraint curves more inside an interval than
/// under the bang-bang timing the grid refinement was made for. With the plain margin,
/// on the shipped `time` path at 1000 intervals, the sub-sampled `l̈` was 7e-5 over its
/// limit near the start (`timing.interval_check`).
pub const JERK_EXTRA_MARGIN: f64 = 2e-3;

/// Largest accepted jerk limit, m/s³ (far above any actuator's; keeps the solve's
/// scaling sane).
pub const MAX_JERK: f64 = 1e6;

/// What the jerk-limited timing did (`summary.json` `timing.jerk`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JerkReport {
    /// The leg jerk limit, m/s³.
    pub limit: f64,
    /// Relative tightening inside the solve ([`JERK_MARGIN`]).
    pub margin: f64,
    /// The bang-bang (unlimited) optimum on the same grid and limits, s.
    pub t_f_before: f64,
    /// The jerk-limited timing's travel time (with `rows_slowdown`, before any RMS
    /// slow-down), s.
    pub t_f_after: f64,
    /// The further uniform slow-down that brought the rows' jerk within the limit where
    /// it varied inside an interval by more than the margin (1: none needed).
    pub rows_slowdown: f64,
    /// Convex steps of the sequential convex programme.
    pub iterations: usize,
    /// Uniform slow-down the solver's exact check applied (1: none needed).
    pub solver_slowdown: f64,
    /// Wall time of the jerk-limited solve (the unlimited solve inside it included), s.
    pub solve_time_s: f64,
    /// Largest `|l⃛|` at the grid's interval ends (exact formula, central-difference
    /// `l'''`), m/s³.
    pub max_leg_jerk_grid: f64,
    /// Largest `|Δl̈/Δt|` between consecutive written rows, m/s³.
    pub max_leg_jerk_rows: f64,
    /// Largest `|Δl̈|` between consecutive written rows, m/s².
    pub max_lddot_step: f64,
    /// Where the bang-bang optimum broke the actuators' RMS rating: the travel time of
    /// the RMS-limited DP timing whose `ṡ²` capped the jerk-limited one's at every grid
    /// point, s (`rms_envelope` in `retime/jerk.rs`; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_envelope_t_f: Option<f64>,
}

/// `tp` with `ṡ²` at every grid point capped by the RMS-limited DP timing `rt` (slowed by
/// its residual factor), `ṡ²` of `rt` interpolated linearly in `s` between its grid
/// points (exact for its constant `s̈` per interval) where `tp`'s grid is finer. A
/// timing below that envelope everywhere is no faster anywhere than one that meets the
/// rating, so its dynamic forces are no larger, and what is left of the rating the
/// exact thermal slow-down after the solve takes care of.
///
/// # Errors
/// As [`topp::Problem::new`] (unreachable for a problem that was valid).
pub(crate) fn rms_envelope(
    tp: &topp::Problem,
    rt: &RmsTiming,
) -> Result<topp::Problem, topp::ToppError> {
    let sol = &rt.solution;
    let k2 = 1.0 / (rt.slowdown * rt.slowdown);
    let x_at = |s: f64| {
        let n = sol.s.len();
        let i = sol.s.partition_point(|&si| si <= s).clamp(1, n - 1) - 1;
        let (s0, s1) = (sol.s[i], sol.s[i + 1]);
        let w = ((s - s0) / (s1 - s0)).clamp(0.0, 1.0);
        (sol.x[i] + w * (sol.x[i + 1] - sol.x[i])) * k2
    };
    let grid = tp.grid().to_vec();
    let constraints = (0..grid.len())
        .flat_map(|i| tp.constraints(i).iter().copied())
        .collect();
    let x_max = grid
        .iter()
        .enumerate()
        .map(|(i, &s)| tp.x_max(i).min(x_at(s)))
        .collect();
    topp::Problem::new(grid, constraints, x_max)
}

/// The third-order rows (one per leg per grid point) with the limit tightened by
/// `margin`.
pub(crate) fn third_order(
    grid: &[f64],
    points: &[PathPoint],
    limit: f64,
) -> Vec<topp::jerk::ThirdOrder> {
    let n = grid.len() - 1;
    let mut out = Vec::with_capacity(6 * grid.len());
    for p in 0..=n {
        let (l, r) = (p.saturating_sub(1), (p + 1).min(n));
        let dddl = (points[r].ddl - points[l].ddl) / (grid[r] - grid[l]);
        for i in 0..6 {
            out.push(topp::jerk::ThirdOrder {
                d1: points[p].dl[i],
                d2: points[p].ddl[i],
                d3: dddl[i],
                limit,
            });
        }
    }
    out
}

/// Largest `|Δl̈/Δt|` and `|Δl̈|` between consecutive rows.
pub(crate) fn row_jerk(rows: &[EvaluatedRow]) -> (f64, f64) {
    let mut jerk: f64 = 0.0;
    let mut step: f64 = 0.0;
    for w in rows.windows(2) {
        let d = (w[1].id.accelerations - w[0].id.accelerations).amax();
        let dt = w[1].row.t - w[0].row.t;
        step = step.max(d);
        if dt > 0.0 {
            jerk = jerk.max(d / dt);
        }
    }
    (jerk, step)
}

/// The largest exact `|l⃛|` at both ends of every interval of `sol`.
pub(crate) fn grid_jerk(sol: &topp::jerk::JerkSolution, third: &[topp::jerk::ThirdOrder]) -> f64 {
    sol.max_jerk_ratio * third.first().map_or(0.0, |t| t.limit)
}
