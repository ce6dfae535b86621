//! Python objects ↔ JSON values (through Python's `json` module, so a dict means exactly
//! what the same JSON file means), and the task and robot loaders.
//!
//! Values are deserialised with `serde_path_to_error`, so a wrong type anywhere names its
//! field (`limits.f_max`, `legs[2].upper.mass`), also where the file loader's message only
//! gives a line and column.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde::de::DeserializeOwned;

use crate::errors::{RobotError, TaskError};

/// `json.dumps(obj)` parsed into a value; numpy arrays and scalars are turned into lists and
/// numbers with their `tolist()`.
pub(crate) fn to_value(obj: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    let py = obj.py();
    let json = py.import("json")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("default", wrap_pyfunction!(json_default, py)?)?;
    kwargs.set_item("allow_nan", false)?;
    let text: String = json
        .call_method("dumps", (obj,), Some(&kwargs))?
        .extract()?;
    serde_json::from_str(&text)
        .map_err(|e| PyTypeError::new_err(format!("not representable as JSON: {e}")))
}

/// `json.dumps`'s fallback: anything with `tolist()` (numpy arrays and scalars).
#[pyfunction]
fn json_default<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if obj.hasattr("tolist")? {
        obj.call_method0("tolist")
    } else {
        Err(PyTypeError::new_err(format!(
            "object of type {} is not JSON serialisable",
            obj.get_type().name()?
        )))
    }
}

/// A serde-serialisable value as a Python object (dicts, lists, floats, ...).
pub(crate) fn to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyTypeError::new_err(format!("cannot serialise: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Deserialise with the failing field's path in the message: `what field `path`: problem`.
fn from_value<T: DeserializeOwned>(
    what: &str,
    prefix: &str,
    v: serde_json::Value,
) -> Result<T, String> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let field = match (prefix, path.as_str()) {
            ("", ".") => return format!("{what}: {inner}"),
            (p, ".") => p.to_string(),
            ("", q) => q.to_string(),
            (p, q) => format!("{p}.{q}"),
        };
        format!("{what} field `{field}`: {inner}")
    })
}

/// An `OSError` (or `FileNotFoundError`) for a file that could not be read.
fn io_error(what: &str, path: &Path, e: &std::io::Error) -> PyErr {
    let msg = format!("cannot read {what} {}: {e}", path.display());
    if e.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(msg)
    } else {
        PyOSError::new_err(msg)
    }
}

/// Read a JSON file into a value.
fn read_json(what: &str, path: &Path) -> PyResult<serde_json::Value> {
    let text = std::fs::read_to_string(path).map_err(|e| io_error(what, path, &e))?;
    serde_json::from_str(&text).map_err(|e| match what {
        "robot file" => RobotError::new_err(format!("robot JSON ({}): {e}", path.display())),
        _ => TaskError::new_err(format!("task JSON ({}): {e}", path.display())),
    })
}

/// A validated robot from a JSON value; `prefix` goes before field names (`robot` for a
/// robot given inside a task).
pub(crate) fn robot_from_value(prefix: &str, v: serde_json::Value) -> PyResult<dynamics::Robot> {
    // Inside a task the field is the task's (`robot.legs[2]...`).
    let what = if prefix.is_empty() { "robot" } else { "task" };
    let spec: dynamics::RobotSpec = from_value(what, prefix, v).map_err(RobotError::new_err)?;
    dynamics::Robot::new(spec).map_err(|e| RobotError::new_err(field_message(what, prefix, &e)))
}

/// A robot validation error (`legs[2].upper.mass: must be positive, got -1`) in the form of
/// the deserialisation errors: ``robot field `legs[2].upper.mass`: must be positive, got -1``.
fn field_message(what: &str, prefix: &str, e: &dynamics::RobotError) -> String {
    let text = e.to_string();
    match text.split_once(": ") {
        // Every validation message starts with the field path (no spaces in it).
        Some((field, problem)) if !field.contains(' ') => {
            let field = if prefix.is_empty() {
                field.to_string()
            } else {
                format!("{prefix}.{field}")
            };
            format!("{what} field `{field}`: {problem}")
        }
        _ => format!("{what}: {text}"),
    }
}

/// A validated robot from a file: what `Robot::from_file` reads, with field paths in the
/// errors.
pub(crate) fn robot_from_file(path: &Path) -> PyResult<dynamics::Robot> {
    robot_from_value("", read_json("robot file", path)?).map_err(|e| {
        Python::attach(|py| RobotError::new_err(format!("{} ({})", e.value(py), path.display())))
    })
}

/// A path argument: `str` or `os.PathLike`.
pub(crate) fn as_path(obj: &Bound<'_, PyAny>) -> PyResult<Option<PathBuf>> {
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
        Ok(Some(obj.extract()?))
    } else {
        Ok(None)
    }
}

/// The problem of a task given as a path (its `robot` relative to the file, as for the
/// CLI) or as a dict (its `robot` a path relative to the current directory, or a robot
/// dict), with an optional seed override.
pub(crate) fn load_problem(
    task: &Bound<'_, PyAny>,
    seed: Option<u64>,
) -> PyResult<planner::Problem> {
    let (value, base) = if let Some(path) = as_path(task)? {
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        (read_json("task file", &path)?, base)
    } else if task.is_instance_of::<PyDict>() {
        (to_value(task)?, PathBuf::new())
    } else {
        return Err(PyTypeError::new_err(format!(
            "task must be a path (str or os.PathLike) or a dict, got {}",
            task.get_type().name()?
        )));
    };
    let serde_json::Value::Object(mut map) = value else {
        return Err(TaskError::new_err("task: must be a JSON object"));
    };
    let robot = match map.remove("robot") {
        None => return Err(TaskError::new_err("task: missing field `robot`")),
        Some(serde_json::Value::String(s)) => {
            let path = base.join(&s);
            let robot = robot_from_file(&path).map_err(|e| {
                Python::attach(|py| {
                    if e.is_instance_of::<RobotError>(py) {
                        RobotError::new_err(format!("task field `robot`: {}", e.value(py)))
                    } else {
                        e
                    }
                })
            })?;
            map.insert("robot".into(), serde_json::Value::String(s));
            robot
        }
        Some(v @ serde_json::Value::Object(_)) => {
            map.insert("robot".into(), "<robot dict>".into());
            robot_from_value("robot", v)?
        }
        Some(_) => {
            return Err(TaskError::new_err(
                "task field `robot`: must be a path (string) or a robot object",
            ));
        }
    };
    let mut task: planner::Task =
        from_value("task", "", serde_json::Value::Object(map)).map_err(TaskError::new_err)?;
    if let Some(s) = seed {
        task.seed = s;
    }
    planner::Problem::new(task, robot).map_err(|e| TaskError::new_err(e.to_string()))
}
