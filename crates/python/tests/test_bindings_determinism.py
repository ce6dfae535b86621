"""Same seed, same plan, whatever the thread count; the GIL is released while planning."""

import json
import threading
import time

import numpy as np
import pytest

import stewart
from pyhelpers import ci_task


def comparable(summary: dict) -> dict:
    s = json.loads(json.dumps(summary))
    del s["optimizer"]["wall_time_s"]
    if "refine" in s:  # the refinement stage times itself too
        del s["refine"]["wall_time_s"]
    return s


def test_same_seed_same_plan_for_any_thread_count():
    task = ci_task("force-varied")
    runs = [stewart.plan(task, seed=11, threads=n) for n in (1, 2, 3)]
    runs.append(stewart.plan(task, seed=11))  # rayon's global pool
    for other in runs[1:]:
        np.testing.assert_array_equal(other.trajectory, runs[0].trajectory)
        assert comparable(other.summary) == comparable(runs[0].summary)
        assert other.decision == runs[0].decision
    # The seed is used: another seed searches differently.
    different = stewart.plan(task, seed=12, threads=1)
    assert different.decision != runs[0].decision
    assert runs[0].summary["seed"] == 11 and different.summary["seed"] == 12
    # Without `seed` the task's own seed applies.
    assert stewart.plan(task, threads=1).summary["seed"] == task["seed"]


def test_threads_do_not_change_the_global_pool():
    """A private pool per call: asking for 1 thread, then for the default, still works
    (a process-wide pool could only be set once)."""
    task = ci_task("force-constant")
    a = stewart.plan(task, threads=1)
    b = stewart.plan(task)
    c = stewart.plan(task, threads=2)
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    np.testing.assert_array_equal(a.trajectory, c.trajectory)


def test_gil_released_while_planning():
    """While a plan runs in one thread, another Python thread keeps running.

    The main thread ticks a clock while the plan runs; holding the GIL would stop it for
    the whole plan. The check is a ratio (longest pause over plan duration), so a loaded
    machine slows both sides alike: half the plan's duration is far above the scheduler's
    pauses (milliseconds) and far below the pause a held GIL gives (the whole plan)."""
    task = ci_task("force-varied", optimizer={"particles": 20, "max_iterations": 120})
    started = threading.Event()
    span = {}

    def worker():
        started.set()
        span["start"] = time.perf_counter()
        stewart.plan(task, threads=1)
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
    assert end - start > 0.05, "plan too short to tell"
    assert longest_pause < 0.5 * (end - start), (longest_pause, end - start)


def test_ctrl_c_stops_a_running_plan_and_the_next_plan_still_works():
    """SIGINT during `plan()` raises KeyboardInterrupt promptly (the plan runs without the
    GIL, so only the binding's signal polling can answer it), and the module is usable
    after it."""
    import os
    import signal

    # About 2.4 million evaluations: minutes of planning if the interrupt were ignored.
    task = ci_task("force-constant", optimizer={"particles": 80, "max_iterations": 30000, "stall": None})
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            stewart.plan(task, threads=1)
    finally:
        timer.cancel()
    waited = time.monotonic() - start
    # Not a speed goal: the uninterrupted call takes minutes, so 30 s only tells "stopped
    # early" from "ran to the end" with a wide margin for a loaded machine (the answer
    # comes within one 50 ms poll plus one swarm iteration, about 10 ms here).
    assert waited < 30.0, f"plan() ran {waited:.1f} s after Ctrl-C"
    again = stewart.plan(ci_task("force-constant"), threads=1)
    assert again.feasible
