//! Sampling a timed path: rows uniform in time at the output rate, and the sub-sampled
//! check of every grid interval (also the refinement test of the re-timing).

use dynamics::InverseDynamics;
use dynamics::nalgebra::Vector6;
use spline::RestToRestSpline;

use crate::base::path_point;
use crate::base::trajectory::EvaluatedRow;
use crate::base::trajectory::TrajectoryRow;
use crate::model::problem::Problem;
use crate::model::problem::path::geometry;
use crate::retime::types::IntervalCheck;

/// The state of the timed path at `(s, ṡ, s̈)`.
pub(super) fn state(
    problem: &Problem,
    path: &RestToRestSpline,
    st: topp::PathState,
    buf: &mut [Vec<f64>; 3],
) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    let (x, dx, ddx) = geometry(problem, path, st.s, buf);
    (x, dx * st.sd, dx * st.sdd + ddx * (st.sd * st.sd))
}

/// Rows at times `k / rate` for `k = 0, 1, …` up to the total time, and a last row at the
/// total time itself (the goal at rest), of the timing slowed by `slowdown` (`κ`: time
/// `κ·t`, `ṡ/κ`, `s̈/κ²`). Returns the rows and the number of failed ones.
pub fn sample_uniform<T: topp::Timing + ?Sized>(
    problem: &Problem,
    path: &RestToRestSpline,
    solution: &T,
    rate_hz: f64,
    slowdown: f64,
) -> (Vec<EvaluatedRow>, usize) {
    let tf = solution.total_time() * slowdown;
    let n_full = (tf * rate_hz).floor() as usize;
    let mut times: Vec<f64> = (0..=n_full).map(|k| k as f64 / rate_hz).collect();
    // A last sample closer than 1e-9 s to the end is the end itself (rounding).
    if tf - times[n_full] > 1e-9 {
        times.push(tf);
    } else {
        times[n_full] = tf;
    }
    let d = problem.dim();
    let mut buf = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    let mut rows = Vec::with_capacity(times.len());
    let mut failed = 0;
    for t in times {
        let st = solution.state_at(t / slowdown);
        let st = topp::PathState {
            sd: st.sd / slowdown,
            sdd: st.sdd / (slowdown * slowdown),
            ..st
        };
        let (x, xd, xdd) = state(problem, path, st, &mut buf);
        match problem.robot().inverse_dynamics(&x, &xd, &xdd) {
            Ok(id) => rows.push(EvaluatedRow {
                row: TrajectoryRow { t, x, xd, xdd },
                id,
            }),
            Err(_) => failed += 1,
        }
    }
    (rows, failed)
}

/// Evaluate the timed path at `k` inner points and both ends of interval `i` (the
/// timing's own state there, [`topp::Timing::state_in`]: for a [`topp::Solution`] the
/// interval's `s̈` and the exact `ṡ² = x_i + 2 u_i (s − s_i)`); calls `f` with `s` and the
/// inverse dynamics of each, and with `with_static` also the forces at rest at its pose
/// (from the same kinematics and factorisation,
/// `Robot::inverse_dynamics_and_static_with_kinematics`).
fn sub_sample<T: topp::Timing + ?Sized>(
    problem: &Problem,
    path: &RestToRestSpline,
    solution: &T,
    (i, k): (usize, usize),
    with_static: bool,
    buf: &mut [Vec<f64>; 3],
    mut f: impl FnMut(f64, &InverseDynamics, Option<&Vector6<f64>>),
) {
    let (s0, s1) = (solution.grid()[i], solution.grid()[i + 1]);
    let robot = problem.robot();
    let mut kin = dynamics::Kinematics::default();
    for j in 0..=k + 1 {
        let s = s0 + (s1 - s0) * j as f64 / (k + 1) as f64;
        let st = solution.state_in(i, s);
        let (p, v, a) = state(problem, path, st, buf);
        // A failure is counted by the dense check.
        if with_static {
            if let Ok((id, rest)) =
                robot.inverse_dynamics_and_static_with_kinematics(&p, &v, &a, &mut kin)
            {
                f(s, &id, Some(&rest));
            }
        } else if let Ok(id) = robot.inverse_dynamics(&p, &v, &a) {
            f(s, &id, None);
        }
    }
}

/// Worst ratio to its limit of any of `l̇`, `l̈`, `f` inside each interval.
pub(super) fn interval_ratios<T: topp::Timing + ?Sized>(
    problem: &Problem,
    path: &RestToRestSpline,
    solution: &T,
    k: usize,
) -> Vec<f64> {
    let lim = problem.task().limits;
    let d = problem.dim();
    let mut buf = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    // Under a clock tolerance δ the limits must also hold on clocks 1 + δ slower and
    // faster (check/time_scaling.rs): forces `f_s + u·(f − f_s)`, rates `√u·l̇`, accelerations
    // `u·l̈` at `u = (1 + δ)^∓2`, `f_s` the forces at rest at the pose.
    let tol = lim.clock_tolerance;
    let clocks = path_point::tolerance_clocks(tol);
    (0..solution.grid().len() - 1)
        .map(|i| {
            let mut w: f64 = 0.0;
            let mut f = |_, id: &InverseDynamics, rest: Option<&Vector6<f64>>| {
                w = w
                    .max(id.rates.amax() / lim.ldot_max)
                    .max(id.accelerations.amax() / lim.lddot_max)
                    .max(id.forces.amax() / lim.f_max);
                if let Some(rest) = rest {
                    let fast = clocks[1];
                    w = w
                        .max(fast.sqrt() * id.rates.amax() / lim.ldot_max)
                        .max(fast * id.accelerations.amax() / lim.lddot_max);
                    for u in clocks {
                        let f = rest + (id.forces - rest) * u;
                        w = w.max(f.amax() / lim.f_max);
                    }
                }
            };
            sub_sample(problem, path, solution, (i, k), tol > 0.0, &mut buf, &mut f);
            w
        })
        .collect()
}

/// Sub-sample every interval at `k` inner points and its ends and report the worst ratios
/// to the true limits.
pub fn check_intervals<T: topp::Timing + ?Sized>(
    problem: &Problem,
    path: &RestToRestSpline,
    solution: &T,
    k: usize,
) -> IntervalCheck {
    let lim = problem.task().limits;
    let d = problem.dim();
    let mut buf = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    let mut out = IntervalCheck {
        samples_per_interval: k,
        ldot_ratio: 0.0,
        lddot_ratio: 0.0,
        f_ratio: 0.0,
        lddot_worst_s: 0.0,
    };
    for i in 0..solution.grid().len() - 1 {
        sub_sample(
            problem,
            path,
            solution,
            (i, k),
            false,
            &mut buf,
            |s, id, _| {
                out.ldot_ratio = out.ldot_ratio.max(id.rates.amax() / lim.ldot_max);
                out.f_ratio = out.f_ratio.max(id.forces.amax() / lim.f_max);
                let r = id.accelerations.amax() / lim.lddot_max;
                if r > out.lddot_ratio {
                    out.lddot_ratio = r;
                    out.lddot_worst_s = s;
                }
            },
        );
    }
    out
}
