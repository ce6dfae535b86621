//! `stewart.retime`: time a plan's path time-optimally, as `stewart retime` does, without
//! writing files.

use std::path::Path;

use planner::PlanDirError;
use planner::retime::{PlanSummary, RetimeError as PlanRetimeError, RetimeSummary};
use planner::trajectory::output_header;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError, PyUserWarning};
use pyo3::prelude::*;

use crate::errors::{DynamicsError, RetimeError};
use crate::json::{as_path, load_problem, to_python, to_value};
use crate::plan::{PlanResult, SIGNAL_POLL, TrajectoryArrays};

/// A re-timed plan. `trajectory` has the columns of `trajectory.csv` (`columns`); the
/// named arrays are copies of its column blocks.
#[pyclass(name = "RetimeResult", module = "stewart", frozen)]
pub(crate) struct RetimeResult {
    /// `(M, 44)` array, the rows of `stewart retime`'s `trajectory.csv` (M rows at the
    /// output rate, the last one at `t_f`).
    #[pyo3(get)]
    trajectory: Py<PyAny>,
    /// Column names of `trajectory` (`t, px, ..., f6, detj`).
    #[pyo3(get)]
    columns: Vec<String>,
    /// `summary.json` of `stewart retime` as a dict (with `timing`).
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// Whether the dense check found the re-timed trajectory within every limit.
    #[pyo3(get)]
    feasible: bool,
    /// Time `t`, s, `(M,)`.
    #[pyo3(get)]
    t: Py<PyAny>,
    /// Pose `x = [px, py, pz, ψ, θ, φ]`, m and rad, `(M, 6)`.
    #[pyo3(get)]
    x: Py<PyAny>,
    /// `ẋ`, `(M, 6)`.
    #[pyo3(get)]
    xd: Py<PyAny>,
    /// `ẍ`, `(M, 6)`.
    #[pyo3(get)]
    xdd: Py<PyAny>,
    /// Leg lengths, m, `(M, 6)`.
    #[pyo3(get)]
    lengths: Py<PyAny>,
    /// Leg rates, m/s, `(M, 6)`.
    #[pyo3(get)]
    rates: Py<PyAny>,
    /// Leg accelerations, m/s², `(M, 6)`.
    #[pyo3(get)]
    accelerations: Py<PyAny>,
    /// Actuator forces, N, `(M, 6)`.
    #[pyo3(get)]
    forces: Py<PyAny>,
    /// `det(Jacob)`, `(M,)`.
    #[pyo3(get)]
    detj: Py<PyAny>,
}

#[pymethods]
impl RetimeResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let s = self.summary.bind(py);
        let timing = s.get_item("timing")?;
        Ok(format!(
            "RetimeResult(feasible={}, t_f={}, t_f_before={})",
            if self.feasible { "True" } else { "False" },
            s.get_item("t_f")?.repr()?,
            timing.get_item("t_f_before")?.repr()?
        ))
    }
}

/// `DIR/summary.json` as a JSON value, read by [`planner::read_plan_dir`] as every reader of
/// a plan directory does: `trajectory.csv` must be the file the summary records. A summary
/// without the record (an older plan) gives a `UserWarning`.
fn read_summary(py: Python<'_>, dir: &Path) -> PyResult<serde_json::Value> {
    let plan = planner::read_plan_dir(dir).map_err(|e| {
        let msg = format!("plan directory {}: {e}", dir.display());
        match e {
            PlanDirError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                PyFileNotFoundError::new_err(msg)
            }
            PlanDirError::Io { .. } => PyOSError::new_err(msg),
            _ => RetimeError::new_err(msg),
        }
    })?;
    for w in &plan.warnings {
        let text = std::ffi::CString::new(w.as_str()).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 1)?;
    }
    Ok(plan.summary)
}

/// The plan's summary and its directory (`None` for a `PlanResult`).
fn plan_summary(plan: &Bound<'_, PyAny>) -> PyResult<(serde_json::Value, Option<String>)> {
    if let Ok(p) = plan.cast::<PlanResult>() {
        // The summary the plan would have written: read as `stewart retime` reads the file.
        Ok((to_value(p.get().summary.bind(plan.py()))?, None))
    } else if let Some(dir) = as_path(plan)? {
        Ok((
            read_summary(plan.py(), &dir)?,
            Some(dir.display().to_string()),
        ))
    } else {
        Err(PyTypeError::new_err(format!(
            "plan must be a PlanResult or a plan directory (str or os.PathLike), got {}",
            plan.get_type().name()?
        )))
    }
}

/// Re-time a plan's path time-optimally, as `stewart retime` does, without writing files.
///
/// `plan`: a `PlanResult` of `stewart.plan`, or a plan directory (its `summary.json` is
/// read, as by `stewart retime PLAN_DIR`, its `trajectory.csv` checked against the summary's
/// record of it). `task`: the plan's task, a path or a dict as in
/// `plan()`. `grid`: intervals of the path parameter (>= 2); `rate`: output sampling rate,
/// Hz (default: the plan's written row spacing, `(output_samples - 1) / t_f`); `smooth`: the
/// smooth option's window in `s`, `0 < smooth <= 0.5` (default: the bang-bang optimum);
/// `jerk`: the jerk-limited timing's leg jerk limit, m/s³ (`--jerk`; not with `smooth`).
/// The GIL is released while solving, and Ctrl-C (`KeyboardInterrupt`) answers at once (the
/// solve finishes on its own thread, its result dropped). Raises `RetimeError` naming the option or the summary
/// field, `TaskError` / `RobotError` for the task, `DynamicsError` for a singular path.
/// The re-timing on a thread of its own while the caller's thread, without the GIL, looks
/// for signals every [`crate::plan::SIGNAL_POLL`]: Ctrl-C raises `KeyboardInterrupt` at
/// once (Python runs its handlers only on the main thread and with the GIL). The solve
/// cannot be stopped half-way (a jerk-limited one is a few conic programmes), so an
/// interrupted one finishes on its thread and its result is dropped. A panic in it
/// reaches Python as before.
fn retime_interruptibly(
    py: Python<'_>,
    problem: &planner::Problem,
    decision: &[f64],
    options: &planner::retime::RetimeOptions,
) -> PyResult<Result<planner::retime::Retimed, PlanRetimeError>> {
    use std::sync::mpsc::{RecvTimeoutError, channel};
    let (problem, decision, options) = (problem.clone(), decision.to_vec(), *options);
    let (tx, rx) = channel();
    let worker = std::thread::spawn(move || {
        // The receiver is gone only after an interrupt: nobody wants the result then.
        let _ = tx.send(planner::retime::retime(&problem, &decision, &options));
    });
    py.detach(move || {
        loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(r) => return Ok(r),
                Err(RecvTimeoutError::Timeout) => {
                    Python::attach(|py| py.check_signals())?;
                }
                Err(RecvTimeoutError::Disconnected) => {
                    // The worker ended without sending: it panicked.
                    let payload = worker
                        .join()
                        .expect_err("a worker that never sent panicked");
                    std::panic::resume_unwind(payload)
                }
            }
        }
    })
}

#[pyfunction]
#[pyo3(signature = (plan, task, *, grid = 1000, rate = None, smooth = None, jerk = None))]
pub(crate) fn retime(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    task: &Bound<'_, PyAny>,
    grid: i64,
    rate: Option<f64>,
    smooth: Option<f64>,
    jerk: Option<f64>,
) -> PyResult<RetimeResult> {
    let (summary, source) = plan_summary(plan)?;
    let problem = load_problem(task, None)?;
    let plan = PlanSummary::from_json(&problem, &summary)
        .map_err(|e| RetimeError::new_err(e.to_string()))?;
    // Negative values would not fit a usize: name the option rather than the conversion.
    let grid = usize::try_from(grid).map_err(|_| {
        RetimeError::new_err(format!("`grid`: needs at least 2 intervals, got {grid}"))
    })?;
    let mut options = plan.options(grid, rate, smooth);
    options.jerk = jerk;
    let retimed =
        retime_interruptibly(py, &problem, &plan.decision, &options)?.map_err(|e| match e {
            PlanRetimeError::Invalid { field, problem } => {
                RetimeError::new_err(format!("`{field}`: {problem}"))
            }
            e @ PlanRetimeError::Singular { .. } => DynamicsError::new_err(e.to_string()),
            e => RetimeError::new_err(e.to_string()),
        })?;
    let summary = RetimeSummary::new(source, &plan, &options, &retimed);
    let a = TrajectoryArrays::new(py, &retimed.rows);
    Ok(RetimeResult {
        t: a.t,
        x: a.x,
        xd: a.xd,
        xdd: a.xdd,
        lengths: a.lengths,
        rates: a.rates,
        accelerations: a.accelerations,
        forces: a.forces,
        detj: a.detj,
        trajectory: a.trajectory,
        columns: output_header(),
        summary: to_python(py, &summary)?.unbind(),
        feasible: summary.feasible,
    })
}
