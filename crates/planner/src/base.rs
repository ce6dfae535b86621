//! Layer 1, the leaves: types and rules every layer above shares and that know no
//! [`crate::model::problem::Problem`] — trajectory rows and their CSV, atomic writes, the
//! error types, the plan directory's integrity record and reader, Eq. 31's penalty rule
//! and evaluation, worst values, a path's grid point, the optimiser settings of a task.

pub(crate) mod atomic;
pub(crate) mod error;
pub(crate) mod extreme;
pub(crate) mod path_point;
pub(crate) mod penalty;
pub(crate) mod plan_dir;
pub(crate) mod search_settings;
pub mod trajectory;
