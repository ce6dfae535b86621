//! Task-space dynamics of a general 6-UPS (Stewart–Gough) parallel manipulator.
//!
//! Implements the chapter's Boltzmann–Hamel–d'Alembert model:
//! - the robot model (general geometry and inertia, [`Robot`], loaded from JSON),
//! - kinematics: leg vectors from the loop closure (Eq. 2), leg rates (Eq. 8), leg
//!   angular velocities under the no-spin assumption (Eqs. 7, 9), `Jacob` (Eq. 11),
//!   leg accelerations,
//! - forward kinematics: the pose of six leg lengths, Newton on the closure equations
//!   (Eq. 2) on the branch of a seed pose ([`Robot::forward_kinematics`]),
//! - the task-space matrices `M_p`, `D_p`, `G_p` of the Appendix (Eq. A1) with
//!   `M_p ẍ + D_p ẋ + G_p = f_p = C_1ᵀ Jacobᵀ f` (Eq. 12),
//! - inverse dynamics (Eq. 13) on an allocation-free hot path, and forward dynamics
//!   `ẍ = M_p⁻¹ (f_p − D_p ẋ − G_p)` with a fixed-step RK4 integrator.
//!
//! Conventions: SI units, radians; task coordinates `x = [p; ψ θ φ]`; `f_i > 0` extends
//! leg i and the power delivered by the actuators is `fᵀ l̇`. Leg frames are
//! `R_i = Rz(α_i) Ry(β_i)` (universal joint whose first axis is the N-frame z axis), with
//! the x axis along the leg. See `docs/dynamics.md` for the derivation.
//!
//! ```
//! use dynamics::{Robot, nalgebra::Vector6};
//! let robot = Robot::from_json_str(include_str!("../../../data/robots/chapter-as-printed.json")).unwrap();
//! let x = Vector6::new(1.6, 0.2, 0.6, 0.0, 0.0, 0.0);
//! let id = robot.inverse_dynamics(&x, &Vector6::zeros(), &Vector6::zeros()).unwrap();
//! // At rest the legs carry the weight; the forces are finite.
//! assert!(id.forces.iter().all(|f| f.is_finite()));
//! ```
//!
//! # Module layers
//!
//! The modules form layers, bottom to top; a module imports only from its own layer or
//! the ones below (declared in `Cargo.toml` under `[package.metadata.layers]`, checked by
//! `cargo xtask layers`). Every module names the module that defines what it uses, never
//! the crate root; the root only re-exports.
//!
//! | layer | modules | what they hold |
//! |---|---|---|
//! | 1 | `error`, `json` | [`DynamicsError`], [`RobotError`] and the finite checks; the JSON readers that say where a file is wrong |
//! | 2 | `spec` | the robot file's serde types: [`RobotSpec`] and its parts, [`LegSpin`], the joint specs |
//! | 3 | `joints`, `validate`, `actuation`, `schema` | a spec's pieces validated: the joints and their screens, the physical bounds, one actuator per leg; the robot file's JSON Schema ([`robot_schema`]) |
//! | 4 | `robot` | the validated [`Robot`] built from a spec by the layers below |
//! | 5 | `kinematics` | [`Kinematics`] of a pose (leg vectors, frames, `Jacob`), joint angles, leg motion |
//! | 6 | `bodies`, `interference`, `forward_kinematics` | the 13 bodies at a pose; leg capsules and clearances; the pose of six leg lengths ([`ForwardKinematics`]) |
//! | 7 | `model` | `M_p`, `D_p`, `G_p`, inverse and forward dynamics |
//! | 8 | `path_point`, `simulate` | the three inverse dynamics of a path point; RK4 integration |

mod actuation;
mod bodies;
mod error;
mod forward_kinematics;
mod interference;
mod joints;
mod json;
mod kinematics;
mod model;
mod path_point;
mod robot;
mod schema;
mod simulate;
mod spec;
mod validate;

pub use actuation::full_spec as actuator_spec_of;
pub use actuator;
pub use bodies::{Body, BodyKind};
pub use error::{DynamicsError, ForwardKinematicsError, RobotError};
pub use forward_kinematics::{
    FK_MAX_ITERATIONS, FK_TOLERANCE, ForwardKinematics, ForwardKinematicsOptions,
};
pub use geometry::nalgebra;
pub use interference::{
    CLEARANCE_BOUND_SLACK, Capsule, ClearanceCache, LEG_PAIRS, segment_distance,
    segment_distance_squared,
};
pub use joints::{
    BaseJoint, BaseJointScreen, ConeScreen, JointAngles, MIN_LOCK_DISTANCE, PlatformJoint,
    SCREEN_MIN_HORIZONTAL, SCREEN_SLACK, UNIT_TOLERANCE, angle_between,
};
pub use json::parse_json_with_path;
pub use kinematics::{DEFAULT_SINGULARITY_RCOND, Kinematics, LegGeometry};
pub use model::{InverseDynamics, TaskSpaceDynamics};
pub use path_point::PathPointDynamics;
pub use robot::{Leg, Robot, Segment};
pub use schema::robot_schema;
pub use simulate::{State, rk4_step, simulate};
pub use spec::{
    BaseJointSpec, InertiaSpec, LegSpec, LegSpin, PlatformJointSpec, PlatformSpec, RobotSpec,
    SegmentSpec, UpperSegmentSpec,
};
pub use validate::{MAX_ABS_COORDINATE, MAX_GRAVITY, MAX_INERTIA, MAX_MASS, MIN_MASS};
