//! `stewart.Robot`: a validated robot, its inverse dynamics and task-space matrices,
//! vectorised over `(N, 6)` arrays.

use dynamics::nalgebra::{Matrix6, Vector6};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Batch, batch, matrices, same_shape, scalars, vectors};
use crate::errors::{DynamicsError, ForwardKinematicsError};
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

/// Result of `Robot.forward_kinematics`: `pose` `(6,)` and floats for one set of
/// lengths, `(N, 6)` and `(N,)` arrays for `N`.
#[pyclass(name = "ForwardKinematicsResult", module = "stewart", frozen)]
pub(crate) struct ForwardKinematicsResult {
    /// The pose `[px, py, pz, ψ, θ, φ]`, m and rad.
    #[pyo3(get)]
    pose: Py<PyAny>,
    /// `max_i |l_i(pose) − l_i|`, m.
    #[pyo3(get)]
    residual: Py<PyAny>,
    /// Newton iterations taken.
    #[pyo3(get)]
    iterations: Py<PyAny>,
    /// `det(Jacob)` at the pose (the seed's sign).
    #[pyo3(get)]
    detj: Py<PyAny>,
}

#[pymethods]
impl ForwardKinematicsResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "ForwardKinematicsResult(pose={})",
            self.pose.bind(py).repr()?
        ))
    }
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

    /// Forward kinematics: the poses (m, rad) of leg lengths `lengths` (m, base joint
    /// centre to platform joint centre; `(6,)` or `(N, 6)`) on the branch of the seed
    /// pose `near` (`(6,)`, required: the robot file has no home pose). Row 0 is solved
    /// from `near`, row k from the solution of row k − 1 (a measured motion, tracked).
    /// Returns a `ForwardKinematicsResult`; raises `ForwardKinematicsError` naming the
    /// row (0-based) of lengths that are bad or have no solution on the branch.
    #[pyo3(signature = (lengths, near))]
    fn forward_kinematics(
        &self,
        py: Python<'_>,
        lengths: ArrayIn<'_>,
        near: ArrayIn<'_>,
    ) -> PyResult<ForwardKinematicsResult> {
        let lengths = batch("lengths", &lengths)?;
        let near = batch("near", &near)?;
        if !near.single {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "near: expected shape (6,), got ({}, 6)",
                near.rows.len()
            )));
        }
        let single = lengths.single;
        let results = py
            .detach(|| {
                let mut seed = near.rows[0];
                lengths
                    .rows
                    .iter()
                    .enumerate()
                    .map(|(k, l)| {
                        let fk = self
                            .inner
                            .forward_kinematics(l.as_slice(), &seed)
                            .map_err(|e| (k, e))?;
                        seed = fk.pose;
                        Ok(fk)
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(|(k, e): (usize, dynamics::ForwardKinematicsError)| {
                if single {
                    ForwardKinematicsError::new_err(e.to_string())
                } else {
                    ForwardKinematicsError::new_err(format!("row {k}: {e}"))
                }
            })?;
        let iterations: Vec<usize> = results.iter().map(|r| r.iterations).collect();
        let iterations = if single {
            iterations[0].into_pyobject(py)?.into_any().unbind()
        } else {
            numpy::PyArray1::from_vec(py, iterations)
                .into_any()
                .unbind()
        };
        Ok(ForwardKinematicsResult {
            pose: vectors(
                py,
                &results.iter().map(|r| r.pose).collect::<Vec<_>>(),
                single,
            ),
            residual: scalars(py, results.iter().map(|r| r.residual).collect(), single)?,
            iterations,
            detj: scalars(py, results.iter().map(|r| r.det_jacobian).collect(), single)?,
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
