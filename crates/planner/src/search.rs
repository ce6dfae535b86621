//! Layer 5, the search: the global stage (swarms and restarts, `global`), the local
//! refinement (`refine`), the distinct optima it starts from (`basins`), and the
//! constraint-point rounds (`rounds`), and the runner every stage of a plan goes through (`stage`).

pub(crate) mod basins;
pub(crate) mod global;
pub(crate) mod refine;
pub(crate) mod rounds;
pub(crate) mod stage;
