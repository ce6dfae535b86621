"""Reference numbers for docs/pso.md: pyswarms GlobalBestPSO at the budget of
pso_compare.rs (40 particles x 350 iterations) with the SPSO-2011
coefficients (w = 1/(2 ln 2), c1 = c2 = 0.5 + ln 2) and the same bounds
(sphere and Rastrigin +-5.12, Rosenbrock +-5), pyswarms' defaults otherwise
(periodic bound handling, no velocity clamp). Not run by CI.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pyswarms numpy
    /tmp/venv/bin/python crates/pso/examples/pyswarms_compare.py [SEEDS [FIRST_SEED]]
"""

import logging
import sys
import time

import numpy as np
import pyswarms as ps

logging.disable(logging.CRITICAL)
W = 1 / (2 * np.log(2))
C = 0.5 + np.log(2)


def sphere(x):
    return (x**2).sum(axis=1)


def rosenbrock(x):
    return (100 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1 - x[:, :-1]) ** 2).sum(axis=1)


def rastrigin(x):
    return 10 * x.shape[1] + (x**2 - 10 * np.cos(2 * np.pi * x)).sum(axis=1)


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    first = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    cells, total, iters = [], 0.0, 0
    for d in (12, 30):
        for f, hw in ((sphere, 5.12), (rosenbrock, 5.0), (rastrigin, 5.12)):
            costs = []
            for s in range(first, first + seeds):
                np.random.seed(s)
                opt = ps.single.GlobalBestPSO(
                    n_particles=40,
                    dimensions=d,
                    options={"c1": C, "c2": C, "w": W},
                    bounds=(-hw * np.ones(d), hw * np.ones(d)),
                )
                t0 = time.perf_counter()
                cost, _ = opt.optimize(f, iters=350, verbose=False)
                total += time.perf_counter() - t0
                iters += 350
                costs.append(cost)
            cells.append(f"{np.median(costs):.4g} / {max(costs):.4g}")
    print("| pyswarms GlobalBestPSO | " + " | ".join(cells) + f" | {1e6 * total / iters:.0f} |")


if __name__ == "__main__":
    main()
