"""Shared fixtures of the end-to-end tests: the `stewart` binary and a small exact-model plan.

The binary is `$STEWART_BIN` if set (scripts/test sets it to the release build), else
`target/release/stewart` of this checkout.
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# A short move from the chapter's start pose (force-constant.json) that keeps every leg
# well away from its universal joint's first axis, planned at a test budget. docs/mujoco.md
# says why the longer chapter path is not the one replayed.
TEST_GOAL = [1.2, 0.4, 0.5, 0.0, 0.0, 0.0]


def stewart_bin() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("STEWART_BIN", ROOT / "target" / "release" / "stewart"))
    if not path.is_file():
        pytest.fail(f"stewart binary not found at {path}: build it (cargo build --release) or set STEWART_BIN")
    return path


def run_stewart(*args, check=True):
    proc = subprocess.run([str(stewart_bin()), *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and proc.returncode != 0:
        raise AssertionError(f"stewart {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stderr}")
    return proc


def exact_robot(path: pathlib.Path, platform_mass_factor: float = 1.0) -> pathlib.Path:
    """data/robots/chapter.json: the chapter's machine with the exact (universal-joint)
    leg-spin model and horizontally mounted base joints.

    MuJoCo's legs spin as a universal joint makes them, so the plan must use the exact
    model (the default when `leg_spin` is absent; chapter-no-spin.json sets "neglected",
    the chapter's Eq. 7, and would not match).
    """
    robot = json.loads((ROOT / "data" / "robots" / "chapter.json").read_text())
    assert "leg_spin" not in robot, "chapter.json should use the exact leg model"
    robot["platform"]["mass"] *= platform_mass_factor
    path.write_text(json.dumps(robot, indent=1))
    return path


@pytest.fixture(scope="session")
def exact_plan(tmp_path_factory):
    """A planned trajectory of the exact-model chapter robot, and its MJCF model.

    Returns a dict of paths: robot, task, plan (directory), mjcf.
    """
    d = tmp_path_factory.mktemp("exact_plan")
    robot = exact_robot(d / "robot.json")
    task = json.loads((ROOT / "data" / "tasks" / "force-constant.json").read_text())
    task.update(
        robot="robot.json",
        goal=TEST_GOAL,
        time={"fixed": 5.0},
        resolution={"check_samples": 501, "output_samples": 501},
        # The start/goal box the replay bounds were measured with (docs/mujoco.md): the
        # workspace box lets this 12 x 30 swarm end on a more aggressive path, whose
        # forces, linearly interpolated between the 501 rows, track it less well. The
        # replay tests the export, not the planner's search.
        search={"box": "margin"},
        optimizer={"particles": 12, "max_iterations": 30},
        seed=1,
    )
    task_path = d / "task.json"
    task_path.write_text(json.dumps(task, indent=1))
    plan = d / "plan"
    proc = run_stewart("plan", task_path, "--out", plan, "--quiet", check=False)
    assert (plan / "trajectory.csv").is_file(), proc.stderr
    mjcf = d / "robot.xml"
    run_stewart("export-mjcf", robot, "--task", task_path, "--out", mjcf)
    return {"dir": d, "robot": robot, "task": task_path, "plan": plan, "mjcf": mjcf}
