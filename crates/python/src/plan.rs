//! `stewart.plan`: optimise a task and dense-check the plan, as `stewart plan` does, without
//! writing files.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use planner::trajectory::{EvaluatedRow, output_header};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::arrays::array;
use crate::errors::TaskError;
use crate::json::{load_problem, to_python};

/// A finished plan. `trajectory` has the columns of `trajectory.csv` (`columns`); the
/// named arrays are copies of its column blocks.
///
/// It pickles (for `multiprocessing`, `concurrent.futures` and Dask, which carry results
/// between processes): the state is `trajectory`, `summary`, `decision` and `history`, and
/// unpickling rebuilds the blocks from `trajectory`, so every array comes back bit for bit.
#[pyclass(name = "PlanResult", module = "stewart", frozen)]
pub(crate) struct PlanResult {
    /// `(M, 44)` array, the rows of `trajectory.csv` (M = `resolution.output_samples`).
    #[pyo3(get)]
    trajectory: Py<PyAny>,
    /// Column names of `trajectory` (`t, px, ..., f6, detj`).
    #[pyo3(get)]
    columns: Vec<String>,
    /// `summary.json` as a dict.
    #[pyo3(get)]
    pub(crate) summary: Py<PyAny>,
    /// Whether the dense post-check found the plan within every limit and singularity-free.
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
    /// Best decision vector (free control points, then `t_f` if free).
    #[pyo3(get)]
    decision: Vec<f64>,
    /// Best pseudo-cost per iteration (index 0 = initial swarm).
    #[pyo3(get)]
    history: Vec<f64>,
}

#[pymethods]
impl PlanResult {
    /// Rebuild a result from its state (what pickling stores): the `(M, 44)` float64
    /// `trajectory`, the `summary` dict (its `feasible` a bool), `decision` and `history`.
    /// The column blocks (`t`, `x`, ..., `detj`) are copied from `trajectory`.
    #[new]
    #[pyo3(signature = (trajectory, summary, decision, history))]
    fn from_state(
        py: Python<'_>,
        trajectory: PyReadonlyArray2<'_, f64>,
        summary: &Bound<'_, PyAny>,
        decision: Vec<f64>,
        history: Vec<f64>,
    ) -> PyResult<Self> {
        let width = output_header().len();
        let (m, n) = (trajectory.shape()[0], trajectory.shape()[1]);
        if n != width {
            return Err(PyValueError::new_err(format!(
                "trajectory: expected shape (M, {width}), got ({m}, {n})"
            )));
        }
        let summary = summary
            .cast::<PyDict>()
            .map_err(|_| PyTypeError::new_err("summary: must be a dict"))?;
        let feasible: bool = summary
            .get_item("feasible")?
            .ok_or_else(|| PyValueError::new_err("summary: missing key `feasible`"))?
            .extract()?;
        // Logical (row-major) order whatever the array's memory layout.
        let table = trajectory.as_array().iter().copied().collect();
        let a = TrajectoryArrays::from_table(py, m, table);
        Ok(Self::assemble(
            a,
            summary.clone().into_any().unbind(),
            feasible,
            decision,
            history,
        ))
    }

    /// Pickle support: `PlanResult(trajectory, summary, decision, history)`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        let state = (
            self.trajectory.clone_ref(py),
            self.summary.clone_ref(py),
            self.decision.clone(),
            self.history.clone(),
        );
        Ok((py.get_type::<Self>(), state.into_pyobject(py)?))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let s = self.summary.bind(py);
        Ok(format!(
            "PlanResult(feasible={}, t_f={}, cost={})",
            if self.feasible { "True" } else { "False" },
            s.get_item("t_f")?.repr()?,
            s.get_item("cost")?.get_item("value")?.repr()?
        ))
    }
}

/// The 44 cells of a `trajectory.csv` row, in [`output_header`]'s order.
fn cells(r: &EvaluatedRow) -> impl Iterator<Item = f64> + '_ {
    std::iter::once(r.row.t)
        .chain(r.row.x.iter().copied())
        .chain(r.row.xd.iter().copied())
        .chain(r.row.xdd.iter().copied())
        .chain(r.id.lengths.iter().copied())
        .chain(r.id.rates.iter().copied())
        .chain(r.id.accelerations.iter().copied())
        .chain(r.id.forces.iter().copied())
        .chain(std::iter::once(r.id.det_jacobian))
}

/// How often a running `plan()` looks for Python signals: Ctrl-C is answered within this
/// plus one swarm iteration (or the refinement stage, if it is running).
pub(crate) const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Why the planning thread gave no plan.
enum Interrupted {
    /// A Python signal handler raised (Ctrl-C: `KeyboardInterrupt`).
    Signal(PyErr),
    /// The planner's own error.
    Failed(String),
}

/// Plan a task as `stewart plan` does, without writing files.
///
/// `task`: a task file path (its `robot` relative to the file) or a dict with the task
/// file's keys (its `robot` a path relative to the current directory, or a robot dict).
/// `seed` overrides the task's seed; `threads` (>= 1) runs the optimiser on a private pool
/// of that many threads (default: all cores); the plan does not depend on it. The GIL is
/// released while planning, and Ctrl-C (`KeyboardInterrupt`) stops it within about one
/// swarm iteration. Returns a `PlanResult` (arrays in SI units and radians).
/// Raises `TaskError` / `RobotError` naming the field.
#[pyfunction]
#[pyo3(signature = (task, *, seed = None, threads = None))]
pub(crate) fn plan(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<PlanResult> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let problem = load_problem(task, seed)?;
    let stop = AtomicBool::new(false);
    let outcome = py.detach(|| {
        let run = || planner::plan_with_stop(&problem, |_| {}, &stop).map_err(|e| e.to_string());
        let pooled = || match threads {
            // A pool of our own: the process-wide rayon pool stays as it was.
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| format!("cannot start {n} threads: {e}"))?
                .install(run),
            None => run(),
        };
        // The plan runs on a thread of its own while this one, the caller's, looks for
        // signals: Python runs its handlers (Ctrl-C's KeyboardInterrupt) only on the main
        // thread and only with the GIL, which planning does not hold.
        std::thread::scope(|scope| {
            let worker = scope.spawn(pooled);
            let mut interrupt = None;
            while !worker.is_finished() {
                std::thread::sleep(SIGNAL_POLL);
                if interrupt.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::Relaxed);
                    interrupt = Some(e);
                }
            }
            // A panic in the planner reaches Python as before (pyo3's PanicException).
            let result = worker
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            match interrupt {
                Some(e) => Err(Interrupted::Signal(e)),
                None => result.map_err(Interrupted::Failed),
            }
        })
    });
    let plan = match outcome {
        Ok(Some(plan)) => plan,
        // Stopped without a signal cannot happen (only a signal sets the flag).
        Ok(None) => return Err(TaskError::new_err("optimizer: stopped")),
        Err(Interrupted::Signal(e)) => return Err(e),
        Err(Interrupted::Failed(e)) => return Err(TaskError::new_err(format!("optimizer: {e}"))),
    };
    let summary = plan.summary(&problem);
    let a = TrajectoryArrays::new(py, &plan.rows);
    Ok(PlanResult::assemble(
        a,
        to_python(py, &summary)?.unbind(),
        summary.feasible,
        plan.decision,
        plan.history,
    ))
}

impl PlanResult {
    /// A result of its arrays and the rest of its state.
    fn assemble(
        a: TrajectoryArrays,
        summary: Py<PyAny>,
        feasible: bool,
        decision: Vec<f64>,
        history: Vec<f64>,
    ) -> Self {
        Self {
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
            summary,
            feasible,
            decision,
            history,
        }
    }
}

/// The numpy arrays of a result's rows: the whole table and its column blocks.
pub(crate) struct TrajectoryArrays {
    pub(crate) trajectory: Py<PyAny>,
    pub(crate) t: Py<PyAny>,
    pub(crate) x: Py<PyAny>,
    pub(crate) xd: Py<PyAny>,
    pub(crate) xdd: Py<PyAny>,
    pub(crate) lengths: Py<PyAny>,
    pub(crate) rates: Py<PyAny>,
    pub(crate) accelerations: Py<PyAny>,
    pub(crate) forces: Py<PyAny>,
    pub(crate) detj: Py<PyAny>,
}

impl TrajectoryArrays {
    /// The rows as `trajectory.csv`'s table (columns [`output_header`]) and its blocks.
    pub(crate) fn new(py: Python<'_>, rows: &[EvaluatedRow]) -> Self {
        Self::from_table(py, rows.len(), rows.iter().flat_map(cells).collect())
    }

    /// The same from the table itself: `m` rows of [`output_header`]'s columns, row-major.
    pub(crate) fn from_table(py: Python<'_>, m: usize, table: Vec<f64>) -> Self {
        let width = output_header().len();
        debug_assert_eq!(table.len(), m * width);
        let block = |from: usize, n: usize| {
            let data = (0..m)
                .flat_map(|k| {
                    table[k * width + from..k * width + from + n]
                        .iter()
                        .copied()
                })
                .collect();
            if n == 1 {
                array(py, &[m], data)
            } else {
                array(py, &[m, n], data)
            }
        };
        Self {
            t: block(0, 1),
            x: block(1, 6),
            xd: block(7, 6),
            xdd: block(13, 6),
            lengths: block(19, 6),
            rates: block(25, 6),
            accelerations: block(31, 6),
            forces: block(37, 6),
            detj: block(43, 1),
            trajectory: array(py, &[m, width], table),
        }
    }
}
