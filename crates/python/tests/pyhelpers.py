"""Helpers shared by the stewart Python package's tests (a module name of its own, so
that it cannot clash with another suite's ``conftest``)."""

import copy
import json
import pathlib
import subprocess

REPO = pathlib.Path(__file__).resolve().parents[3]
ROBOT = REPO / "data" / "robots" / "chapter.json"
TASKS = REPO / "data" / "tasks"

# A CI budget: enough for the optimiser to move (several iterations of a swarm), far below
# the chapter's 40 x 350 so that a plan takes milliseconds; 201 dense-check samples and
# 201 written rows keep the check fast and the trajectory arrays and CSVs small.
CI_OPTIMIZER = {"particles": 12, "max_iterations": 15}
CI_SAMPLES = 201
# The local stages a task file may enlarge (`force-varied`: 12 swarms, 24 basins of 6000
# evaluations, a 12000-evaluation polish, over 10 s a plan) are capped to a CI budget too; the
# stages still run, so the tests still see them.
CI_REFINE_EVALUATIONS = 300
CI_SEARCH_CAPS = {"starts": 2, "basins": 4, "polish": 300}


def ci_task(name: str, **overrides) -> dict:
    """The shipped task ``data/tasks/NAME.json`` as a dict with an absolute robot path and
    the CI budget (its swarm, samples, and any larger refinement or search it sets), then
    ``overrides`` (top-level keys)."""
    task = json.loads((TASKS / f"{name}.json").read_text())
    task["robot"] = str((TASKS / task["robot"]).resolve())
    task["optimizer"] = dict(CI_OPTIMIZER)
    task.setdefault("resolution", {})["check_samples"] = CI_SAMPLES
    task["resolution"]["output_samples"] = CI_SAMPLES
    if isinstance(task.get("refine"), dict) and "evaluations" in task["refine"]:
        task["refine"]["evaluations"] = min(task["refine"]["evaluations"], CI_REFINE_EVALUATIONS)
    for key, cap in CI_SEARCH_CAPS.items():
        if key in task.get("search", {}):
            task["search"][key] = min(task["search"][key], cap)
    task.update(copy.deepcopy(overrides))
    return task


def run_cli(binary: pathlib.Path, *args: str) -> subprocess.CompletedProcess:
    """Run the CLI, capturing its output."""
    return subprocess.run([str(binary), *args], capture_output=True, text=True, timeout=120)
