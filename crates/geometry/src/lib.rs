//! Frames and rotations for the Stewart–Gough planner.
//!
//! This crate owns the chapter's pure geometry:
//! - the ZYX Euler rotation `R = Rz(ψ) Ry(θ) Rx(φ)` (Eq. 34),
//! - the map `C_L` from Euler-angle rates to body-frame angular velocity,
//!   `ω_L = C_L [ψ̇ θ̇ φ̇]ᵀ` (Eq. 35), its time derivative and its inverse,
//! - skew-symmetric matrices `ω̃` with `ω̃ v = ω × v` (Eq. 4) and their inverse `vee`,
//! - the pose type `x = [p; ψ θ φ]` used as task-space coordinates,
//! - the universal-joint leg frame `R_i = Rz(α) Ry(β)` whose x axis is the leg axis.
//!
//! It does no IO and knows nothing about masses or robots. All angles are in radians.
//!
//! ```
//! use geometry::{rotation_zyx, c_l, skew, nalgebra::Vector3};
//! let r = rotation_zyx(0.3, -0.2, 0.1);
//! assert!((r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-12);
//! // C_L maps Euler rates to the body angular velocity.
//! let w = c_l(-0.2, 0.1) * Vector3::new(0.0, 0.0, 1.0);
//! assert_eq!(w, Vector3::new(1.0, 0.0, 0.0)); // a pure φ̇ is a roll about body x
//! assert_eq!(skew(&Vector3::x()) * Vector3::y(), Vector3::z());
//! ```

mod frames;
mod pose;

pub use frames::{
    EULER_SINGULARITY_TOL, GeometryError, c_l, c_l_dot, c_l_inverse, rotation_zyx, skew,
    universal_joint_frame, universal_joint_frame_matrix, vee,
};
pub use nalgebra;
pub use pose::Pose;
