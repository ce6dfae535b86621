//! The Python exception classes: [`StewartError`] (a `ValueError`) and its subclasses, one
//! per kind of failure.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;

create_exception!(
    stewart,
    StewartError,
    PyValueError,
    "Base class of the stewart package's errors (a ValueError)."
);
create_exception!(
    stewart,
    TaskError,
    StewartError,
    "A task (file or dict) is invalid; the message names the field."
);
create_exception!(
    stewart,
    RobotError,
    StewartError,
    "A robot description (file or dict) is invalid; the message names the field."
);
create_exception!(
    stewart,
    DynamicsError,
    StewartError,
    "Kinematics or dynamics failed at a state (singular Jacobian, gimbal lock, ...); the message names the row."
);
create_exception!(
    stewart,
    RetimeError,
    StewartError,
    "A plan cannot be re-timed: a bad option (`grid`, `rate`, `smooth`), a summary field that does not match the task, or no timing within the limits exists; the message names the field or the leg limit."
);
create_exception!(
    stewart,
    ForwardKinematicsError,
    DynamicsError,
    "Forward kinematics failed: bad lengths or seed (the message names them), no convergence (lengths unreachable near the seed), or a solution off the seed's branch; the message names the row."
);
