"""Singularity-free, dynamics-aware trajectory planning for Stewart-Gough platforms.

Python bindings of the Rust planner (PyO3 + numpy). Everything is SI with angles in
radians; task coordinates are ``x = [px, py, pz, psi, theta, phi]`` (ZYX Euler angles).

>>> import stewart
>>> robot = stewart.Robot.from_file("data/robots/chapter.json")
>>> result = stewart.plan("data/tasks/force-constant.json", seed=1)  # doctest: +SKIP
>>> fast = stewart.retime(result, "data/tasks/force-constant.json")  # doctest: +SKIP
>>> results = stewart.plan_many(["data/tasks/force-constant.json"] * 4, seed=range(4))  # doctest: +SKIP

See ``docs/python.md`` for the API.
"""

from ._stewart import (
    TRAJECTORY_COLUMNS,
    DynamicsError,
    ForwardKinematicsError,
    ForwardKinematicsResult,
    InverseDynamicsResult,
    PlanResult,
    RetimeError,
    RetimeResult,
    Robot,
    RobotError,
    StewartError,
    TaskError,
    __version__,
    plan,
    retime,
)
from ._batch import PlanFailure, plan_many

__all__ = [
    "TRAJECTORY_COLUMNS",
    "DynamicsError",
    "ForwardKinematicsError",
    "ForwardKinematicsResult",
    "InverseDynamicsResult",
    "PlanFailure",
    "PlanResult",
    "RetimeError",
    "RetimeResult",
    "Robot",
    "RobotError",
    "StewartError",
    "TaskError",
    "__version__",
    "plan",
    "plan_many",
    "retime",
]
