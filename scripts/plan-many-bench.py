#!/usr/bin/env python3
"""Throughput of ``stewart.plan_many`` on a Dask ``LocalCluster`` of 1 and of 2 workers.

    python3 scripts/plan-many-bench.py [--task data/tasks/force-constant.json] [--tasks 20]
                                       [--runs 3] [--workers 2]

Plans ``--tasks`` variants of one shipped task (the task with seeds 1..N) with one thread
per plan (``threads=1``) on a cluster of 1 worker and on one of ``--workers`` workers
(``processes=True``, ``threads_per_worker=1``), ``--runs`` times each, alternating, and
prints the wall time and the throughput of each run, the load average before it (other
work on the machine slows a run), the median throughputs and their ratio. The clusters are
started, and every worker has imported ``stewart`` and planned once, before the clock
starts. Every run's results are checked against the first run's, bit for bit. Needs
``pip install ./crates/python 'dask[distributed]'``; run from the repository root.
"""

import argparse
import logging
import os
import statistics
import sys
import time

import numpy as np

import stewart


def warm_up() -> str:
    """Import the package (and its native module) in a worker before timing."""
    import stewart  # noqa: F401

    return str(os.getpid())


def run(client, tasks, seeds):
    t0 = time.perf_counter()
    results = stewart.plan_many(tasks, client, seed=seeds, threads=1)
    return time.perf_counter() - t0, results


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="data/tasks/force-constant.json")
    ap.add_argument("--tasks", type=int, default=20)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.WARNING)  # no per-worker INFO lines

    tasks = [args.task] * args.tasks
    seeds = list(range(1, args.tasks + 1))
    clusters = {}
    for n in (1, args.workers):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.WARNING,
        )
        client = Client(cluster)
        client.run(warm_up)
        # One plan per worker so that file caches and lazy statics are warm too.
        stewart.plan_many(tasks[:n], client, seed=seeds[:n], threads=1)
        clusters[n] = (cluster, client)
    print(f"{args.tasks} plans of {args.task} (seeds 1..{args.tasks}), threads=1 per plan, "
          f"{os.cpu_count()} cores")
    throughput = {n: [] for n in clusters}
    reference = None
    for r in range(args.runs):
        for n, (_, client) in clusters.items():
            load = os.getloadavg()
            wall, results = run(client, tasks, seeds)
            failed = [x for x in results if isinstance(x, stewart.PlanFailure)]
            if failed:
                print("failures:", *failed, sep="\n  ", file=sys.stderr)
                return 1
            if reference is None:
                reference = results
            for a, b in zip(results, reference):
                assert np.array_equal(a.trajectory, b.trajectory), "results differ between runs"
            throughput[n].append(args.tasks / wall)
            print(f"run {r + 1}, {n} worker(s): {wall:6.2f} s, {args.tasks / wall:5.2f} plans/s "
                  f"(load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f})")
    med = {n: statistics.median(v) for n, v in throughput.items()}
    one, many = med[1], med[args.workers]
    print(f"median: 1 worker {one:.2f} plans/s, {args.workers} workers {many:.2f} plans/s, "
          f"ratio {many / one:.2f}x")
    for cluster, client in clusters.values():
        client.close()
        cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
