//! Look at a plan and run it in a simulator.
//!
//! - [`html()`]: one self-contained HTML page (three.js inlined, the plan embedded as JSON)
//!   that animates base, platform and the six two-segment legs along a planned
//!   trajectory, with play/pause, a time slider, a speed choice, each leg coloured by
//!   `|f_i| / f_max`, and force and length plots whose cursor follows the slider.
//! - [`mjcf()`]: the robot as a MuJoCo model (MJCF XML): the platform a free body, each leg
//!   a universal joint (two hinges) at the base, a lower and an upper segment with the
//!   robot file's masses, centres of gravity and inertias, a prismatic joint driven by a
//!   force actuator, and the loop closed at the platform joint by a `connect` equality
//!   constraint.
//! - [`PlanFrames`]: the columns of a plan's `trajectory.csv` that both need.
//!
//! This crate builds strings; it reads and writes no files (the `stewart` binary does).
//! The leg frame is the dynamics crate's: x along the leg (base joint → platform joint),
//! y the universal joint's second axis `first_axis × x` (normalised), z = x × y.

mod frames;
mod html;
mod mjcf;

pub use frames::{PlanFrames, VizError};
pub use html::{DEFAULT_MAX_FRAMES, ViewOptions, html};
pub use mjcf::{BaseJoint, MjcfOptions, base_joints, leg_frame, mjcf};
