"""Type stubs of the native module ``stewart._stewart`` (re-exported by ``stewart``).

Units are SI with angles in radians. A *state array* is a float array of shape ``(6,)``
(one state) or ``(N, 6)`` (``N`` states, one per row) in task coordinates
``x = [px, py, pz, psi, theta, phi]`` (m, rad; ZYX Euler angles), ``xd`` its time
derivative (m/s, rad/s), ``xdd`` the second derivative (m/s², rad/s²). Anything numpy can
turn into such an array (lists, integer arrays) is accepted.
"""

import os
from typing import Any, Final, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "TRAJECTORY_COLUMNS",
    "DynamicsError",
    "ForwardKinematicsError",
    "ForwardKinematicsResult",
    "InverseDynamicsResult",
    "PlanResult",
    "RetimeError",
    "RetimeResult",
    "Robot",
    "RobotError",
    "StewartError",
    "TaskError",
    "__version__",
    "plan",
    "retime",
]

__version__: Final[str]

TRAJECTORY_COLUMNS: Final[list[str]]
"""Columns of ``trajectory.csv`` and of ``PlanResult.trajectory``:
``t, px, py, pz, psi, theta, phi, vpx..vphi, apx..aphi, l1..l6, ldot1..ldot6,
lddot1..lddot6, f1..f6, detj``."""

_Path = Union[str, os.PathLike[str]]
_States = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

class StewartError(ValueError):
    """Base class of the package's errors."""

class TaskError(StewartError):
    """A task (file or dict) is invalid; the message names the field, e.g. ``limits.f_max``."""

class RobotError(StewartError):
    """A robot description is invalid; the message names the field, e.g. ``legs[2].upper.mass``."""

class RetimeError(StewartError):
    """A plan cannot be re-timed: a bad option (``grid``, ``rate``, ``smooth``), a
    ``summary.json`` field that is missing or does not match the task (e.g.
    ``control_points[0]``, ``t_f``), or no timing within the limits exists (the message
    names the grid point and the leg limit)."""

class DynamicsError(StewartError):
    """Kinematics or dynamics failed (singular Jacobian, gimbal lock, non-finite input).

    For an ``(N, 6)`` input the message starts with ``row k`` (0-based)."""

class ForwardKinematicsError(DynamicsError):
    """:meth:`Robot.forward_kinematics` failed: bad lengths or seed (the message names
    the leg or coordinate), lengths with no solution near the seed ("did not
    converge", e.g. just past a singularity), or a solution off the seed's branch. For
    ``(N, 6)`` lengths the message starts with ``row k`` (0-based)."""

@final
class ForwardKinematicsResult:
    """Result of :meth:`Robot.forward_kinematics`: ``pose`` ``(6,)`` and floats for one
    set of lengths, ``(N, 6)`` and ``(N,)`` arrays for ``N``."""

    @property
    def pose(self) -> _F64:
        """The pose ``[px, py, pz, psi, theta, phi]``, m and rad (angles near the seed's)."""
    @property
    def residual(self) -> Union[_F64, float]:
        """``max_i |l_i(pose) - l_i|``, m (at most 1e-12)."""
    @property
    def iterations(self) -> Union[npt.NDArray[np.int64], int]:
        """Newton iterations taken."""
    @property
    def detj(self) -> Union[_F64, float]:
        """``det(Jacob)`` at the pose: the seed's sign."""

@final
class InverseDynamicsResult:
    """Result of :meth:`Robot.inverse_dynamics`.

    Arrays have shape ``(N, 6)`` (``(6,)`` for a single state); ``detj`` and
    ``pivot_ratio`` have shape ``(N,)`` (a float for a single state)."""

    @property
    def forces(self) -> _F64:
        """Actuator forces ``f``, N (positive extends the leg; power is ``f · rates``)."""
    @property
    def lengths(self) -> _F64:
        """Leg lengths ``l_i`` (base joint to platform joint), m."""
    @property
    def rates(self) -> _F64:
        """Leg rates ``dl_i/dt``, m/s."""
    @property
    def accelerations(self) -> _F64:
        """Leg accelerations ``d²l_i/dt²``, m/s²."""
    @property
    def detj(self) -> Union[_F64, float]:
        """``det(Jacob)`` (Eq. 11): its sign must not change along a path."""
    @property
    def pivot_ratio(self) -> Union[_F64, float]:
        """Smallest over largest LU pivot of ``Jacob`` (1 = well conditioned, 0 = singular)."""

@final
class Robot:
    """A Stewart-Gough (6-UPS) robot: geometry and inertia, validated."""

    @staticmethod
    def from_file(path: _Path) -> Robot:
        """Read a robot file (JSON, the format of ``data/robots/*.json``).

        Raises ``RobotError`` (naming the field) for bad content, ``FileNotFoundError`` /
        ``OSError`` if the file cannot be read."""
    @staticmethod
    def from_dict(d: dict[str, Any]) -> Robot:
        """A robot from a dict with the robot file's keys (numpy arrays allowed as values).

        Raises ``RobotError`` naming the field."""
    def to_dict(self) -> dict[str, Any]:
        """The robot in the robot file's format (``from_dict`` reads it back)."""
    @property
    def name(self) -> Union[str, None]:
        """The robot's optional ``name``."""
    def inverse_dynamics(
        self, x: _States, xd: _States, xdd: _States
    ) -> InverseDynamicsResult:
        """Actuator forces (Eq. 13), leg lengths, rates, accelerations and ``det(Jacob)``
        of the states ``(x, xd, xdd)``, all three ``(6,)`` or all ``(N, 6)``.

        Raises ``DynamicsError`` (with the row) near a singularity, ``ValueError`` for a
        bad shape. The GIL is released while it computes."""
    def forward_kinematics(self, lengths: _States, near: _States) -> ForwardKinematicsResult:
        """The pose of leg lengths ``lengths`` (m, base joint centre to platform joint
        centre, not the strokes; ``(6,)`` or ``(N, 6)``) on the branch of the seed pose
        ``near`` (``(6,)``, m and rad; required, as the robot file has no home pose): the
        solution Newton reaches from it with the seed's ``det(Jacob)`` sign. Row 0 is
        solved from ``near``, row k from the solution of row k - 1.

        Raises ``ForwardKinematicsError`` (with the row for ``(N, 6)``), ``ValueError``
        for a bad shape. The GIL is released while it computes."""
    def mass_matrix(self, x: _States) -> _F64:
        """Task-space inertia matrix ``M_p(x)`` (Eq. 12): ``(6, 6)`` or ``(N, 6, 6)``;
        symmetric positive definite; units kg (position block), kg·m (mixed), kg·m²
        (angle block)."""
    def coriolis_matrix(self, x: _States, xd: _States) -> _F64:
        """Coriolis/centrifugal matrix ``D_p(x, xd)`` (Eq. 12, the chapter's ``C_p``):
        ``(6, 6)`` or ``(N, 6, 6)``; ``dM_p/dt - 2 D_p`` is skew-symmetric."""
    def gravity_vector(self, x: _States) -> _F64:
        """Gravity term ``G_p(x)`` (Eq. 12): ``(6,)`` or ``(N, 6)``; N (force rows) and
        N·m (angle rows)."""
    def task_space_dynamics(self, x: _States, xd: _States) -> dict[str, _F64]:
        """All task-space matrices at ``(x, xd)``: keys ``m_p``, ``d_p`` (``(…, 6, 6)``),
        ``g_p`` (``(…, 6)``), ``c1`` (``diag(I₃, C_B)``) and ``jacobian`` (``Jacob``,
        Eq. 11), with ``m_p @ xdd + d_p @ xd + g_p = c1.T @ jacobian.T @ f``."""

@final
class PlanResult:
    """A finished plan (what ``stewart plan`` writes, as arrays and a dict).

    ``M`` is the task's ``resolution.output_samples`` (default 2001)."""

    @property
    def trajectory(self) -> _F64:
        """``(M, 44)``: the rows of ``trajectory.csv``, columns in :attr:`columns`."""
    @property
    def columns(self) -> list[str]:
        """Column names of :attr:`trajectory` (``TRAJECTORY_COLUMNS``)."""
    @property
    def summary(self) -> dict[str, Any]:
        """``summary.json`` as a dict (``feasible``, ``cost``, ``t_f``, ``check``, ...)."""
    @property
    def feasible(self) -> bool:
        """Whether the dense post-check found every limit met and no singularity."""
    @property
    def t(self) -> _F64:
        """Time, s, ``(M,)``."""
    @property
    def x(self) -> _F64:
        """Pose ``[px, py, pz, psi, theta, phi]``, m and rad, ``(M, 6)``."""
    @property
    def xd(self) -> _F64:
        """Pose rate, m/s and rad/s, ``(M, 6)``."""
    @property
    def xdd(self) -> _F64:
        """Pose acceleration, m/s² and rad/s², ``(M, 6)``."""
    @property
    def lengths(self) -> _F64:
        """Leg lengths, m, ``(M, 6)``."""
    @property
    def rates(self) -> _F64:
        """Leg rates, m/s, ``(M, 6)``."""
    @property
    def accelerations(self) -> _F64:
        """Leg accelerations, m/s², ``(M, 6)``."""
    @property
    def forces(self) -> _F64:
        """Actuator forces, N, ``(M, 6)``."""
    @property
    def detj(self) -> _F64:
        """``det(Jacob)``, ``(M,)``."""
    @property
    def decision(self) -> list[float]:
        """Best decision vector: free control points, then ``t_f`` (s) if it is free."""
    @property
    def history(self) -> list[float]:
        """Best pseudo-cost per iteration (index 0 = the initial swarm)."""

def plan(
    task: Union[_Path, dict[str, Any]],
    *,
    seed: Union[int, None] = None,
    threads: Union[int, None] = None,
) -> PlanResult:
    """Plan a task, as ``stewart plan`` does, without writing files.

    ``task`` is a task file path (its ``robot`` is relative to the file, as for the CLI)
    or a dict with the task file's keys, whose ``robot`` is a path relative to the current
    directory or a robot dict. ``seed`` overrides the task's seed; ``threads`` (>= 1)
    runs the optimiser on a private pool of that many threads (default: rayon's global
    pool, all cores); the result does not depend on it. The GIL is released while
    planning; Ctrl-C stops it (KeyboardInterrupt, no partial plan).

    Raises ``TaskError`` / ``RobotError`` naming the field, ``FileNotFoundError`` for a
    missing file, ``TypeError`` for a task that is neither a path nor a dict."""

@final
class RetimeResult:
    """A re-timed plan (what ``stewart retime`` writes, as arrays and a dict).

    ``M`` rows at the output rate, ``t = k / rate`` for ``k = 0, 1, ...``, and a last row
    at ``t_f`` (the goal at rest)."""

    @property
    def trajectory(self) -> _F64:
        """``(M, 44)``: the rows of ``trajectory.csv``, columns in :attr:`columns`."""
    @property
    def columns(self) -> list[str]:
        """Column names of :attr:`trajectory` (``TRAJECTORY_COLUMNS``)."""
    @property
    def summary(self) -> dict[str, Any]:
        """``stewart retime``'s ``summary.json`` as a dict: ``feasible``, ``violations``,
        ``t_f`` (s), ``timing`` (``t_f_before``, ``t_f_after`` in s, ``rate_hz`` in Hz,
        ``grid``, ``smooth``, ...), ``check``, ``control_points`` and ``source_plan`` (the
        plan directory, ``None`` for a ``PlanResult``)."""
    @property
    def feasible(self) -> bool:
        """Whether the dense check found every limit met and no singularity."""
    @property
    def t(self) -> _F64:
        """Time, s, ``(M,)``."""
    @property
    def x(self) -> _F64:
        """Pose ``[px, py, pz, psi, theta, phi]``, m and rad, ``(M, 6)``."""
    @property
    def xd(self) -> _F64:
        """Pose rate, m/s and rad/s, ``(M, 6)``."""
    @property
    def xdd(self) -> _F64:
        """Pose acceleration, m/s² and rad/s², ``(M, 6)``."""
    @property
    def lengths(self) -> _F64:
        """Leg lengths, m, ``(M, 6)``."""
    @property
    def rates(self) -> _F64:
        """Leg rates, m/s, ``(M, 6)``."""
    @property
    def accelerations(self) -> _F64:
        """Leg accelerations, m/s², ``(M, 6)``."""
    @property
    def forces(self) -> _F64:
        """Actuator forces, N, ``(M, 6)``."""
    @property
    def detj(self) -> _F64:
        """``det(Jacob)``, ``(M,)``."""

def retime(
    plan: Union[PlanResult, _Path],
    task: Union[_Path, dict[str, Any]],
    *,
    grid: int = 1000,
    rate: Union[float, None] = None,
    smooth: Union[float, None] = None,
    jerk: Union[float, None] = None,
) -> RetimeResult:
    """Re-time a plan's path time-optimally (TOPP-RA within ``ldot_max``, ``lddot_max``,
    ``f_max``), as ``stewart retime`` does, without writing files.

    ``plan`` is a :class:`PlanResult` of :func:`plan` or a plan directory (its
    ``summary.json`` is read, as by ``stewart retime PLAN_DIR``, and its
    ``trajectory.csv`` must be the file the summary's ``trajectory`` record names: rows,
    first and last ``t``, size, SHA-256; a summary without the record gives a
    ``UserWarning``); both give the same result. ``task`` is the plan's task, a path or a dict as for :func:`plan`. ``grid``:
    intervals of the path parameter ``s`` (>= 2; intervals that exceed a limit inside are
    halved). ``rate``: output sampling rate, Hz (default: the plan's row spacing,
    ``(output_samples - 1) / t_f``). ``smooth``: the smooth option's window in ``s``,
    ``0 < smooth <= 0.5``: average ``sdot²`` over it, then slow down just enough to keep
    the limits (default: the bang-bang optimum). ``jerk``: the jerk-limited timing, the
    leg jerk limit in m/s³ (``--jerk``; continuous ``sddot``; not with ``smooth``; its
    report is ``summary["timing"]["jerk"]``). The GIL is released while solving, and Ctrl-C (``KeyboardInterrupt``) answers at once
    (the solve finishes on its own thread, its result dropped).

    Raises ``RetimeError`` naming the option or the summary field, ``TaskError`` /
    ``RobotError`` for the task, ``DynamicsError`` for a singular path,
    ``RetimeError`` for a plan directory whose ``trajectory.csv`` does not match its
    summary (cut, edited; the message names what differs, "possibly truncated" for a
    last line without its newline), ``FileNotFoundError`` for a missing ``summary.json``
    or ``trajectory.csv``, ``TypeError`` for a ``plan``
    that is neither a ``PlanResult`` nor a path."""
