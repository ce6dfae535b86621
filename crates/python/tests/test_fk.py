"""``Robot.forward_kinematics``: the pose of the lengths of known poses on both shipped
machines, a tracked motion, and errors that name the problem."""

import numpy as np
import pytest

import stewart
from pyhelpers import REPO

ROBOTS = REPO / "data" / "robots"
# Round-off bound of a round trip (the Rust tests' 1e-10 m and rad).
TOL = 1e-10


def lengths_of(robot, x):
    rest = robot.inverse_dynamics(x, np.zeros_like(x), np.zeros_like(x))
    return rest.lengths, rest.detj


@pytest.mark.parametrize(
    "name, centre, step",
    [
        # The chapter machine is near-singular around its tasks: seeds within 5 mm.
        ("chapter.json", [1.2, 0.15, 0.5, 0.0, 0.0, 0.0], 0.005),
        ("hexapod.json", [0.0, 0.0, 0.97, 0.0, 0.0, 0.0], 0.05),
    ],
)
def test_round_trip_from_a_nearby_seed(name, centre, step):
    robot = stewart.Robot.from_file(ROBOTS / name)
    rng = np.random.default_rng(37)
    done = 0
    for _ in range(50):
        x = np.array(centre) + rng.uniform(-0.05, 0.05, 6)
        near = x + rng.uniform(-step, step, 6)
        lengths, det = lengths_of(robot, x)
        if np.sign(lengths_of(robot, near)[1]) != np.sign(det):
            continue  # the seed is across a singularity: it names the other branch
        fk = robot.forward_kinematics(lengths, near=near)
        assert fk.pose.shape == (6,)
        assert np.abs(fk.pose - x).max() <= TOL
        assert fk.residual <= 1e-12
        assert isinstance(fk.iterations, int)
        assert np.sign(fk.detj) == np.sign(det)
        done += 1
    assert done >= 40


def test_a_motion_is_tracked_row_by_row():
    robot = stewart.Robot.from_file(ROBOTS / "hexapod.json")
    s = np.linspace(0.0, 1.0, 21)[:, None]
    x = np.array([0.0, 0.0, 0.97, 0.0, 0.0, 0.0]) + s * np.array([0.05, -0.03, 0.02, 0.2, 0.1, -0.1])
    lengths, _ = lengths_of(robot, x)
    fk = robot.forward_kinematics(lengths, x[0] + 0.01)
    assert fk.pose.shape == (21, 6)
    assert fk.residual.shape == (21,) and fk.iterations.shape == (21,)
    assert np.abs(fk.pose - x).max() <= TOL


def test_bad_input_names_the_problem():
    robot = stewart.Robot.from_file(ROBOTS / "hexapod.json")
    near = np.array([0.0, 0.0, 0.97, 0.0, 0.0, 0.0])
    lengths, _ = lengths_of(robot, near)
    bad = lengths.copy()
    bad[1] = -1.0
    with pytest.raises(stewart.ForwardKinematicsError, match="leg 2: length must be positive"):
        robot.forward_kinematics(bad, near)
    bad[1] = np.nan
    with pytest.raises(stewart.ForwardKinematicsError, match="leg 2: length NaN is not finite"):
        robot.forward_kinematics(bad, near)
    with pytest.raises(stewart.ForwardKinematicsError, match="near: theta = inf"):
        robot.forward_kinematics(lengths, [0.0, 0.0, 0.97, 0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match=r"lengths: expected shape \(6,\) or \(N, 6\), got \(5,\)"):
        robot.forward_kinematics(lengths[:5], near)
    with pytest.raises(ValueError, match="near: expected shape"):
        robot.forward_kinematics(lengths, np.zeros((2, 6)))
    rows = np.vstack([lengths, lengths])
    rows[1, 0] = 0.3  # one leg far too short: no pose has these lengths
    with pytest.raises(stewart.ForwardKinematicsError, match="row 1: forward kinematics did not converge"):
        robot.forward_kinematics(rows, near)
    # Both are DynamicsErrors and ValueErrors.
    assert issubclass(stewart.ForwardKinematicsError, stewart.DynamicsError)
    assert issubclass(stewart.ForwardKinematicsError, ValueError)
