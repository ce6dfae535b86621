//! The path's leg quantities at grid points of `s` and the timing problem built from them:
//! the coefficients `a(s)`, `b(s)`, `c(s)`, `l'(s)`, `l''(s)` of every leg from three
//! inverse-dynamics calls, the constraints and speed bound of each point, and `topp`'s
//! errors named by leg limit.

use dynamics::nalgebra::Vector6;
use spline::RestToRestSpline;

use crate::base::error::RetimeError;
use crate::base::path_point;
use crate::base::path_point::CONSTRAINTS_PER_POINT;
use crate::base::path_point::PathPoint;
use crate::base::path_point::TOLERANCE_CONSTRAINTS;
use crate::base::path_point::constraint_name;
use crate::model::actuation;
use crate::model::problem::Problem;

/// The path of `decision` in the path parameter (`s ∈ [0, 1]`).
pub(crate) fn path_of(problem: &Problem, decision: &[f64]) -> RestToRestSpline {
    problem
        .spline(decision)
        .with_time(0.0, 1.0)
        .expect("[0, 1] is a valid time range")
}

/// Pose, `x'(s)` and `x''(s)` in task space.
pub(crate) fn geometry(
    problem: &Problem,
    path: &RestToRestSpline,
    s: f64,
    buf: &mut [Vec<f64>; 3],
) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    let [p, v, a] = buf;
    path.position(s, p).expect("s in [0, 1]");
    path.velocity(s, v).expect("s in [0, 1]");
    path.acceleration(s, a).expect("s in [0, 1]");
    problem.task_state(p, v, a)
}

/// The coefficients at one `s` (three inverse-dynamics calls).
pub(crate) fn path_point(
    problem: &Problem,
    path: &RestToRestSpline,
    s: f64,
    buf: &mut [Vec<f64>; 3],
) -> Result<PathPoint, RetimeError> {
    path_point_with_kinematics(problem, path, s, buf, &mut dynamics::Kinematics::default())
}

/// [`path_point()`] that also hands back the kinematics at the pose in `kin` (for the
/// machine limits, without computing them again).
pub(crate) fn path_point_with_kinematics(
    problem: &Problem,
    path: &RestToRestSpline,
    s: f64,
    buf: &mut [Vec<f64>; 3],
    kin: &mut dynamics::Kinematics,
) -> Result<PathPoint, RetimeError> {
    let (x, dx, ddx) = geometry(problem, path, s, buf);
    let robot = problem.robot();
    let fail = |source| RetimeError::Singular { s, source };
    // Bit for bit the three inverse dynamics at rest, at (0, x') and at (x', x''), from
    // one kinematics and one factorisation (dynamics/src/path_point.rs).
    let d = robot
        .path_point_dynamics_with_kinematics(&x, &dx, &ddx, kin)
        .map_err(fail)?;
    Ok(PathPoint {
        a: d.accelerating - d.at_rest.forces,
        b: d.moving.forces - d.at_rest.forces,
        dl: d.moving.rates,
        ddl: d.moving.accelerations,
        at_rest: d.at_rest,
    })
}

/// Append point `pt`'s constraints and speed bound with the limits tightened by `margin`.
pub(crate) fn push_constraints(
    problem: &Problem,
    pt: &PathPoint,
    margin: f64,
    cons: &mut Vec<topp::Constraint>,
    x_max: &mut Vec<f64>,
) {
    let lim = problem.task().limits;
    let (ldd, fm, ld) = (
        lim.lddot_max * (1.0 - margin),
        lim.f_max * (1.0 - margin),
        lim.ldot_max * (1.0 - margin),
    );
    for i in 0..6 {
        cons.push(topp::Constraint {
            a: pt.dl[i],
            b: pt.ddl[i],
            c: 0.0,
            lo: -ldd,
            hi: ldd,
        });
    }
    for i in 0..6 {
        // With actuator data, the envelope's conservative bound (crate::model::actuation).
        let fm = actuation::retime_force_limit(problem.robot(), i, fm, ld);
        cons.push(topp::Constraint {
            a: pt.a[i],
            b: pt.b[i],
            c: pt.at_rest.forces[i],
            lo: -fm,
            hi: fm,
        });
    }
    // Under a clock tolerance δ the same limits hold with the timing run uniformly
    // slower or faster by 1 + δ: `(s̈, ṡ²)` scaled by `u = (1 + δ)^∓2`, each force
    // `u·(a s̈ + b ṡ²) + c` (check/time_scaling.rs), each acceleration `u·(l' s̈ + l'' ṡ²)`, each
    // rate `√u·l' ṡ`. Slower only lowers the rates and accelerations, and `u` between the
    // two ends is kept by these, since every constraint is affine in `u`.
    let tol = lim.clock_tolerance;
    let mut ld = ld;
    if tol > 0.0 {
        let [slow, fast] = path_point::tolerance_clocks(tol);
        let force = |u: f64, i: usize| {
            let fm = actuation::retime_force_limit(problem.robot(), i, fm, ld);
            topp::Constraint {
                a: u * pt.a[i],
                b: u * pt.b[i],
                c: pt.at_rest.forces[i],
                lo: -fm,
                hi: fm,
            }
        };
        cons.extend((0..6).map(|i| force(slow, i)));
        cons.extend((0..6).map(|i| force(fast, i)));
        cons.extend((0..6).map(|i| topp::Constraint {
            a: fast * pt.dl[i],
            b: fast * pt.ddl[i],
            c: 0.0,
            lo: -ldd,
            hi: ldd,
        }));
        ld /= 1.0 + tol;
    }
    x_max.push(
        (0..6)
            .map(|i| topp::speed_bound(pt.dl[i], ld))
            .fold(f64::INFINITY, f64::min),
    );
}

/// Turn a `topp` error into one naming the leg limit.
pub(crate) fn timing_error(e: topp::ToppError) -> RetimeError {
    let name = |src: &topp::Source| match src {
        topp::Source::Constraint { k, point } => {
            format!("{} (grid point {point})", constraint_name(*k))
        }
        topp::Source::SpeedLimit { point } => format!("ldot_max (grid point {point})"),
        other => other.to_string(),
    };
    let text = match &e {
        topp::ToppError::Infeasible {
            index,
            s,
            reason: topp::Conflict::Pair { upper, lower },
        } => format!(
            "no timing of this path exists: at s = {s:.6} (grid point {index}) {} and {} cannot both hold",
            name(upper),
            name(lower)
        ),
        topp::ToppError::Infeasible {
            index,
            s,
            reason: topp::Conflict::Static { source, value, .. },
        } => format!(
            "no timing of this path exists: at s = {s:.6} (grid point {index}) {} is {value:.1} whatever the motion",
            name(source)
        ),
        other => format!("no timing of this path exists: {other}"),
    };
    RetimeError::Timing(text)
}

/// The leg quantities of a path on `n` equal intervals of `s`.
pub(crate) fn uniform_points(
    problem: &Problem,
    path: &RestToRestSpline,
    n: usize,
) -> Result<(Vec<f64>, Vec<PathPoint>), RetimeError> {
    let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let d = problem.dim();
    let mut buf = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    let points = grid
        .iter()
        .map(|&s| path_point(problem, path, s, &mut buf))
        .collect::<Result<_, _>>()?;
    Ok((grid, points))
}

/// The timing problem of the path points on `grid`.
pub(crate) fn timing_problem(
    problem: &Problem,
    grid: &[f64],
    points: &[PathPoint],
    margin: f64,
) -> Result<topp::Problem, RetimeError> {
    timing_problem_with(problem, grid, points, |_| margin)
}

/// [`timing_problem`] with a margin per grid point (`margin(j)` for point `j`).
pub(crate) fn timing_problem_with(
    problem: &Problem,
    grid: &[f64],
    points: &[PathPoint],
    margin: impl Fn(usize) -> f64,
) -> Result<topp::Problem, RetimeError> {
    let per_point = if problem.task().limits.clock_tolerance > 0.0 {
        CONSTRAINTS_PER_POINT + TOLERANCE_CONSTRAINTS
    } else {
        CONSTRAINTS_PER_POINT
    };
    let mut cons = Vec::with_capacity(points.len() * per_point);
    let mut x_max = Vec::with_capacity(points.len());
    for (j, pt) in points.iter().enumerate() {
        push_constraints(problem, pt, margin(j), &mut cons, &mut x_max);
    }
    topp::Problem::new(grid.to_vec(), cons, x_max).map_err(timing_error)
}
