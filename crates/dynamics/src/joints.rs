//! Passive joints: how each leg's base universal joint is mounted (its fixed first axis and
//! its neutral direction), the platform spherical joints' neutral directions, their limits,
//! and the joint angles at a pose. It validates the robot file's [`BaseJointSpec`] and
//! [`PlatformJointSpec`] (`spec.rs`) into [`BaseJoint`] and [`PlatformJoint`], and gives
//! their cheap, conservative screens.
//!
//! The base joint's first axis `a_i` (N frame) is fixed to the base; the second axis turns
//! about it and is perpendicular to `a_i` and to the leg. With a fixed rotation `Q_i`
//! (columns `e_1, e_2, a_i`) the leg frame is `R_i = Q_i Rz(α) Ry(β)`, the universal-joint
//! frame of the leg direction seen in the joint's own frame, `Q_iᵀ u_i`. It is undefined
//! where the leg lies along `±a_i` (the joint's lock). `Q_i`'s turn about `a_i` does not
//! change `R_i` (its y axis is `a_i × u_i / |a_i × u_i|` whatever `e_1` is), so only `a_i`
//! matters for the dynamics. Without a `first_axis` (or with exactly `[0, 0, 1]`) `Q_i` is
//! the identity and is never multiplied, so such files compute bit for bit as before.
//!
//! Architecture Invariant: joints validate a spec and know nothing of the resolved robot;
//! they import only `error` and `spec` (`robot.rs` builds each leg's joints from them).

use nalgebra::{Matrix3, Vector3};

use crate::error::{RobotError, check_finite};
use crate::spec::{BaseJointSpec, PlatformJointSpec};

/// Tolerance on `|‖v‖ − 1|` of a direction in a file. Directions are normalised after the
/// check, so a vector printed with four decimals (`[0.7071, 0.7071, 0]`, off by 1e-5) is
/// accepted; a typo such as `[1, 1, 0]` (off by 0.41) is not.
pub const UNIT_TOLERANCE: f64 = 1e-3;

/// Smallest angle, rad, between a neutral direction and its joint's first axis (either
/// sense): closer than this the neutral pose is the joint's lock itself.
pub const MIN_LOCK_DISTANCE: f64 = 1e-3;

/// A validated base universal joint.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseJoint {
    /// The first axis (unit, N frame).
    pub first_axis: Vector3<f64>,
    /// `Q_i` (joint frame → N, third column the first axis); `None` for `[0, 0, 1]`.
    pub(crate) mount: Option<Matrix3<f64>>,
    /// Neutral leg direction (unit, N frame).
    pub neutral: Option<Vector3<f64>>,
    /// `(α, β)` of the neutral direction in the joint frame.
    neutral_angles: (f64, f64),
    /// Bend limit, rad.
    pub max_bend: Option<f64>,
    /// Limits on `|Δα|`, `|Δβ|`, rad.
    pub max_angles: Option<[f64; 2]>,
}

impl Default for BaseJoint {
    fn default() -> Self {
        Self {
            first_axis: Vector3::z(),
            mount: None,
            neutral: None,
            neutral_angles: (0.0, 0.0),
            max_bend: None,
            max_angles: None,
        }
    }
}

/// A validated platform spherical joint.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlatformJoint {
    /// Neutral leg direction in B (unit).
    pub neutral: Option<Vector3<f64>>,
    /// Cone limit, rad.
    pub max_cone: Option<f64>,
}

/// Joint angles of one leg at a pose (`None` where the robot file gives no neutral
/// direction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAngles {
    /// Angle between the leg and the base joint's neutral direction, rad.
    pub bend: Option<f64>,
    /// `[Δα, Δβ]`: the base joint's angles about its first and second axes, from their
    /// values at the neutral direction, rad (`Δα` wrapped into (−π, π]).
    pub angles: Option<[f64; 2]>,
    /// Angle between `R_Bᵀ u_i` and the platform joint's neutral direction, rad.
    pub cone: Option<f64>,
}

/// Angle between two unit vectors, accurate at 0 and π: `atan2(|a × b|, a · b)`.
#[inline]
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// `(α, β)` of a unit direction `v` in a universal joint's own frame:
/// `v = [cα cβ, sα cβ, −sβ]`.
#[inline]
fn uj_angles(v: &Vector3<f64>) -> (f64, f64) {
    (v.y.atan2(v.x), (-v.z).atan2((v.x * v.x + v.y * v.y).sqrt()))
}

fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

fn unit(field: &str, v: &[f64; 3]) -> Result<Vector3<f64>, RobotError> {
    check_finite(field, v)?;
    let v = Vector3::from(*v);
    let n = v.norm();
    if !((n - 1.0).abs() <= UNIT_TOLERANCE) {
        return Err(RobotError::Joint {
            field: field.into(),
            problem: format!(
                "must be a unit vector (|norm - 1| <= {UNIT_TOLERANCE}), its norm is {n}"
            ),
        });
    }
    Ok(v / n)
}

fn angle_limit(field: &str, v: f64) -> Result<f64, RobotError> {
    if !(v > 0.0 && v < std::f64::consts::PI) {
        return Err(RobotError::Joint {
            field: field.into(),
            problem: format!("must be an angle in (0, pi) rad, got {v}"),
        });
    }
    Ok(v)
}

fn needs_neutral(field: &str) -> RobotError {
    RobotError::Joint {
        field: field.into(),
        problem: "a joint limit needs the joint's `neutral` direction".into(),
    }
}

impl BaseJoint {
    /// Validate `legs[i].base_joint` (`prefix` = `legs[i].base_joint`).
    pub(crate) fn new(prefix: &str, spec: &BaseJointSpec) -> Result<Self, RobotError> {
        let f = |s: &str| format!("{prefix}.{s}");
        let first_axis = match &spec.first_axis {
            Some(a) => unit(&f("first_axis"), a)?,
            None => Vector3::z(),
        };
        let neutral = match &spec.neutral {
            Some(n) => Some(unit(&f("neutral"), n)?),
            None => None,
        };
        let max_bend = spec
            .max_bend
            .map(|v| angle_limit(&f("max_bend"), v))
            .transpose()?;
        let max_angles = match spec.max_angles {
            Some([a, b]) => Some([
                angle_limit(&f("max_angles[0]"), a)?,
                angle_limit(&f("max_angles[1]"), b)?,
            ]),
            None => None,
        };
        if neutral.is_none() {
            if max_bend.is_some() {
                return Err(needs_neutral(&f("max_bend")));
            }
            if max_angles.is_some() {
                return Err(needs_neutral(&f("max_angles")));
            }
        }
        let mount = if first_axis == Vector3::z() {
            None
        } else {
            // e_1: the neutral direction's part perpendicular to the axis (so α = 0 at
            // neutral), else the N axis least aligned with the first axis.
            let seed = neutral.unwrap_or_else(|| {
                let k = first_axis.iamin();
                Vector3::ith(k, 1.0)
            });
            let mut e1 = seed - first_axis * first_axis.dot(&seed);
            if e1.norm() < MIN_LOCK_DISTANCE {
                let k = first_axis.iamin();
                let s = Vector3::ith(k, 1.0);
                e1 = s - first_axis * first_axis.dot(&s);
            }
            let e1 = e1.normalize();
            let e2 = first_axis.cross(&e1);
            Some(Matrix3::from_columns(&[e1, e2, first_axis]))
        };
        let mut neutral_angles = (0.0, 0.0);
        if let Some(n) = neutral {
            let from_lock = angle_between(&n, &first_axis).min(angle_between(&n, &-first_axis));
            if from_lock < MIN_LOCK_DISTANCE {
                return Err(RobotError::Joint {
                    field: f("neutral"),
                    problem: format!(
                        "lies along first_axis (angle {from_lock:e} rad): that is the joint's lock"
                    ),
                });
            }
            if let Some(b) = max_bend {
                if b >= from_lock {
                    return Err(RobotError::Joint {
                        field: f("max_bend"),
                        problem: format!(
                            "{b} rad reaches the joint's lock, which is {from_lock} rad from neutral"
                        ),
                    });
                }
            }
            let local = mount.map_or(n, |q| q.transpose() * n);
            neutral_angles = uj_angles(&local);
            if let Some([_, b]) = max_angles {
                let reach = neutral_angles.1.abs() + b;
                if reach >= std::f64::consts::FRAC_PI_2 {
                    return Err(RobotError::Joint {
                        field: f("max_angles[1]"),
                        problem: format!("|beta| may reach {reach} rad >= pi/2, the joint's lock"),
                    });
                }
            }
        }
        Ok(Self {
            first_axis,
            mount,
            neutral,
            neutral_angles,
            max_bend,
            max_angles,
        })
    }

    /// `Q_i`: joint frame → N (identity when the first axis is `[0, 0, 1]`).
    pub fn mount(&self) -> Matrix3<f64> {
        self.mount.unwrap_or_else(Matrix3::identity)
    }

    /// Whether any limit is set.
    pub fn is_limited(&self) -> bool {
        self.max_bend.is_some() || self.max_angles.is_some()
    }

    /// `(bend, [Δα, Δβ])` of unit leg direction `u` (N frame); `None` without a neutral.
    pub fn angles(&self, u: &Vector3<f64>) -> Option<(f64, [f64; 2])> {
        Some((self.bend(u)?, self.joint_angles(u)?))
    }

    /// Bend of unit leg direction `u`: its angle from the neutral direction.
    pub fn bend(&self, u: &Vector3<f64>) -> Option<f64> {
        self.neutral.map(|n| angle_between(u, &n))
    }

    /// `[Δα, Δβ]` of unit leg direction `u` (see [`JointAngles::angles`]).
    pub fn joint_angles(&self, u: &Vector3<f64>) -> Option<[f64; 2]> {
        self.neutral?;
        let local = self.mount.map_or(*u, |q| q.transpose() * u);
        let (a, b) = uj_angles(&local);
        Some([wrap(a - self.neutral_angles.0), b - self.neutral_angles.1])
    }
}

/// Slack, on a cosine or sine, of the joint screens ([`BaseJoint::screen`],
/// [`PlatformJoint::screen`]): a screen passes a direction only when its cosine (or sine)
/// clears the limit's by this much. It covers the round-off between the screen's dot
/// products and the exact angles' `atan2` of the same vectors, below 1e-12 (unit
/// vectors, and in-plane components of at least [`SCREEN_MIN_HORIZONTAL`]); an angle
/// within `1e-9` rad of the limit is always measured exactly.
pub const SCREEN_SLACK: f64 = 1e-9;

/// Below this in-plane length `√(v_x² + v_y²)` of the leg direction in the base joint's
/// frame, the first angle's screen never passes (`atan2(v_y, v_x)` is ill-conditioned
/// there: its round-off grows as 1/length).
pub const SCREEN_MIN_HORIZONTAL: f64 = 1e-3;

/// `cos(limit) + SCREEN_SLACK`, or `+∞` (never passes) when `limit` is outside (0, π)
/// (an angle limit there is no cone the cosine describes).
fn cos_screen(limit: f64) -> f64 {
    if limit > 0.0 && limit < std::f64::consts::PI {
        limit.cos() + SCREEN_SLACK
    } else {
        f64::INFINITY
    }
}

/// A cheap, conservative test that a base joint's limited angles are within given
/// angles (see [`BaseJoint::screen`]): dot products and a square root instead of `atan2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseJointScreen {
    /// Neutral direction (N frame); zero without one.
    neutral: Vector3<f64>,
    /// `cos(bend limit) + slack` (`+∞`: never passes).
    bend_cos: f64,
    /// `[cos α₀, sin α₀, cos(limit) + slack]` of the first angle.
    alpha: [f64; 3],
    /// `[sin(β₀ − limit) + slack, sin(β₀ + limit) − slack]` of the second angle (empty
    /// when `lo > hi`: never passes).
    beta: [f64; 2],
}

impl BaseJointScreen {
    /// `true` only if the bend of unit leg direction `u` (N frame) is certainly at most
    /// the screen's bend angle, so that [`BaseJoint::bend`] needs no evaluation; `false`
    /// means "measure it".
    #[inline]
    pub fn bend_within(&self, u: &Vector3<f64>) -> bool {
        u.dot(&self.neutral) >= self.bend_cos
    }

    /// `true` only if both `|Δα|` and `|Δβ|` of unit leg direction `u` (N frame) are
    /// certainly at most the screen's angles (see [`BaseJoint::joint_angles`]).
    #[inline]
    pub fn angles_within(&self, joint: &BaseJoint, u: &Vector3<f64>) -> bool {
        let v = joint.mount.map_or(*u, |q| q.transpose() * u);
        // β = atan2(−v_z, h) lies in [−π/2, π/2], where sin is increasing.
        if !(-v.z >= self.beta[0] && -v.z <= self.beta[1]) {
            return false;
        }
        // cos Δα = (v_x cos α₀ + v_y sin α₀) / h.
        let h = (v.x * v.x + v.y * v.y).sqrt();
        h >= SCREEN_MIN_HORIZONTAL && v.x * self.alpha[0] + v.y * self.alpha[1] >= self.alpha[2] * h
    }
}

impl BaseJoint {
    /// The screen of this joint for bend angle `bend` and angles `angles = [|Δα|, |Δβ|]`
    /// (typically the limits tightened by a margin): a test that never passes a
    /// direction whose exact [`BaseJoint::bend`] (or [`BaseJoint::joint_angles`]) exceeds
    /// them, and passes most that are clearly within (all but those within about
    /// [`SCREEN_SLACK`] of the angle). Angles outside (0, π) (or a `|β₀| + angle` that
    /// reaches π/2), and a joint without a neutral direction, give a screen that never
    /// passes.
    pub fn screen(&self, bend: f64, angles: [f64; 2]) -> BaseJointScreen {
        let never = BaseJointScreen {
            neutral: Vector3::zeros(),
            bend_cos: f64::INFINITY,
            alpha: [0.0, 0.0, f64::INFINITY],
            beta: [f64::INFINITY, f64::NEG_INFINITY],
        };
        let Some(neutral) = self.neutral else {
            return never;
        };
        let (a0, b0) = self.neutral_angles;
        let [ta, tb] = angles;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let beta = if tb > 0.0 && b0.abs() + tb < half_pi {
            [
                (b0 - tb).sin() + SCREEN_SLACK,
                (b0 + tb).sin() - SCREEN_SLACK,
            ]
        } else {
            never.beta
        };
        BaseJointScreen {
            neutral,
            bend_cos: cos_screen(bend),
            alpha: [a0.cos(), a0.sin(), cos_screen(ta)],
            beta,
        }
    }
}

/// A cheap, conservative test of a platform joint's cone angle (see
/// [`PlatformJoint::screen`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeScreen {
    neutral: Vector3<f64>,
    cos: f64,
}

impl ConeScreen {
    /// `true` only if the cone angle of `u_in_b` (`R_Bᵀ u`, unit) is certainly at most
    /// the screen's angle, so that [`PlatformJoint::cone`] needs no evaluation.
    #[inline]
    pub fn within(&self, u_in_b: &Vector3<f64>) -> bool {
        u_in_b.dot(&self.neutral) >= self.cos
    }
}

impl PlatformJoint {
    /// The screen of this joint for cone angle `cone` (typically the limit tightened by a
    /// margin): never passes a direction whose exact cone angle exceeds it; never passes
    /// at all for an angle outside (0, π) or without a neutral direction.
    pub fn screen(&self, cone: f64) -> ConeScreen {
        match self.neutral {
            Some(neutral) => ConeScreen {
                neutral,
                cos: cos_screen(cone),
            },
            None => ConeScreen {
                neutral: Vector3::zeros(),
                cos: f64::INFINITY,
            },
        }
    }
}

impl PlatformJoint {
    /// Validate `legs[i].platform_joint`.
    pub(crate) fn new(prefix: &str, spec: &PlatformJointSpec) -> Result<Self, RobotError> {
        let neutral = match &spec.neutral {
            Some(n) => Some(unit(&format!("{prefix}.neutral"), n)?),
            None => None,
        };
        let max_cone = spec
            .max_cone
            .map(|v| angle_limit(&format!("{prefix}.max_cone"), v))
            .transpose()?;
        if max_cone.is_some() && neutral.is_none() {
            return Err(needs_neutral(&format!("{prefix}.max_cone")));
        }
        Ok(Self { neutral, max_cone })
    }

    /// Cone angle of the leg direction seen in B (`R_Bᵀ u`, unit); `None` without a neutral.
    pub fn cone(&self, u_in_b: &Vector3<f64>) -> Option<f64> {
        self.neutral.map(|n| angle_between(u_in_b, &n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_stays_in_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert_eq!(wrap(0.25), 0.25);
    }
}
