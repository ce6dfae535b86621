//! Energy and generalised forces computed body by body from each body's own pose,
//! by numerical differentiation: an independent reference for the model's `M_p`, `D_p`,
//! `G_p`, which these functions never call.

use dynamics::Robot;
use dynamics::nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};
use geometry::vee;

/// Step for the inner central differences of body poses. With poses of order 1 m and
/// double precision, truncation (~h²) and round-off (~1e-16/h) are both ≤ 1e-10.
pub const H_POSE: f64 = 1e-6;

/// `(mass, inertia about the centre of gravity in the N frame, J_v, J_ω)` of one body.
pub type BodyJacobians = (f64, Matrix3<f64>, SMatrix<f64, 3, 6>, SMatrix<f64, 3, 6>);

/// Each body's velocity Jacobians at `x` by central differences of its pose:
/// `v_com = J_v ẋ` (N frame) and `ω_N = J_ω ẋ` from `vee(Ṙ Rᵀ)`.
pub fn body_jacobians(robot: &Robot, x: &Vector6<f64>) -> Vec<BodyJacobians> {
    let b0 = robot.bodies(x).expect("pose valid");
    let mut jv = vec![SMatrix::<f64, 3, 6>::zeros(); b0.len()];
    let mut jw = vec![SMatrix::<f64, 3, 6>::zeros(); b0.len()];
    for j in 0..6 {
        let mut e = Vector6::zeros();
        e[j] = H_POSE;
        let bp = robot.bodies(&(x + e)).expect("pose valid");
        let bm = robot.bodies(&(x - e)).expect("pose valid");
        for k in 0..b0.len() {
            let dv = (bp[k].com - bm[k].com) / (2.0 * H_POSE);
            let rdot = (bp[k].rotation - bm[k].rotation) / (2.0 * H_POSE);
            let w = vee(&(rdot * b0[k].rotation.transpose()));
            jv[k].set_column(j, &dv);
            jw[k].set_column(j, &w);
        }
    }
    b0.iter()
        .enumerate()
        .map(|(k, b)| {
            (
                b.mass,
                b.rotation * b.inertia_com * b.rotation.transpose(),
                jv[k],
                jw[k],
            )
        })
        .collect()
}

/// Mass matrix of the 13 bodies in task coordinates, `Σ m J_vᵀ J_v + J_ωᵀ I_N J_ω`,
/// assembled from body velocities (the true angular velocity of every frame, spin
/// included), not from `M_p`.
pub fn mass_matrix(robot: &Robot, x: &Vector6<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for (mass, i_n, jv, jw) in body_jacobians(robot, x) {
        m += mass * jv.transpose() * jv + jw.transpose() * i_n * jw;
    }
    m
}

/// Kinetic energy of the 13 bodies from their own velocities along a trajectory, computed
/// by central differences in time of each body's pose at `t ± h`.
pub fn kinetic_energy_along(
    robot: &Robot,
    pose_at: impl Fn(f64) -> Vector6<f64>,
    t: f64,
    h: f64,
) -> f64 {
    let b0 = robot.bodies(&pose_at(t)).expect("pose valid");
    let bp = robot.bodies(&pose_at(t + h)).expect("pose valid");
    let bm = robot.bodies(&pose_at(t - h)).expect("pose valid");
    let mut e = 0.0;
    for k in 0..b0.len() {
        let v: Vector3<f64> = (bp[k].com - bm[k].com) / (2.0 * h);
        let rdot = (bp[k].rotation - bm[k].rotation) / (2.0 * h);
        // Body-frame angular velocity: vee(Rᵀ Ṙ).
        let w = vee(&(b0[k].rotation.transpose() * rdot));
        e += 0.5 * b0[k].mass * v.norm_squared() + 0.5 * w.dot(&(b0[k].inertia_com * w));
    }
    e
}

/// Generalised forces from Lagrange's equations of the independent energy,
/// `Q = d/dt(M ẋ) − ½ ∂(ẋᵀ M ẋ)/∂x + ∂V/∂x`, along a trajectory given by its pose,
/// velocity and acceleration functions, at time `t`. Outer differences use step `h`
/// (in time for `d/dt`, in each coordinate for `∂/∂x`).
pub fn lagrange_forces(
    robot: &Robot,
    pose_at: impl Fn(f64) -> Vector6<f64>,
    xd: &Vector6<f64>,
    xdd: &Vector6<f64>,
    t: f64,
    h: f64,
) -> Vector6<f64> {
    let x = pose_at(t);
    let m = mass_matrix(robot, &x);
    let mdot =
        (mass_matrix(robot, &pose_at(t + h)) - mass_matrix(robot, &pose_at(t - h))) / (2.0 * h);
    let mut q = m * xdd + mdot * xd;
    for j in 0..6 {
        let mut e = Vector6::zeros();
        e[j] = h;
        let tp = xd.dot(&(mass_matrix(robot, &(x + e)) * xd));
        let tm = xd.dot(&(mass_matrix(robot, &(x - e)) * xd));
        let vp = robot.potential_energy(&(x + e)).expect("pose valid");
        let vm = robot.potential_energy(&(x - e)).expect("pose valid");
        q[j] += -0.5 * (tp - tm) / (2.0 * h) + (vp - vm) / (2.0 * h);
    }
    q
}
