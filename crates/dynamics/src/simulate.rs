//! Forward simulation: a task-space [`State`], one classical fixed-step RK4 step of the
//! forward dynamics ([`rk4_step`]) and the integration of many ([`simulate`]).

use nalgebra::Vector6;

use crate::error::DynamicsError;
use crate::robot::Robot;

/// A task-space state `(x, ẋ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Pose `x = [p; ψ θ φ]`.
    pub x: Vector6<f64>,
    /// Rate `ẋ`.
    pub xd: Vector6<f64>,
}

/// One classical fixed-step RK4 step of the forward dynamics from time `t`, with actuator
/// forces given as a function of time and state.
///
/// # Errors
/// Any error of [`Robot::forward_dynamics`] at a stage.
pub fn rk4_step<F>(
    robot: &Robot,
    s: &State,
    t: f64,
    dt: f64,
    forces: &mut F,
) -> Result<State, DynamicsError>
where
    F: FnMut(f64, &State) -> Vector6<f64>,
{
    let mut deriv = |t: f64, st: &State| -> Result<(Vector6<f64>, Vector6<f64>), DynamicsError> {
        let f = forces(t, st);
        Ok((st.xd, robot.forward_dynamics(&st.x, &st.xd, &f)?))
    };
    let add = |s: &State, k: &(Vector6<f64>, Vector6<f64>), h: f64| State {
        x: s.x + k.0 * h,
        xd: s.xd + k.1 * h,
    };
    let k1 = deriv(t, s)?;
    let k2 = deriv(t + 0.5 * dt, &add(s, &k1, 0.5 * dt))?;
    let k3 = deriv(t + 0.5 * dt, &add(s, &k2, 0.5 * dt))?;
    let k4 = deriv(t + dt, &add(s, &k3, dt))?;
    Ok(State {
        x: s.x + (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * (dt / 6.0),
        xd: s.xd + (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * (dt / 6.0),
    })
}

/// Integrate the forward dynamics with fixed-step RK4 for `steps` steps of `dt` from
/// `(t0, initial)`. Returns the `steps + 1` states including the initial one.
///
/// # Errors
/// The first error of [`rk4_step`].
pub fn simulate<F>(
    robot: &Robot,
    initial: State,
    t0: f64,
    dt: f64,
    steps: usize,
    mut forces: F,
) -> Result<Vec<State>, DynamicsError>
where
    F: FnMut(f64, &State) -> Vector6<f64>,
{
    let mut out = Vec::with_capacity(steps + 1);
    out.push(initial);
    let mut s = initial;
    for k in 0..steps {
        s = rk4_step(robot, &s, t0 + k as f64 * dt, dt, &mut forces)?;
        out.push(s);
    }
    Ok(out)
}
