//! Python bindings of the stewart planner: the native module `stewart._stewart` behind the
//! `stewart` Python package (`crates/python/python/stewart`).
//!
//! Built by maturin (`pip install ./crates/python`); see `docs/python.md` for the Python
//! API. Everything is SI with angles in radians, as in the Rust crates; arrays go in and
//! out as numpy `float64` arrays.
//!
//! - `robot`: `Robot` (from a file or a dict), vectorised inverse dynamics (Eq. 13), the
//!   task-space matrices `M_p`, `D_p`, `G_p` (Eq. 12) and the forward kinematics.
//! - `plan`: `plan(task, *, seed, threads)`, the planner without the CLI, with the GIL
//!   released while it runs and a local rayon pool for `threads`; its `PlanResult`
//!   pickles, so the pure-Python `stewart.plan_many` can run plans on process pools and
//!   Dask workers.
//! - `retime`: `retime(plan, task, *, grid, rate, smooth)`, `stewart retime` without the
//!   CLI (a `PlanResult` or a plan directory in, a `RetimeResult` out), the GIL released
//!   while it solves.
//! - `json`: Python objects to JSON values and back, and the task/robot loaders that
//!   name the field of a bad value.
//!
//! Errors arrive in Python as `TaskError`, `RobotError`, `DynamicsError` (`ForwardKinematicsError`
//! among them) or `RetimeError`, all
//! subclasses of `StewartError` (a `ValueError`); unreadable files raise `OSError`.

use pyo3::prelude::*;

mod arrays;
mod errors;
mod json;
mod plan;
mod retime;
mod robot;

use errors::{
    DynamicsError, ForwardKinematicsError, RetimeError, RobotError, StewartError, TaskError,
};

/// The native module; the `stewart` package re-exports everything in it.
#[pymodule]
fn _stewart(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("StewartError", py.get_type::<StewartError>())?;
    m.add("TaskError", py.get_type::<TaskError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("DynamicsError", py.get_type::<DynamicsError>())?;
    m.add("RetimeError", py.get_type::<RetimeError>())?;
    m.add(
        "ForwardKinematicsError",
        py.get_type::<ForwardKinematicsError>(),
    )?;
    m.add("TRAJECTORY_COLUMNS", planner::trajectory::output_header())?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot::InverseDynamicsResult>()?;
    m.add_class::<robot::ForwardKinematicsResult>()?;
    m.add_class::<plan::PlanResult>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_class::<retime::RetimeResult>()?;
    m.add_function(wrap_pyfunction!(retime::retime, m)?)?;
    Ok(())
}
