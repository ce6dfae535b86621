//! Forward kinematics: the platform pose `x = [p; ψ θ φ]` (ZYX Euler angles, Eq. 34) of
//! six given leg lengths, by damped Newton on the loop-closure equations (Eq. 2)
//! `l_i(x) − l_i = 0` from a seed pose, on the seed's branch (the sign of `det(Jacob)`).
//!
//! The function inverted is [`Robot::leg_vector`]'s leg length `l_i = |p + R_B b_i − a_i|`,
//! the one [`Robot::kinematics`] reports; the Newton matrix is its exact derivative with
//! respect to the pose parameters, `∂l/∂x = Jacob · diag(I₃, C_B)` (Eqs. 11, 35).
//!
//! Architecture Invariant: forward kinematics builds on `kinematics` (the leg length it
//! inverts, the singularity threshold) and knows nothing of the dynamics.

use geometry::{c_l, rotation_zyx};
use nalgebra::{Matrix6, Vector3, Vector6};

use crate::error::ForwardKinematicsError;
use crate::kinematics::DEFAULT_SINGULARITY_RCOND;
use crate::robot::Robot;

/// Default convergence tolerance on `max_i |l_i(x) − l_i|`, m.
///
/// The leg lengths of the shipped machines are 0.5–3 m, where one ulp is 1.1e-16 to
/// 4.4e-16 m; `|L_i|` carries a few ulps of rounding, so the residual's noise floor is
/// about 1e-15 m. 1e-12 m sits three orders above it (Newton reaches it in one quadratic
/// step from a 1e-7 m residual, never chasing noise) and two below the 1e-10 m a round
/// trip must meet: the pose error is `(∂l/∂x)⁻¹ r`, and `‖(∂l/∂x)⁻¹‖` stays below 10
/// (m/m, rad/m) on the shipped machines' workspaces away from singularities.
pub const FK_TOLERANCE: f64 = 1e-12;

/// Default cap on Newton iterations, over all solves of a continuation. From a seed a few
/// centimetres and degrees away Newton converges in 3–5; 200 leaves room for a
/// continuation of some 40 steps (the halvings that find its step length included)
/// while bounding the work of a hopeless case to about 100 µs.
pub const FK_MAX_ITERATIONS: usize = 200;

/// Largest orientation change of one Newton step, rad per Euler angle. A step is scaled
/// down to it (and to [`MAX_POSITION_STEP`]) so that Newton walks towards the solution
/// nearest the seed instead of jumping to another assembly mode; 0.2 rad is well inside
/// the region where the closure equations are close to their linearisation.
const MAX_ANGLE_STEP: f64 = 0.2;
/// Largest position change of one Newton step as a fraction of the longest leg (the
/// machine's size): 0.2, for the reason of [`MAX_ANGLE_STEP`].
const MAX_POSITION_STEP: f64 = 0.2;
/// Iterations one Newton solve of the continuation may take before its step is halved:
/// from a predictor within the quadratic region Newton needs 3–6; one that needs more is
/// wandering (towards another assembly mode or a residual minimum), and a shorter step
/// is the cure.
const SUBSTEP_ITERATIONS: usize = 10;
/// Tolerance of the intermediate solves of the continuation, m: they only carry the pose
/// to the next one, whose first Newton step removes this residual quadratically.
const SUBSTEP_TOLERANCE: f64 = 1e-8;
/// Smallest continuation step (fraction of the way from the seed's lengths to the
/// target's): a walk that needs shorter steps is stuck at a fold (a singularity) or the
/// edge of the reachable lengths. 2⁻²⁰ ≈ 1e-6 of a length change of centimetres is
/// below the tolerance of a solve anyway.
const MIN_CONTINUATION_STEP: f64 = 1.0 / (1u64 << 20) as f64;
/// Armijo constant of the backtracking line search on `‖r‖²` (the customary 1e-4: any
/// decrease a Newton step along a descent direction makes is accepted).
const ARMIJO: f64 = 1e-4;
/// The line search gives up below this step fraction: 2⁻³⁰ of a Newton step reduces
/// nothing a real step would.
const MIN_STEP: f64 = 1.0 / (1u64 << 30) as f64;

const COORDINATES: [&str; 6] = ["px", "py", "pz", "psi", "theta", "phi"];

/// Settings of [`Robot::forward_kinematics_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardKinematicsOptions {
    /// Converged when `max_i |l_i(x) − l_i|` is at most this, m (default
    /// [`FK_TOLERANCE`]). A tolerance below the residual's noise floor (about 1e-15 m)
    /// may never be met.
    pub tolerance: f64,
    /// Newton iterations at most, over all solves (default [`FK_MAX_ITERATIONS`]).
    pub max_iterations: usize,
    /// When a Newton solve from the seed fails, lands on the other branch or needs more
    /// than 10 iterations, walk the lengths from the seed's to the target in shorter
    /// steps, solving each from the last (default `true`). `false`: one damped Newton
    /// solve, whose failure is the error.
    pub continuation: bool,
}

impl Default for ForwardKinematicsOptions {
    fn default() -> Self {
        Self {
            tolerance: FK_TOLERANCE,
            max_iterations: FK_MAX_ITERATIONS,
            continuation: true,
        }
    }
}

/// A solution of [`Robot::forward_kinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardKinematics {
    /// The pose `[px, py, pz, ψ, θ, φ]`, m and rad (ZYX Euler angles, as everywhere in
    /// the crate). The angles are not wrapped: they are near the seed's.
    pub pose: Vector6<f64>,
    /// `max_i |l_i(pose) − l_i|`, m: at most the tolerance.
    pub residual: f64,
    /// Newton iterations taken (0 when the seed already solves the lengths).
    pub iterations: usize,
    /// `det(Jacob)` at the pose: the seed's sign.
    pub det_jacobian: f64,
    /// Smallest over largest LU pivot of `Jacob` at the pose.
    pub pivot_ratio: f64,
}

/// The closure equations at a pose: residual `r = l(x) − l`, its derivative
/// `∂l/∂x`, and `Jacob` (Eq. 11).
#[derive(Clone)]
struct Closure {
    lengths: Vector6<f64>,
    residual: Vector6<f64>,
    derivative: Matrix6<f64>,
    jacob: Matrix6<f64>,
}

impl Robot {
    /// The closure residual and its exact derivative at `x`.
    #[inline]
    fn closure(&self, x: &Vector6<f64>, lengths: &Vector6<f64>) -> Closure {
        let rotation = rotation_zyx(x[3], x[4], x[5]);
        let p = Vector3::new(x[0], x[1], x[2]);
        // ω_B = C_B [ψ̇ θ̇ φ̇] (Eq. 35), so ∂l_i/∂[ψ θ φ] = mᵢᵀ C_B with mᵢ the moment
        // part of Jacob's row.
        let c_b = c_l(x[4], x[5]);
        let mut out = Closure {
            lengths: Vector6::zeros(),
            residual: Vector6::zeros(),
            derivative: Matrix6::zeros(),
            jacob: Matrix6::zeros(),
        };
        for i in 0..6 {
            let (_, vector) = self.leg_vector(i, &rotation, &p);
            let length = vector.norm();
            // The same operations as `Robot::kinematics`' row of `Jacob`.
            let unit = vector / length;
            let moment = self.platform_points[i].cross(&(rotation.transpose() * unit));
            let angular = c_b.transpose() * moment;
            out.lengths[i] = length;
            out.residual[i] = length - lengths[i];
            for c in 0..3 {
                out.jacob[(i, c)] = unit[c];
                out.jacob[(i, c + 3)] = moment[c];
                out.derivative[(i, c)] = unit[c];
                out.derivative[(i, c + 3)] = angular[c];
            }
        }
        out
    }

    /// The platform pose of the leg lengths `lengths` on the branch of the seed `near`,
    /// with the default [`ForwardKinematicsOptions`].
    ///
    /// `lengths` are the six leg lengths `l_i = |p + R_B b_i − a_i|` in m, base joint
    /// centre to platform joint centre: the `length` of [`Robot::kinematics`]' legs, the
    /// `lengths` of the inverse dynamics and the `l1..l6` columns of `trajectory.csv`
    /// (the joints' mountings turn their frames, not their centres, so they do not
    /// enter). They are not the strokes: `l_i = l_i1 + l_i2` with `l_i2` the leg's
    /// [`upper_length`](crate::Leg::upper_length).
    ///
    /// `near` is required, as the robot file holds no home pose and a 6-UPS platform has
    /// up to 40 assembly modes for one set of lengths: the answer is the solution Newton
    /// reaches from `near` (normally the nearest), and it is refused unless its
    /// `det(Jacob)` has the seed's sign. Method, tolerances and speed: `docs/dynamics.md`,
    /// "Forward kinematics".
    ///
    /// ```
    /// use dynamics::{Robot, nalgebra::Vector6};
    /// let robot = Robot::from_json_str(include_str!("../../../data/robots/chapter.json")).unwrap();
    /// let x = Vector6::new(1.2, 0.15, 0.5, 0.05, -0.05, 0.1);
    /// let lengths = robot.kinematics(&x).unwrap().lengths();
    /// let seed = x + Vector6::repeat(0.02);
    /// let fk = robot.forward_kinematics(lengths.as_slice(), &seed).unwrap();
    /// assert!((fk.pose - x).amax() < 1e-10);
    /// ```
    ///
    /// # Errors
    /// [`ForwardKinematicsError`]: the wrong number of lengths, a non-finite or
    /// non-positive length (naming the leg), a non-finite seed coordinate, a seed at a
    /// singularity; no convergence (the lengths are unreachable near the seed, or the seed
    /// is too far); a solution on the other branch or at a singularity.
    pub fn forward_kinematics(
        &self,
        lengths: &[f64],
        near: &Vector6<f64>,
    ) -> Result<ForwardKinematics, ForwardKinematicsError> {
        self.forward_kinematics_with(lengths, near, &ForwardKinematicsOptions::default())
    }

    /// [`Robot::forward_kinematics`] with other settings.
    ///
    /// # Errors
    /// As [`Robot::forward_kinematics`].
    pub fn forward_kinematics_with(
        &self,
        lengths: &[f64],
        near: &Vector6<f64>,
        options: &ForwardKinematicsOptions,
    ) -> Result<ForwardKinematics, ForwardKinematicsError> {
        let target = check_lengths(lengths)?;
        for (k, &value) in near.iter().enumerate() {
            if !value.is_finite() {
                return Err(ForwardKinematicsError::NonFiniteSeed {
                    coordinate: COORDINATES[k],
                    value,
                });
            }
        }
        let seed = self.closure(near, &target);
        let (seed_det, seed_rcond) = det_and_pivot_ratio(&seed.jacob);
        if !(seed_rcond >= DEFAULT_SINGULARITY_RCOND) {
            return Err(ForwardKinematicsError::SingularSeed {
                det: seed_det,
                rcond: seed_rcond,
                threshold: DEFAULT_SINGULARITY_RCOND,
                pose: (*near).into(),
            });
        }
        let newton = Newton {
            robot: self,
            max_position_step: MAX_POSITION_STEP * target.max(),
        };
        let seed_positive = seed_det.is_sign_positive();
        // Continuation walks the lengths from the seed's own to the target.
        let start = seed.lengths;
        let (mut x, mut closure) = (*near, seed);
        let (mut t, mut dt) = (0.0f64, 1.0f64);
        let mut iterations = 0;
        loop {
            let t_next = (t + dt).min(1.0);
            let last = t_next >= 1.0;
            let (goal, tolerance) = if last {
                (target, options.tolerance)
            } else {
                (
                    start + (target - start) * t_next,
                    options.tolerance.max(SUBSTEP_TOLERANCE),
                )
            };
            let remaining = options.max_iterations.saturating_sub(iterations);
            let cap = if options.continuation {
                remaining.min(SUBSTEP_ITERATIONS)
            } else {
                remaining
            };
            let attempt = newton.solve(x, closure.clone(), &goal, tolerance, cap);
            iterations += attempt.iterations;
            let error = match attempt.outcome {
                Ok(()) => {
                    let (det, rcond) = det_and_pivot_ratio(&attempt.closure.jacob);
                    if !(rcond >= DEFAULT_SINGULARITY_RCOND) {
                        ForwardKinematicsError::SingularSolution {
                            det,
                            rcond,
                            threshold: DEFAULT_SINGULARITY_RCOND,
                            pose: attempt.x.into(),
                        }
                    } else if det.is_sign_positive() != seed_positive {
                        ForwardKinematicsError::BranchChange {
                            seed_det,
                            det,
                            pose: attempt.x.into(),
                        }
                    } else if last {
                        let (x, closure, polished) =
                            newton.polish(attempt.x, attempt.closure, &target);
                        let (det, rcond) = det_and_pivot_ratio(&closure.jacob);
                        return Ok(ForwardKinematics {
                            pose: x,
                            residual: closure.residual.amax(),
                            iterations: iterations + polished,
                            det_jacobian: det,
                            pivot_ratio: rcond,
                        });
                    } else {
                        (x, closure, t) = (attempt.x, attempt.closure, t_next);
                        dt = (2.0 * dt).min(1.0 - t);
                        continue;
                    }
                }
                Err(why) => {
                    let at = if last {
                        attempt.closure
                    } else {
                        self.closure(&attempt.x, &target)
                    };
                    ForwardKinematicsError::NoConvergence {
                        iterations,
                        residual: at.residual.amax(),
                        tolerance: options.tolerance,
                        why,
                        progress: t,
                        pose: attempt.x.into(),
                    }
                }
            };
            dt *= 0.5;
            let out_of_budget = iterations >= options.max_iterations;
            if !options.continuation || (last && dt < MIN_CONTINUATION_STEP && !out_of_budget) {
                // The attempt at the target itself is the answer's error.
                return Err(error);
            }
            if out_of_budget || dt < MIN_CONTINUATION_STEP {
                return Err(ForwardKinematicsError::NoConvergence {
                    iterations,
                    residual: self.closure(&x, &target).residual.amax(),
                    tolerance: options.tolerance,
                    why: if out_of_budget {
                        "iteration cap reached"
                    } else {
                        "continuation stalled: a singularity or the edge of the reachable set lies between the seed's lengths and these"
                    },
                    progress: t,
                    pose: x.into(),
                });
            }
        }
    }
}

/// The damped Newton solver of the closure equations.
struct Newton<'a> {
    robot: &'a Robot,
    /// [`MAX_POSITION_STEP`] times the longest target length, m.
    max_position_step: f64,
}

/// Where one Newton solve ended.
struct Attempt {
    x: Vector6<f64>,
    closure: Closure,
    iterations: usize,
    /// `Err(why)` when the tolerance was not reached.
    outcome: Result<(), &'static str>,
}

impl Newton<'_> {
    /// Newton from `x` (whose closure, against any lengths, is `closure`) towards
    /// `goal` until `max_i |r_i| ≤ tolerance`, at most `cap` iterations: each step the
    /// Newton step, scaled down to [`MAX_ANGLE_STEP`] and `max_position_step`, then
    /// halved until `‖r‖²` falls by the Armijo fraction.
    fn solve(
        &self,
        mut x: Vector6<f64>,
        closure: Closure,
        goal: &Vector6<f64>,
        tolerance: f64,
        cap: usize,
    ) -> Attempt {
        let mut closure = Closure {
            residual: closure.lengths - goal,
            ..closure
        };
        let mut merit = closure.residual.norm_squared();
        let mut iterations = 0;
        let fail = |x, closure, iterations, why| Attempt {
            x,
            closure,
            iterations,
            outcome: Err(why),
        };
        // `!(a <= b)`: a NaN residual is not converged.
        while !(closure.residual.amax() <= tolerance) {
            if iterations >= cap {
                return fail(x, closure, iterations, "iteration cap reached");
            }
            iterations += 1;
            let Some(step) = newton_step(&closure) else {
                return fail(x, closure, iterations, "singular Newton matrix");
            };
            let position = Vector3::new(step[0], step[1], step[2]).norm();
            let angle = Vector3::new(step[3], step[4], step[5]).amax();
            let mut alpha = 1.0f64
                .min(self.max_position_step / position)
                .min(MAX_ANGLE_STEP / angle);
            loop {
                let trial_x = x + alpha * step;
                let trial = self.robot.closure(&trial_x, goal);
                let trial_merit = trial.residual.norm_squared();
                // Along the Newton direction d(‖r‖²)/dα = −2‖r‖².
                if trial_merit <= (1.0 - 2.0 * ARMIJO * alpha) * merit {
                    (x, closure, merit) = (trial_x, trial, trial_merit);
                    break;
                }
                alpha *= 0.5;
                if alpha < MIN_STEP {
                    return fail(x, closure, iterations, "line search failed");
                }
            }
        }
        Attempt {
            x,
            closure,
            iterations,
            outcome: Ok(()),
        }
    }

    /// One more full Newton step from a converged `x`, kept if it does not raise the
    /// residual: it takes the pose from within `‖(∂l/∂x)⁻¹‖ · tolerance` of the solution
    /// to within `‖(∂l/∂x)⁻¹‖` times the residual's rounding noise. Returns the pose, its
    /// closure and the iterations taken (0 or 1).
    fn polish(
        &self,
        x: Vector6<f64>,
        closure: Closure,
        target: &Vector6<f64>,
    ) -> (Vector6<f64>, Closure, usize) {
        if closure.residual.amax() == 0.0 {
            return (x, closure, 0);
        }
        let Some(step) = newton_step(&closure) else {
            return (x, closure, 0);
        };
        let next_x = x + step;
        let next = self.robot.closure(&next_x, target);
        if next.residual.amax() <= closure.residual.amax() {
            (next_x, next, 1)
        } else {
            (x, closure, 1)
        }
    }
}

/// The Newton step `−(∂l/∂x)⁻¹ r`, or `None` when the matrix is singular or the step
/// not finite.
fn newton_step(closure: &Closure) -> Option<Vector6<f64>> {
    closure
        .derivative
        .lu()
        .solve(&-closure.residual)
        .filter(|d| d.iter().all(|v| v.is_finite()))
}

/// Six finite positive lengths, or the error naming the first bad one.
fn check_lengths(lengths: &[f64]) -> Result<Vector6<f64>, ForwardKinematicsError> {
    if lengths.len() != 6 {
        return Err(ForwardKinematicsError::WrongCount { got: lengths.len() });
    }
    for (i, &value) in lengths.iter().enumerate() {
        if !value.is_finite() {
            return Err(ForwardKinematicsError::NonFiniteLength { leg: i + 1, value });
        }
        if !(value > 0.0) {
            return Err(ForwardKinematicsError::NonPositiveLength { leg: i + 1, value });
        }
    }
    Ok(Vector6::from_column_slice(lengths))
}

/// `det(Jacob)` and the ratio of its smallest to largest LU pivot (partial pivoting), as
/// the inverse dynamics measure them.
fn det_and_pivot_ratio(jacob: &Matrix6<f64>) -> (f64, f64) {
    let lu = jacob.lu();
    let u = lu.u();
    let pivots = u.diagonal().abs();
    let (lo, hi) = (pivots.min(), pivots.max());
    (lu.determinant(), if hi > 0.0 { lo / hi } else { 0.0 })
}

#[cfg(test)]
mod tests;
