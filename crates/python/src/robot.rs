//! `stewart.Robot`: a validated robot, its inverse dynamics and task-space matrices,
//! vectorised over `(N, 6)` arrays.

use dynamics::nalgebra::{Matrix6, Vector6};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Batch, batch, matrices, same_shape, scalars, vectors};
use crate::errors::DynamicsError;
use crate::json::{as_path, robot_from_file, robot_from_value, to_python, to_value};

type ArrayIn<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// A Stewart–Gough robot (geometry and inertia), validated.
#[pyclass(name = "Robot", module = "stewart", frozen)]
pub(crate) struct PyRobot {
    inner: dynamics::Robot,
}

/// Result of `Robot.inverse_dynamics`: arrays of shape `(N, 6)` (`(6,)` for one state)
/// and `(N,)` (a float for one state).
#[pyclass(name = "InverseDynamicsResult", module = "stewart", frozen)]
pub(crate) struct InverseDynamicsResult {
    /// Actuator forces `f`, N (positive extends the leg).
    #[pyo3(get)]
    forces: Py<PyAny>,
    /// Leg lengths `l_i`, m.
    #[pyo3(get)]
    lengths: Py<PyAny>,
    /// Leg rates `l̇_i`, m/s.
    #[pyo3(get)]
    rates: Py<PyAny>,
    /// Leg accelerations `l̈_i`, m/s².
    #[pyo3(get)]
    accelerations: Py<PyAny>,
    /// `det(Jacob)` (dimensionless sign and size of the Jacobian).
    #[pyo3(get)]
    detj: Py<PyAny>,
    /// Smallest over largest LU pivot of `Jacob` (conditioning indicator).
    #[pyo3(get)]
    pivot_ratio: Py<PyAny>,
}

#[pymethods]
impl InverseDynamicsResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "InverseDynamicsResult(forces={})",
            self.forces.bind(py).repr()?
        ))
    }
}

/// The dynamics error of row `k` (0-based) as a Python exception; a single state has no
/// row number.
fn row_error(k: usize, single: bool, e: &dynamics::DynamicsError) -> PyErr {
    if single {
        DynamicsError::new_err(e.to_string())
    } else {
        DynamicsError::new_err(format!("row {k}: {e}"))
    }
}

impl PyRobot {
    /// `task_space_dynamics` at every row, the GIL released while it runs.
    fn matrices_at(
        &self,
        py: Python<'_>,
        x: &Batch,
        xd: Option<&Batch>,
    ) -> PyResult<Vec<dynamics::TaskSpaceDynamics>> {
        let zero = Vector6::zeros();
        py.detach(|| {
            x.rows
                .iter()
                .enumerate()
                .map(|(k, xk)| {
                    let xdk = xd.map_or(&zero, |b| &b.rows[k]);
                    self.inner.task_space_dynamics(xk, xdk).map_err(|e| (k, e))
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(|(k, e)| row_error(k, x.single, &e))
    }
}

#[pymethods]
impl PyRobot {
    /// Read and validate a robot file (JSON, the format of `data/robots/*.json`).
    #[staticmethod]
    fn from_file(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = as_path(path)?.ok_or_else(|| {
            pyo3::exceptions::PyTypeError::new_err("path must be a str or os.PathLike")
        })?;
        Ok(Self {
            inner: robot_from_file(&path)?,
        })
    }

    /// Validate a robot given as a dict with the robot file's keys.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self {
            inner: robot_from_value("", to_value(d.as_any())?)?,
        })
    }

    /// The robot as a dict in the robot file's format (`Robot.from_dict` reads it back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, self.inner.spec())
    }

    /// The robot's `name`, or `None`.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.spec().name.clone()
    }

    /// Inverse dynamics (Eq. 13) of the states `x` (m, rad), `xd` (m/s, rad/s) and `xdd`
    /// (m/s², rad/s²), all `(N, 6)` or all `(6,)`: actuator forces (N), leg lengths (m),
    /// rates (m/s), accelerations (m/s²) and det(Jacob) as an `InverseDynamicsResult`.
    /// Raises `DynamicsError` naming the row (0-based) of a state that cannot be evaluated.
    #[pyo3(signature = (x, xd, xdd))]
    fn inverse_dynamics(
        &self,
        py: Python<'_>,
        x: ArrayIn<'_>,
        xd: ArrayIn<'_>,
        xdd: ArrayIn<'_>,
    ) -> PyResult<InverseDynamicsResult> {
        let (x, xd, xdd) = (batch("x", &x)?, batch("xd", &xd)?, batch("xdd", &xdd)?);
        same_shape(["x", "xd"], &x, &xd)?;
        same_shape(["x", "xdd"], &x, &xdd)?;
        let single = x.single;
        let results = py
            .detach(|| {
                (0..x.rows.len())
                    .map(|k| {
                        self.inner
                            .inverse_dynamics(&x.rows[k], &xd.rows[k], &xdd.rows[k])
                            .map_err(|e| (k, e))
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(|(k, e)| row_error(k, single, &e))?;
        let pick = |f: fn(&dynamics::InverseDynamics) -> Vector6<f64>| {
            vectors(py, &results.iter().map(f).collect::<Vec<_>>(), single)
        };
        Ok(InverseDynamicsResult {
            forces: pick(|r| r.forces),
            lengths: pick(|r| r.lengths),
            rates: pick(|r| r.rates),
            accelerations: pick(|r| r.accelerations),
            detj: scalars(py, results.iter().map(|r| r.det_jacobian).collect(), single)?,
            pivot_ratio: scalars(py, results.iter().map(|r| r.pivot_ratio).collect(), single)?,
        })
    }

    /// Task-space inertia matrix `M_p(x)` (Eq. 12) of poses `x` (m, rad): `(N, 6, 6)` or
    /// `(6, 6)`, symmetric positive definite (kg, kg·m, kg·m² blocks).
    fn mass_matrix(&self, py: Python<'_>, x: ArrayIn<'_>) -> PyResult<Py<PyAny>> {
        let x = batch("x", &x)?;
        let t = self.matrices_at(py, &x, None)?;
        Ok(matrices(
            py,
            &t.iter().map(|d| d.m_p).collect::<Vec<_>>(),
            x.single,
        ))
    }

    /// Coriolis/centrifugal matrix `D_p(x, ẋ)` (Eq. 12, the chapter's `C_p`) of poses `x`
    /// (m, rad) and rates `xd` (m/s, rad/s): `(N, 6, 6)` or `(6, 6)`.
    fn coriolis_matrix(
        &self,
        py: Python<'_>,
        x: ArrayIn<'_>,
        xd: ArrayIn<'_>,
    ) -> PyResult<Py<PyAny>> {
        let (x, xd) = (batch("x", &x)?, batch("xd", &xd)?);
        same_shape(["x", "xd"], &x, &xd)?;
        let t = self.matrices_at(py, &x, Some(&xd))?;
        Ok(matrices(
            py,
            &t.iter().map(|d| d.d_p).collect::<Vec<_>>(),
            x.single,
        ))
    }

    /// Gravity vector `G_p(x)` (Eq. 12) of poses `x` (m, rad): `(N, 6)` or `(6,)`, N and
    /// N·m.
    fn gravity_vector(&self, py: Python<'_>, x: ArrayIn<'_>) -> PyResult<Py<PyAny>> {
        let x = batch("x", &x)?;
        let t = self.matrices_at(py, &x, None)?;
        Ok(vectors(
            py,
            &t.iter().map(|d| d.g_p).collect::<Vec<_>>(),
            x.single,
        ))
    }

    /// All task-space matrices at `(x, ẋ)`: a dict with `m_p`, `d_p`, `g_p`, `c1`
    /// (`diag(I, C_B)`) and `jacobian` (`Jacob`, Eq. 11).
    fn task_space_dynamics<'py>(
        &self,
        py: Python<'py>,
        x: ArrayIn<'_>,
        xd: ArrayIn<'_>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (x, xd) = (batch("x", &x)?, batch("xd", &xd)?);
        same_shape(["x", "xd"], &x, &xd)?;
        let t = self.matrices_at(py, &x, Some(&xd))?;
        let out = PyDict::new(py);
        let mats = |f: fn(&dynamics::TaskSpaceDynamics) -> Matrix6<f64>| {
            matrices(py, &t.iter().map(f).collect::<Vec<_>>(), x.single)
        };
        out.set_item("m_p", mats(|d| d.m_p))?;
        out.set_item("d_p", mats(|d| d.d_p))?;
        out.set_item(
            "g_p",
            vectors(py, &t.iter().map(|d| d.g_p).collect::<Vec<_>>(), x.single),
        )?;
        out.set_item("c1", mats(|d| d.c1))?;
        out.set_item("jacobian", mats(|d| d.jacobian))?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        match &self.inner.spec().name {
            Some(n) => format!("Robot(name={n:?})"),
            None => "Robot()".into(),
        }
    }
}
