"""``plan_many``: plan a list of tasks, serially or on any ``concurrent.futures.Executor``
(a ``ThreadPoolExecutor``, a ``ProcessPoolExecutor``, a ``dask.distributed.Client``).

What goes to a worker is plain data: the module-level function :func:`_plan_one`, the
task (a path string made absolute here, or the task dict, its robot path made absolute
too), the seed and the thread count. What comes back is a :class:`PlanResult` (it
pickles) or a :class:`PlanFailure` (a small dataclass), never an exception, so one bad task
cannot take the others with it.
"""

from __future__ import annotations

import operator
import os
from collections.abc import Iterable, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass
from typing import Any, Optional, Union

from ._stewart import PlanResult, plan

__all__ = ["PlanFailure", "plan_many"]

Task = Union[str, "os.PathLike[str]", "dict[str, Any]"]
"""What :func:`stewart.plan` takes: a task file path or a dict with the task file's keys."""

Outcome = Union[PlanResult, "PlanFailure"]
"""One entry of :func:`plan_many`'s result."""


@dataclass(frozen=True)
class PlanFailure:
    """The entry of :func:`plan_many`'s result for a task that gave no plan.

    ``index`` is the task's position in the input list (0-based), ``error_type`` the name
    of the exception's class (``"TaskError"``, ``"RobotError"``, ``"FileNotFoundError"``,
    ``"TypeError"``, or the executor's own, e.g. ``"BrokenProcessPool"`` or
    ``"KilledWorker"`` when a worker died), ``message`` its text (for a ``TaskError`` it
    names the field, as :func:`stewart.plan`'s does)."""

    index: int
    error_type: str
    message: str

    def __str__(self) -> str:
        return f"task {self.index}: {self.error_type}: {self.message}"


def _failure(index: int, error: BaseException) -> PlanFailure:
    return PlanFailure(index, type(error).__name__, str(error))


def _plan_one(
    index: int, task: Any, seed: Optional[int], threads: Optional[int]
) -> Outcome:
    """One task's plan, or its failure: the function that executors run.

    Module-level (pickled by reference, ``stewart._batch._plan_one``) and on plain data.
    Anything the planner raises becomes a :class:`PlanFailure`, a Rust panic too (pyo3's
    ``PanicException`` is a ``BaseException``); Ctrl-C and ``SystemExit`` propagate."""
    try:
        return plan(task, seed=seed, threads=threads)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: BLE001 (a panic is one task's failure, too)
        return _failure(index, e)


def _portable(task: Any) -> Any:
    """The task as a worker in another directory reads it as this process would: a path
    made absolute; a dict whose ``robot`` is a path, copied with that path made absolute
    (a dict's robot path is relative to the current directory). Anything else as it is
    (``plan`` then raises its ``TypeError`` in the worker)."""
    if isinstance(task, (str, os.PathLike)):
        return os.path.abspath(os.fspath(task))
    if isinstance(task, dict) and isinstance(task.get("robot"), str):
        return {**task, "robot": os.path.abspath(task["robot"])}
    return task


def _seeds(seed: Union[None, int, Sequence[Optional[int]]], n: int) -> list[Optional[int]]:
    """One seed per task: ``None`` or one integer (numpy's too) for all, or one each."""
    if seed is None or hasattr(seed, "__index__"):
        return [None if seed is None else operator.index(seed)] * n
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed: {len(seeds)} seeds for {n} tasks; give one per task or one int")
    return seeds


def plan_many(
    tasks: Iterable[Task],
    executor: Optional[Executor] = None,
    *,
    seed: Union[None, int, Sequence[Optional[int]]] = None,
    threads: Optional[int] = None,
) -> list[Outcome]:
    """Plan every task; the results in input order.

    ``tasks``: what :func:`stewart.plan` takes, each a task file path or a task dict
    (relative paths, of a task file or of a dict's ``robot``, are made absolute here, so a
    worker with another current directory reads the same files; on a cluster without a
    shared file system give dicts with a robot dict). ``executor``: ``None`` plans one task
    after the other in this process (Ctrl-C stops the running plan, as for ``plan``);
    otherwise any ``concurrent.futures.Executor`` (``submit`` returning futures), a
    ``dask.distributed.Client`` included. ``seed``: ``None`` (each task's own), one int for
    all, or one seed (or ``None``) per task. ``threads``: as for ``plan``; with an executor
    that runs plans side by side give ``threads=1`` (one core per plan). Results do not
    depend on the executor or on ``threads``: each is what ``plan(task, seed=...)`` gives,
    bit for bit.

    Returns a list as long as ``tasks``: a :class:`PlanResult` for each task that planned
    (feasible or not: see ``.feasible``), a :class:`PlanFailure` ``(index, error_type,
    message)`` for each that raised, so one bad task loses no other. Raises only for a bad
    ``seed`` or ``threads`` argument, and ``KeyboardInterrupt`` (pending tasks are
    cancelled first)."""
    tasks = list(tasks)
    seeds = _seeds(seed, len(tasks))
    if threads is not None and threads < 1:
        raise ValueError("threads must be at least 1")
    prepared = [_portable_or_failure(i, t) for i, t in enumerate(tasks)]
    if executor is None:
        return [
            p if isinstance(p, PlanFailure) else _plan_one(i, p, s, threads)
            for i, (p, s) in enumerate(zip(prepared, seeds))
        ]
    pending: list[Union[Future[Outcome], PlanFailure]] = []
    try:
        for i, (task, s) in enumerate(zip(prepared, seeds)):
            if isinstance(task, PlanFailure):
                pending.append(task)
                continue
            try:
                pending.append(executor.submit(_plan_one, i, task, s, threads))
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as e:  # e.g. a task dict the executor cannot pickle
                pending.append(_failure(i, e))
        return [_collect(i, p) for i, p in enumerate(pending)]
    except BaseException:
        for p in pending:
            if not isinstance(p, PlanFailure):
                p.cancel()
        raise


def _portable_or_failure(index: int, task: Any) -> Any:
    try:
        return _portable(task)
    except Exception as e:  # os.fspath of a broken PathLike, ...
        return _failure(index, e)


def _collect(index: int, p: Union[Future[Outcome], PlanFailure]) -> Outcome:
    """A future's result; an error of the executor's own (a worker died, the result could
    not be unpickled) becomes this task's failure."""
    if isinstance(p, PlanFailure):
        return p
    try:
        return p.result()
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as e:
        return _failure(index, e)
