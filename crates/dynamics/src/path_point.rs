//! The inverse dynamics a time parametrisation needs at one point of a path.
//!
//! Along a path `x(s)` timed by `s(t)`, `ẋ = x' ṡ` and `ẍ = x' s̈ + x'' ṡ²`, so the
//! actuator forces are `f = a(s) s̈ + b(s) ṡ² + c(s)` with
//! - `c = f(x, 0, 0)` (the forces at rest),
//! - `a = f(x, 0, x') − c`,
//! - `b = f(x, x', x'') − c`
//!
//! (the velocity terms are quadratic in `ẋ`, the acceleration terms linear in `ẍ`). The
//! planner's time-optimal timing forms these at every point of its grid. Three calls of
//! [`Robot::inverse_dynamics`] compute the pose's kinematics three times, walk the legs
//! three times and factorise `Jacob` three times. [`Robot::path_point_dynamics`] does the
//! same arithmetic with one kinematics, two leg walks (the one at `(0, x')` also forms the
//! wrench at rest) and one factorisation for the three right-hand sides, and gives the
//! three results bit for bit (tests/screens.rs).

use nalgebra::Vector6;

use crate::error::DynamicsError;
use crate::kinematics::{Kinematics, check_finite};
use crate::model::{InverseDynamics, solve_forces_for};
use crate::robot::Robot;

/// [`Robot::path_point_dynamics`]: the three inverse dynamics at one path point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPointDynamics {
    /// [`Robot::inverse_dynamics`]`(x, 0, 0)`: the forces at rest `c`, the leg lengths,
    /// `det(Jacob)`, the pivot ratio (rates and accelerations zero).
    pub at_rest: InverseDynamics,
    /// The forces of [`Robot::inverse_dynamics`]`(x, 0, x')`, that is `a + c`.
    pub accelerating: Vector6<f64>,
    /// [`Robot::inverse_dynamics`]`(x, x', x'')`: forces `b + c`, leg rates `l'(s)` and
    /// accelerations `l''(s)` (the leg motion at `ṡ = 1`, `s̈ = 0`).
    pub moving: InverseDynamics,
}

impl Robot {
    /// The inverse dynamics at the path point `x` with path derivatives `dx = x'` and
    /// `ddx = x''` that a time parametrisation needs (module docs): at rest, at
    /// `(ẋ, ẍ) = (0, x')` and at `(x', x'')`, each bit for bit what
    /// [`Robot::inverse_dynamics`] gives for those arguments, from one kinematics, two
    /// leg walks and one factorisation.
    ///
    /// # Errors
    /// An error exactly when one of the three [`Robot::inverse_dynamics`] calls fails
    /// (which one it names may differ).
    pub fn path_point_dynamics(
        &self,
        x: &Vector6<f64>,
        dx: &Vector6<f64>,
        ddx: &Vector6<f64>,
    ) -> Result<PathPointDynamics, DynamicsError> {
        let mut kin = Kinematics::EMPTY;
        self.path_point_dynamics_with_kinematics(x, dx, ddx, &mut kin)
    }

    /// [`Robot::path_point_dynamics`] that also hands back the kinematics at `x` in `kin`
    /// (as [`Robot::inverse_dynamics_with_kinematics`] does). Nothing is allocated.
    ///
    /// # Errors
    /// As [`Robot::path_point_dynamics`]; on `Err` the contents of `kin` are unspecified.
    pub fn path_point_dynamics_with_kinematics(
        &self,
        x: &Vector6<f64>,
        dx: &Vector6<f64>,
        ddx: &Vector6<f64>,
        kin: &mut Kinematics,
    ) -> Result<PathPointDynamics, DynamicsError> {
        check_finite(dx, "velocity")?;
        check_finite(ddx, "acceleration")?;
        self.kinematics_into(x, kin)?;
        let zero = Vector6::zeros();
        // At (0, x'), with the wrench at rest from the same walk; then at (x', x'').
        let accelerating = self.leg_walk::<true>(x, &zero, dx, kin)?;
        let moving = self.leg_walk::<false>(x, dx, ddx, kin)?;
        let ([f_rest, f_acc, f_mov], det, rcond) = solve_forces_for(
            &kin.jacobian,
            [&accelerating.rest, &accelerating.wrench, &moving.wrench],
            x,
        )?;
        let lengths = kin.lengths();
        Ok(PathPointDynamics {
            at_rest: InverseDynamics {
                forces: f_rest,
                lengths,
                // The rates depend on ẋ only, so the walk at ẋ = 0 gives the rates at
                // rest; the accelerations at rest are exact zeros.
                rates: accelerating.rates,
                accelerations: Vector6::zeros(),
                det_jacobian: det,
                pivot_ratio: rcond,
            },
            accelerating: f_acc,
            moving: InverseDynamics {
                forces: f_mov,
                lengths,
                rates: moving.rates,
                accelerations: moving.accelerations,
                det_jacobian: det,
                pivot_ratio: rcond,
            },
        })
    }
}
