"""``plan_many``: the same plans, bit for bit, serially, on threads, on processes and on a
Dask cluster; a bad task reports its index and error and loses no other; ``PlanResult``
pickles."""

import concurrent.futures
import copy
import json
import multiprocessing
import pickle

import numpy as np
import pytest

import stewart
from pyhelpers import REPO, ci_task

# A few tasks that plan in a fraction of a second (the CI budget, and a refinement of 200
# evaluations a run instead of 3000), on both shipped robots, with a bad one in the middle
# (index 2); a relative robot path (index 4) is resolved by the caller.
BAD = 2
FAST = {"refine": {"evaluations": 200}}


def fast(name: str, **overrides) -> dict:
    return ci_task(name, **{**FAST, **overrides})


def tasks() -> list:
    bad = fast("force-constant")
    bad["limits"] = {**bad["limits"], "f_max": "big"}
    relative = fast("force-varied", seed=9)
    relative["robot"] = "data/robots/chapter.json"  # relative to REPO, the tests' cwd
    return [fast("force-constant"), fast("hexapod-tilt"), bad, fast("mixed-0.3"), relative]


SEEDS = [3, None, 4, 5, None]


def comparable(summary: dict) -> dict:
    """The summary less its wall times."""
    s = json.loads(json.dumps(summary))
    del s["optimizer"]["wall_time_s"]
    if "refine" in s:
        del s["refine"]["wall_time_s"]
    return s


@pytest.fixture(scope="module")
def cwd_repo():
    """Relative paths of the tasks are relative to the repository root."""
    mp = pytest.MonkeyPatch()
    mp.chdir(REPO)
    yield
    mp.undo()


@pytest.fixture(scope="module")
def serial(cwd_repo):
    """``plan()`` one task after the other: the reference."""
    out = []
    for task, seed in zip(tasks(), SEEDS):
        try:
            out.append(stewart.plan(task, seed=seed, threads=1))
        except stewart.TaskError as e:
            out.append(e)
    return out


def assert_same(results, reference):
    assert len(results) == len(reference)
    for i, (got, want) in enumerate(zip(results, reference)):
        if i == BAD:
            assert isinstance(want, stewart.TaskError)
            assert got == stewart.PlanFailure(BAD, "TaskError", str(want)), got
            assert "limits.f_max" in got.message
            assert str(got).startswith("task 2: TaskError: ")
            continue
        assert isinstance(got, stewart.PlanResult), (i, got)
        np.testing.assert_array_equal(got.trajectory, want.trajectory)
        np.testing.assert_array_equal(got.forces, want.forces)
        assert got.summary["cost"] == want.summary["cost"]
        assert comparable(got.summary) == comparable(want.summary)
        assert got.decision == want.decision and got.history == want.history
        assert got.feasible == want.feasible


def test_serial_plan_many_is_plan_per_task(serial):
    assert_same(stewart.plan_many(tasks(), seed=SEEDS, threads=1), serial)
    # Per-task seeds were applied (task 0 planned with seed 3, task 1 with its own).
    assert serial[0].summary["seed"] == 3 and serial[1].summary["seed"] == tasks()[1]["seed"]


def test_thread_pool(serial):
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        assert_same(stewart.plan_many(tasks(), pool, seed=SEEDS, threads=1), serial)


def test_process_pool_in_another_directory(serial, tmp_path):
    """Spawned processes (the function and the results pickle), each working in another
    directory: the relative robot path was made absolute before the task was sent."""
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(
        max_workers=2, mp_context=ctx, initializer=_chdir, initargs=(str(tmp_path),)
    ) as pool:
        assert_same(stewart.plan_many(tasks(), pool, seed=SEEDS, threads=1), serial)


def _chdir(path: str) -> None:
    import os

    os.chdir(path)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as client:
        yield client


def test_dask_local_cluster(serial, dask_client):
    assert len(dask_client.scheduler_info()["workers"]) == 2
    assert_same(stewart.plan_many(tasks(), dask_client, seed=SEEDS, threads=1), serial)


def test_failures_of_every_kind_keep_their_index(cwd_repo):
    """A missing file, a value JSON cannot hold (for a process pool: one pickle cannot
    carry), a task that is no task; the good task after them still plans."""
    bad = [
        "no/such/task.json",
        fast("force-constant", optimizer={"particles": lambda: 1}),
        42,
        fast("force-varied"),
    ]
    serial = stewart.plan_many(bad, threads=1)
    assert [type(r).__name__ for r in serial] == ["PlanFailure"] * 3 + ["PlanResult"]
    assert [r.index for r in serial[:3]] == [0, 1, 2]
    assert serial[0].error_type == "FileNotFoundError" and "no/such/task.json" in serial[0].message
    assert serial[1].error_type == "TypeError"
    assert serial[2].error_type == "TypeError" and "int" in serial[2].message
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        remote = stewart.plan_many(bad, pool, threads=1)
    assert [r.index for r in remote[:3]] == [0, 1, 2]
    assert remote[0] == serial[0] and remote[2] == serial[2]
    # The pickler's error, whose class depends on the Python version.
    assert remote[1].error_type in ("PicklingError", "AttributeError"), remote[1]
    np.testing.assert_array_equal(remote[3].trajectory, serial[3].trajectory)


def test_seed_and_threads_arguments():
    task = fast("force-varied")
    with pytest.raises(ValueError, match="2 seeds for 1 tasks"):
        stewart.plan_many([task], seed=[1, 2])
    with pytest.raises(ValueError, match="threads"):
        stewart.plan_many([task], threads=0)
    assert stewart.plan_many([]) == []
    # One integer (numpy's too) seeds every task; a generator of tasks is fine.
    (result,) = stewart.plan_many((t for t in [task]), seed=np.int64(21), threads=1)
    assert result.summary["seed"] == 21


def test_plan_result_pickles_bit_for_bit(serial):
    result = serial[1]
    names = ["trajectory", "t", "x", "xd", "xdd", "lengths", "rates", "accelerations",
             "forces", "detj"]
    copies = [pickle.loads(pickle.dumps(result, protocol=p))
              for p in range(pickle.HIGHEST_PROTOCOL + 1)]
    copies += [copy.copy(result), copy.deepcopy(result)]
    for back in copies:
        assert type(back) is stewart.PlanResult
        for name in names:
            a, b = getattr(back, name), getattr(result, name)
            assert a.dtype == b.dtype == np.float64 and a.shape == b.shape, name
            np.testing.assert_array_equal(a, b)
        assert back.summary == result.summary and back.columns == result.columns
        assert back.decision == result.decision and back.history == result.history
        assert back.feasible is result.feasible and repr(back) == repr(result)
    # The blocks are rebuilt from the trajectory: columns 1..6 are x.
    np.testing.assert_array_equal(copies[0].x, result.trajectory[:, 1:7])


def test_plan_result_state_is_checked(serial):
    r = serial[0]
    with pytest.raises(ValueError, match=r"expected shape \(M, 44\)"):
        stewart.PlanResult(r.trajectory[:, :10], r.summary, r.decision, r.history)
    with pytest.raises(TypeError, match="summary: must be a dict"):
        stewart.PlanResult(r.trajectory, [], r.decision, r.history)
    with pytest.raises(ValueError, match="feasible"):
        stewart.PlanResult(r.trajectory, {}, r.decision, r.history)
    # A Fortran-ordered copy reads in logical order.
    f = stewart.PlanResult(np.asfortranarray(r.trajectory), r.summary, r.decision, r.history)
    np.testing.assert_array_equal(f.trajectory, r.trajectory)
    np.testing.assert_array_equal(f.detj, r.detj)
