//! Layer 3, the dense check: time scaling of a trajectory (`time_scaling`), the dense
//! post-check of every limit (`dense`), and the instants of its worst violations
//! (`instants`).

pub(crate) mod dense;
pub(crate) mod instants;
pub(crate) mod time_scaling;
