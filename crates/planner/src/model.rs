//! Layer 2, the model: the robot's machine and drive limits, the search box, and the
//! planning problem with its objective (`problem` and its children: the uniform clock,
//! the shortest time from a shape, the constraint points, the time-optimal timing of a
//! candidate, the `dominate_uniform` price).

pub(crate) mod actuation;
pub(crate) mod machine;
pub(crate) mod problem;
pub(crate) mod relaxation;
pub(crate) mod rms_cap;
pub(crate) mod thermal;
pub(crate) mod workspace;
