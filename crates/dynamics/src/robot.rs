//! The validated robot: [`Robot`] with its [`Leg`]s and [`Segment`]s (parallel-axis
//! inertias and the stroke-independent leg constants of the hot path), built from a
//! [`RobotSpec`] by the structural checks here (finite, positive, symmetric positive
//! definite, six distinct points), then the joints (`joints.rs`), the physical bounds
//! (`validate.rs`) and the actuators (`actuation.rs`); read from JSON text or a file.
//!
//! Architecture Invariant: robot.rs knows nothing of kinematics or dynamics; those are
//! `impl Robot` blocks in the modules above it (`kinematics`, `bodies`, `interference`,
//! `model`, `path_point`).

use std::path::Path;

use geometry::skew;
use nalgebra::{Matrix3, Vector3};

use crate::actuation::resolve;
use crate::error::{RobotError, check_finite};
use crate::joints::{BaseJoint, PlatformJoint};
use crate::json::parse_json_with_path;
use crate::spec::{InertiaSpec, LegSpin, RobotSpec};
use crate::validate::check_physical;

/// A rigid segment of a leg, validated, with derived inertias.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Mass, kg.
    pub mass: f64,
    /// Centre-of-gravity offset `d` in the leg frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the centre of gravity `ᶜI`, leg frame.
    pub inertia_com: Matrix3<f64>,
    /// Inertia about the segment's origin by the parallel-axis theorem,
    /// `I = ᶜI + m d̃ᵀ d̃`.
    pub inertia_origin: Matrix3<f64>,
}

impl Segment {
    fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let d = skew(&com);
        Self {
            mass,
            com,
            inertia_com,
            inertia_origin: inertia_com + mass * d.transpose() * d,
        }
    }
}

/// A validated leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Lower segment (origin at the base joint `A_i1`).
    pub lower: Segment,
    /// Upper segment (origin at `A_i2`, a distance `l_i1` along the leg).
    pub upper: Segment,
    /// Constant upper-segment length `l_i2`, m.
    pub upper_length: f64,
    /// Stroke-independent parts of the leg's inertia (precomputed for the hot path).
    pub(crate) constants: LegConstants,
    /// The base universal joint's mounting and limits.
    pub base_joint: BaseJoint,
    /// The platform spherical joint's neutral direction and limit.
    pub platform_joint: PlatformJoint,
    /// Capsule radius of the lower segment, m.
    pub lower_radius: Option<f64>,
    /// Capsule length of the lower segment, m (`None`: up to `A_i2`).
    pub lower_length: Option<f64>,
    /// Capsule radius of the upper segment, m.
    pub upper_radius: Option<f64>,
}

/// Parts of a leg's inertia that do not depend on the stroke `l_i1` (leg frame):
/// `I_i(l_i1) = base − m_i2 l_i1² s̃² − m_i2 l_i1 (s̃ d̃_i2 + d̃_i2 s̃)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegConstants {
    /// `I_i1 + I_i2` about the joints.
    pub(crate) base: Matrix3<f64>,
    /// `m_i2 s̃²`.
    pub(crate) m2_s2: Matrix3<f64>,
    /// `m_i2 (s̃ d̃_i2 + d̃_i2 s̃)`.
    pub(crate) m2_sym: Matrix3<f64>,
    /// `m_i2 d_i2 × s`.
    pub(crate) h: Vector3<f64>,
    /// `m_i1 d_i1 + m_i2 d_i2`.
    pub(crate) c0: Vector3<f64>,
}

impl LegConstants {
    fn new(lower: &Segment, upper: &Segment) -> Self {
        let s = Vector3::x();
        let st = skew(&s);
        let d2t = skew(&upper.com);
        let m2 = upper.mass;
        Self {
            base: lower.inertia_origin + upper.inertia_origin,
            m2_s2: m2 * st * st,
            m2_sym: m2 * (st * d2t + d2t * st),
            h: m2 * upper.com.cross(&s),
            c0: lower.mass * lower.com + m2 * upper.com,
        }
    }
}

/// A validated 6-UPS robot model. Build it with [`Robot::new`], [`Robot::from_json_str`]
/// or [`Robot::from_file`].
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub(crate) spec: RobotSpec,
    pub(crate) base: [Vector3<f64>; 6],
    pub(crate) platform_points: [Vector3<f64>; 6],
    pub(crate) platform_mass: f64,
    pub(crate) platform_inertia: Matrix3<f64>,
    pub(crate) legs: [Leg; 6],
    pub(crate) gravity: Vector3<f64>,
    pub(crate) actuators: Option<Box<[actuator::Actuator; 6]>>,
}

fn check_positive(field: &str, v: f64) -> Result<(), RobotError> {
    check_finite(field, &[v])?;
    if v <= 0.0 {
        return Err(RobotError::NotPositive {
            field: field.to_string(),
            value: v,
        });
    }
    Ok(())
}

fn check_inertia(field: &str, spec: &InertiaSpec) -> Result<Matrix3<f64>, RobotError> {
    let m = spec.matrix();
    check_finite(field, m.as_slice())?;
    let scale = m.abs().max();
    // Relative asymmetry above 1e-9 is a typo, not round-off of a printed value.
    if (m - m.transpose()).abs().max() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
        return Err(RobotError::Inertia {
            field: field.to_string(),
            reason: "not symmetric".into(),
        });
    }
    let min_eig = m.symmetric_eigenvalues().min();
    if !(min_eig > 0.0) {
        return Err(RobotError::Inertia {
            field: field.to_string(),
            reason: format!("smallest eigenvalue {min_eig:e} is not positive"),
        });
    }
    Ok(m)
}

fn points(field: &str, pts: &[[f64; 3]]) -> Result<[Vector3<f64>; 6], RobotError> {
    if pts.len() != 6 {
        return Err(RobotError::WrongCount {
            field: field.into(),
            expected: 6,
            got: pts.len(),
        });
    }
    let mut out = [Vector3::zeros(); 6];
    for (i, p) in pts.iter().enumerate() {
        check_finite(&format!("{field}[{i}]"), p)?;
        out[i] = Vector3::from(*p);
    }
    for i in 0..6 {
        for j in i + 1..6 {
            let distance = (out[i] - out[j]).norm();
            // Joint centres closer than 1 µm are the same joint for any real machine.
            if distance < 1e-6 {
                return Err(RobotError::DuplicatePoint {
                    field: field.into(),
                    first: i + 1,
                    second: j + 1,
                    distance,
                });
            }
        }
    }
    Ok(out)
}

impl Robot {
    /// Validate a robot description: finite numbers, positive masses and lengths,
    /// symmetric positive definite inertias, six distinct base and platform points.
    ///
    /// # Errors
    /// A [`RobotError`] naming the field and the problem.
    pub fn new(spec: RobotSpec) -> Result<Self, RobotError> {
        let base = points("base_points", &spec.base_points)?;
        let platform_points = points("platform_points", &spec.platform_points)?;
        check_positive("platform.mass", spec.platform.mass)?;
        let platform_inertia = check_inertia("platform.inertia", &spec.platform.inertia)?;
        if spec.legs.len() != 6 {
            return Err(RobotError::WrongCount {
                field: "legs".into(),
                expected: 6,
                got: spec.legs.len(),
            });
        }
        let mut legs = Vec::with_capacity(6);
        for (i, leg) in spec.legs.iter().enumerate() {
            let f = |s: &str| format!("legs[{i}].{s}");
            check_positive(&f("lower.mass"), leg.lower.mass)?;
            check_finite(&f("lower.com"), &leg.lower.com)?;
            let il = check_inertia(&f("lower.inertia"), &leg.lower.inertia)?;
            check_positive(&f("upper.mass"), leg.upper.mass)?;
            check_finite(&f("upper.com"), &leg.upper.com)?;
            let iu = check_inertia(&f("upper.inertia"), &leg.upper.inertia)?;
            check_positive(&f("upper.length"), leg.upper.length)?;
            let lower = Segment::new(leg.lower.mass, Vector3::from(leg.lower.com), il);
            let upper = Segment::new(leg.upper.mass, Vector3::from(leg.upper.com), iu);
            let opt_positive = |name: &str, v: Option<f64>| -> Result<Option<f64>, RobotError> {
                if let Some(v) = v {
                    check_positive(&f(name), v)?;
                }
                Ok(v)
            };
            let lower_radius = opt_positive("lower.radius", leg.lower.radius)?;
            let lower_length = opt_positive("lower.length", leg.lower.length)?;
            let upper_radius = opt_positive("upper.radius", leg.upper.radius)?;
            let base_joint = BaseJoint::new(
                &f("base_joint"),
                &leg.base_joint.clone().unwrap_or_default(),
            )?;
            let platform_joint = PlatformJoint::new(
                &f("platform_joint"),
                &leg.platform_joint.clone().unwrap_or_default(),
            )?;
            legs.push(Leg {
                constants: LegConstants::new(&lower, &upper),
                lower,
                upper,
                upper_length: leg.upper.length,
                base_joint,
                platform_joint,
                lower_radius,
                lower_length,
                upper_radius,
            });
        }
        check_finite("gravity", &spec.gravity)?;
        check_physical(&spec)?;
        let actuators = resolve(&spec)?;
        let legs: [Leg; 6] = legs.try_into().expect("six legs checked above");
        Ok(Self {
            base,
            platform_points,
            platform_mass: spec.platform.mass,
            platform_inertia,
            legs,
            gravity: Vector3::from(spec.gravity),
            actuators,
            spec,
        })
    }

    /// Parse and validate a robot from JSON text.
    ///
    /// # Errors
    /// [`RobotError::Parse`] for malformed JSON or unknown/missing keys, else as [`Robot::new`].
    pub fn from_json_str(json: &str) -> Result<Self, RobotError> {
        let spec = parse_json_with_path(json).map_err(|(path, source)| match path {
            Some(path) => RobotError::ParseAt { path, source },
            None => RobotError::Parse(source),
        })?;
        Self::new(spec)
    }

    /// Read, parse and validate a robot file.
    ///
    /// # Errors
    /// [`RobotError::Io`] if the file cannot be read, else as [`Robot::from_json_str`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, RobotError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json_str(&text)
    }

    /// The description this robot was built from.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// Base joint centres `a_i`, N frame.
    pub fn base_points(&self) -> &[Vector3<f64>; 6] {
        &self.base
    }

    /// Platform joint centres `b_i`, B frame.
    pub fn platform_points(&self) -> &[Vector3<f64>; 6] {
        &self.platform_points
    }

    /// Platform mass, kg.
    pub fn platform_mass(&self) -> f64 {
        self.platform_mass
    }

    /// Platform inertia about its centre of gravity, B frame.
    pub fn platform_inertia(&self) -> &Matrix3<f64> {
        &self.platform_inertia
    }

    /// The legs.
    pub fn legs(&self) -> &[Leg; 6] {
        &self.legs
    }

    /// How leg spin is modelled.
    pub fn leg_spin(&self) -> LegSpin {
        self.spec.leg_spin
    }

    /// The same robot with another leg-spin model (for comparing with the chapter's
    /// Eq. 7 approximation).
    pub fn with_leg_spin(mut self, leg_spin: LegSpin) -> Self {
        self.spec.leg_spin = leg_spin;
        self
    }

    /// Gravity, N frame.
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }

    /// The validated actuator of every leg, or `None` for the ideal force source (a file
    /// without actuator data).
    pub fn actuators(&self) -> Option<&[actuator::Actuator; 6]> {
        self.actuators.as_deref()
    }

    /// Whether any base or platform joint has a limit.
    pub fn has_joint_limits(&self) -> bool {
        self.legs
            .iter()
            .any(|l| l.base_joint.is_limited() || l.platform_joint.max_cone.is_some())
    }
}

#[cfg(test)]
mod tests;
