"""``stewart.retime`` gives exactly what ``stewart retime`` gives, from a plan directory
or from the ``PlanResult`` itself, and names the field of a bad input."""

import json
import math
import shutil
import threading
import time

import numpy as np
import pytest

import stewart
from pyhelpers import REPO, ci_task, run_cli

NO_SPIN = REPO / "data" / "robots" / "chapter-no-spin.json"


def comparable(summary: dict) -> dict:
    """The summary less its wall times (the only fields that differ between runs)."""
    s = json.loads(json.dumps(summary))
    del s["timing"]["setup_time_s"]
    del s["timing"]["solve_time_s"]
    return s


@pytest.fixture(scope="module")
def planned(tmp_path_factory, stewart_bin):
    """The shipped minimum-time task on the chapter's no-spin robot (the robot the CLI's
    retime fixtures use: the chapter robot's joint limits are broken by such paths, which
    no timing repairs) with the CI budget, planned by the CLI into a directory and by
    the bindings with the same seed."""
    root = tmp_path_factory.mktemp("retime")
    task_file = root / "task.json"
    task_file.write_text(json.dumps(ci_task("time", robot=str(NO_SPIN))))
    plan_dir = root / "plan"
    cli = run_cli(stewart_bin, "plan", str(task_file), "--out", str(plan_dir), "--seed", "7",
                  "--quiet", "--threads", "1")
    assert cli.returncode in (0, 3), cli.stderr
    result = stewart.plan(task_file, seed=7, threads=1)
    # The same plan both ways (test_bindings_cli checks this in general): the two
    # re-timings below start from the same path.
    dir_summary = json.loads((plan_dir / "summary.json").read_text())
    assert result.summary["control_points"] == dir_summary["control_points"]
    return {"root": root, "task": task_file, "dir": plan_dir, "result": result,
            "summary": dir_summary}


# Default options (the plan's rate, grid 1000); a coarse grid at a controller rate; the
# smooth option.
OPTIONS = [
    {},
    {"grid": 300, "rate": 250.0},
    {"grid": 400, "smooth": 0.1},
]


@pytest.mark.parametrize("opts", OPTIONS, ids=["default", "grid-rate", "smooth"])
def test_retime_equals_cli(opts, planned, stewart_bin, tmp_path):
    out = tmp_path / "out"
    args = []
    for k, v in opts.items():
        args += [f"--{k}", str(v)]
    cli = run_cli(stewart_bin, "retime", str(planned["dir"]), "--task", str(planned["task"]),
                  "--out", str(out), *args)
    assert cli.returncode in (0, 3), cli.stderr
    res = stewart.retime(str(planned["dir"]), planned["task"], **opts)

    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert res.columns == header == stewart.TRAJECTORY_COLUMNS
    csv = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    # Shortest round-trip decimals in the CSV, the same code on the same inputs: bit for bit.
    np.testing.assert_array_equal(res.trajectory, csv)
    np.testing.assert_array_equal(res.t, csv[:, 0])
    np.testing.assert_array_equal(res.forces, csv[:, 37:43])
    cli_summary = json.loads((out / "summary.json").read_text())
    assert comparable(res.summary) == comparable(cli_summary)
    assert res.summary["source_plan"] == str(planned["dir"])
    assert res.feasible == cli_summary["feasible"] == (cli.returncode == 0)
    # The options arrived: the summary reports them, not the defaults.
    timing = res.summary["timing"]
    assert timing["grid"] == opts.get("grid", 1000)
    if "rate" in opts:
        assert timing["rate_hz"] == opts["rate"]
    assert ("smooth" in timing) == ("smooth" in opts)


def test_plan_result_equals_its_directory(planned):
    from_result = stewart.retime(planned["result"], planned["task"], grid=300)
    from_dir = stewart.retime(planned["dir"], planned["task"], grid=300)  # a pathlib.Path
    np.testing.assert_array_equal(from_result.trajectory, from_dir.trajectory)
    a, b = comparable(from_result.summary), comparable(from_dir.summary)
    assert a.pop("source_plan") is None and b.pop("source_plan") == str(planned["dir"])
    assert a == b
    # A dict task re-times as its file.
    task = json.loads(planned["task"].read_text())
    from_dict = stewart.retime(planned["result"], task, grid=300)
    np.testing.assert_array_equal(from_dict.trajectory, from_result.trajectory)


def test_retimed_is_faster_and_sampled_at_the_plans_rate(planned):
    plan_tf = planned["summary"]["t_f"]
    res = stewart.retime(planned["result"], planned["task"])
    s = res.summary
    assert s["timing"]["t_f_before"] == plan_tf
    assert s["t_f"] == s["timing"]["t_f_after"] < plan_tf
    assert res.feasible == s["feasible"]
    assert res.feasible, s["violations"]
    # Default rate: the spacing of the plan's written rows.
    rate = (planned["summary"]["output_samples"] - 1) / plan_tf
    assert s["timing"]["rate_hz"] == rate
    # Rows at k / rate, then one at t_f; the last row is the goal at rest.
    n = len(res.t)
    np.testing.assert_array_equal(res.t[:-1], np.arange(n - 1) / rate)
    assert res.t[-1] == s["t_f"]
    assert res.trajectory.shape == (n, len(stewart.TRAJECTORY_COLUMNS))
    for block in (res.x, res.xd, res.xdd, res.lengths, res.rates, res.accelerations,
                  res.forces):
        assert block.shape == (n, 6)
    # The spline's end is the goal up to the rounding of its basis sums (1e-12 is ~1e4
    # ulps of these coordinates, far below any real offset); it ends at rest.
    np.testing.assert_allclose(res.x[-1], planned["summary"]["control_points"][-1],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.xd[-1], 0.0, rtol=0, atol=1e-12)
    # The re-timing runs the legs at their limits: the largest leg rate or acceleration is
    # within 1% of the task's limit (the timing is tightened by a 0.1% margin only).
    limits = json.loads(planned["task"].read_text())["limits"]
    ratio = max(np.abs(res.rates).max() / limits["ldot_max"],
                np.abs(res.accelerations).max() / limits["lddot_max"],
                np.abs(res.forces).max() / limits["f_max"])
    assert 0.99 < ratio <= 1.0, ratio
    assert "RetimeResult(feasible=True" in repr(res)


@pytest.mark.parametrize(
    "opts, field",
    [
        ({"grid": 1}, "`grid`"),
        ({"grid": -3}, "`grid`"),
        ({"grid": 10**7}, "`grid`"),  # more than planner's MAX_RETIME_GRID (1e6)
        ({"rate": 1e12}, "`rate`"),  # rows beyond the memory limit
        ({"rate": 0.0}, "`rate`"),
        ({"rate": math.nan}, "`rate`"),
        ({"rate": -10.0}, "`rate`"),
        ({"smooth": 0.7}, "`smooth`"),
        ({"smooth": 0.0}, "`smooth`"),
    ],
)
def test_bad_options_name_the_option(opts, field, planned):
    with pytest.raises(stewart.RetimeError) as err:
        stewart.retime(planned["result"], planned["task"], **opts)
    assert field in str(err.value)


def test_wrong_argument_types(planned):
    with pytest.raises(TypeError, match="plan must be"):
        stewart.retime(42, planned["task"])
    with pytest.raises(TypeError, match="rate"):
        stewart.retime(planned["result"], planned["task"], rate="fast")
    with pytest.raises(TypeError):  # keyword-only options
        stewart.retime(planned["result"], planned["task"], 300)
    with pytest.raises(FileNotFoundError, match="summary.json"):
        stewart.retime(planned["root"] / "missing", planned["task"])


def edited_summary_dir(planned, name, edit):
    """A copy of the plan directory whose summary.json went through ``edit``."""
    d = planned["root"] / name
    shutil.copytree(planned["dir"], d, dirs_exist_ok=True)
    s = json.loads((d / "summary.json").read_text())
    edit(s)
    (d / "summary.json").write_text(json.dumps(s))
    return d


@pytest.mark.parametrize(
    "name, edit, field",
    [
        ("no-tf", lambda s: s.pop("t_f"), "`t_f`"),
        ("neg-tf", lambda s: s.__setitem__("t_f", -1.0), "`t_f`"),
        ("no-cps", lambda s: s.pop("control_points"), "`control_points`"),
        ("short-cps", lambda s: s["control_points"].pop(3), "`control_points`"),
        ("bad-cp", lambda s: s["control_points"][4].pop(), "`control_points[4]`"),
        ("moved-start", lambda s: s["control_points"][0].__setitem__(0, 1.5),
         "`control_points[0]`"),
        ("bad-samples", lambda s: s.__setitem__("output_samples", "many"), "`output_samples`"),
    ],
)
def test_bad_summary_names_the_field(name, edit, field, planned, stewart_bin, tmp_path):
    d = edited_summary_dir(planned, name, edit)
    with pytest.raises(stewart.RetimeError) as err:
        stewart.retime(d, planned["task"])
    assert field in str(err.value)
    # The CLI reads it with the same code: it fails naming the same field.
    cli = run_cli(stewart_bin, "retime", str(d), "--task", str(planned["task"]),
                  "--out", str(tmp_path / "out"))
    assert cli.returncode == 1 and field in cli.stderr, cli.stderr
    assert not (tmp_path / "out").exists()


def test_task_that_does_not_match_the_plan(planned):
    task = json.loads(planned["task"].read_text())
    task["goal"] = [0.8, 0.1, 0.45, 0.0, 0.0, 0.0]
    with pytest.raises(stewart.RetimeError, match=r"`control_points\[5\]`.*goal"):
        stewart.retime(planned["result"], task)
    task = json.loads(planned["task"].read_text())
    task["control_points"] = 9
    with pytest.raises(stewart.RetimeError, match="`control_points`: has 8 points, the task says 9"):
        stewart.retime(planned["result"], task)
    task = json.loads(planned["task"].read_text())
    task["limits"]["f_max"] = -1.0
    with pytest.raises(stewart.TaskError, match="f_max"):
        stewart.retime(planned["result"], task)


def test_no_timing_within_the_limits(planned):
    """A force limit that holds the platform at rest at the start and the goal (so the task
    loads) but not at some pose on the path: no timing exists, and the message names a
    leg limit. Which one depends on the path: the message names the pair of rows where
    the set of feasible accelerations became empty, and rows the force limit squeezed
    can be two acceleration rows there (seen after the default refinement changed). With
    the task's own force limit the same path has a timing, so the force limit is what
    breaks it."""
    robot = stewart.Robot.from_file(NO_SPIN)
    x = planned["result"].x
    rest = np.zeros_like(x)
    static = np.abs(robot.inverse_dynamics(x, rest, rest).forces).max(axis=1)
    ends, path = max(static[0], static[-1]), static.max()
    assert path > ends + 10.0, (ends, path)  # the path passes poses that need more force
    task = json.loads(planned["task"].read_text())
    stewart.retime(planned["result"], task, grid=200)  # has a timing
    task["limits"]["f_max"] = 0.5 * (ends + path)
    with pytest.raises(
        stewart.RetimeError, match=r"no timing.*(f_max|lddot_max|ldot_max) of leg"
    ):
        stewart.retime(planned["result"], task, grid=200)


def test_gil_released_while_retiming(planned):
    """While a re-timing runs in one thread, another Python thread keeps running (the same
    ratio test as test_gil_released_while_planning: half the solve's duration is far above
    scheduler pauses and far below the pause a held GIL gives, the whole solve)."""
    span = {}
    started = threading.Event()

    def worker():
        started.set()
        span["start"] = time.perf_counter()
        # A fine grid so that the solve lasts long enough to tell.
        stewart.retime(planned["result"], planned["task"], grid=20000)
        span["end"] = time.perf_counter()

    thread = threading.Thread(target=worker)
    thread.start()
    started.wait()
    ticks = []
    while thread.is_alive():
        ticks.append(time.perf_counter())
    thread.join()
    start, end = span["start"], span["end"]
    during = [start] + [t for t in ticks if start < t < end] + [end]
    longest_pause = float(np.diff(during).max())
    assert end - start > 0.05, "re-timing too short to tell"
    assert longest_pause < 0.5 * (end - start), (longest_pause, end - start)


def test_jerk_limit_on_a_path_with_a_narrow_timing_band(planned):
    """The fixture's path has no timing under the jerk solve's extra 0.2 % tightening (it
    raised "no timing of this path exists" for every J); the solve then falls back to the
    plain margin and the result is feasible, slower than the bang-bang optimum, and its
    rows keep the jerk limit."""
    bang = stewart.retime(planned["result"], planned["task"])
    r = stewart.retime(planned["result"], planned["task"], jerk=20.0)
    assert r.feasible
    assert r.summary["t_f"] >= bang.summary["t_f"]
    jerk = np.abs(np.diff(r.accelerations, axis=0) / np.diff(r.t)[:, None])
    # The re-timing checks the same finite differences of its rows against J (and slows
    # down until they pass); 1e-9 relative is rounding of the division only.
    assert jerk.max() <= 20.0 * (1 + 1e-9), jerk.max()
    assert r.summary["timing"]["jerk"]["limit"] == 20.0


def test_ctrl_c_during_a_retime_raises_at_once_and_the_next_one_works(planned):
    """SIGINT during `retime()` raises KeyboardInterrupt within a signal poll: the solve
    runs without the GIL on a thread of its own (where it finishes, its result dropped),
    so only the binding's polling can answer it before the solve ends."""
    import os
    import signal

    # A jerk-limited solve of a few seconds (its conic steps cannot be cut short).
    kwargs = {"grid": 600, "jerk": 20.0}
    start = time.monotonic()
    stewart.retime(planned["result"], planned["task"], **kwargs)
    full = time.monotonic() - start
    assert full > 1.0, f"solve too short to tell ({full:.2f} s)"
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            stewart.retime(planned["result"], planned["task"], **kwargs)
    finally:
        timer.cancel()
    waited = time.monotonic() - start
    # Not a speed goal: without the polling the interrupt is seen only after the whole
    # solve (`full`); with it, one 50 ms poll after the signal at 0.2 s. Half the solve
    # tells the two apart on a loaded machine.
    assert waited < 0.5 * full, f"retime() returned {waited:.2f} s after Ctrl-C ({full:.2f} s solve)"
    again = stewart.retime(planned["result"], planned["task"], grid=200)
    assert again.feasible
