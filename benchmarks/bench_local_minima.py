"""How robust is the optimum of a configuration? Solves from its initial guess and from slightly perturbed copies.

The seed's 21-DOF example starts from the all-zero posture, a kinematic
singularity, and its problem has several local minima close together; which
one a solver reaches can change with a perturbation of the initial guess far
below any physical meaning. This script solves the configuration's problem
from its initial guess and from ``--starts`` copies perturbed by Gaussian noise
of each ``--scales`` (radians on the B-spline coefficients), and prints the
displacement, iterations, solve time and feasibility of each, then the distinct
optima found (within 0.05 of each other counts as the same).

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_local_minima.py [OVERRIDES ...] [--starts 4] [--scales 1e-8 1e-6 1e-4]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.solve_strategy import SolveStrategy  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

#: Optima closer than this (in the objective) count as one.
SAME_OPTIMUM = 0.05


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="config overrides, as for motionpred (default: the seed example)")
    parser.add_argument("--starts", type=int, default=4, help="perturbed starts per scale (default 4)")
    parser.add_argument(
        "--scales",
        type=float,
        nargs="+",
        default=[1e-8, 1e-6, 1e-4],
        help="standard deviations of the perturbations, rad (default 1e-8 1e-6 1e-4)",
    )
    parser.add_argument("--seed", type=int, default=1, help="seed of the perturbations (default 1)")
    args = parser.parse_args()
    config = composed_config(args.overrides)
    plugins = build_plugins(config)
    problem, _, _ = build_problem(config, plugins)
    strategy = SolveStrategy.from_config(config, plugins.solver)
    rng = np.random.default_rng(args.seed)
    starts = [("initial guess", 0.0, problem.maps.z0)]
    for scale in args.scales:
        starts += [
            (f"perturbed {k + 1}", scale, problem.maps.z0 + scale * rng.standard_normal(problem.n_design))
            for k in range(args.starts)
        ]
    print(
        f"config: {' '.join(args.overrides) or '(default)'}; {problem.n_design} design variables, "
        f"{problem.n_time} instants; solver {config['solver']['name']}"
    )
    print(f"{'start':<15} {'scale':>8} {'objective':>12} {'iterations':>10} {'solve s':>8}  feasible  attempts")
    found: list[tuple[float, str]] = []
    times = []
    for label, scale, start in starts:
        began = time.perf_counter()
        result = strategy.solve(problem, start)
        seconds = time.perf_counter() - began
        times.append(seconds)
        feasible = bool(result.success and problem.max_distance(result.z) ** 2 <= problem.eps * (1 + 1e-9))
        attempts = result.message.count("; then ") + 1  # the strategy's retries and fallback, if any ran
        print(
            f"{label:<15} {scale:>8.0e} {result.objective:>12.4f} {result.iterations:>10d} {seconds:>8.3f}  "
            f"{str(feasible):<8}  {attempts}"
        )
        if feasible and not any(abs(result.objective - value) <= SAME_OPTIMUM for value, _ in found):
            found.append((result.objective, label))
    best = min(value for value, _ in found) if found else float("nan")
    print(
        f"\n{len(found)} distinct feasible optima (within {SAME_OPTIMUM} counts as one), best {best:.4f}; "
        f"median solve {statistics.median(times):.3f} s"
    )
    for value, label in sorted(found):
        print(f"  {value:.4f}  ({100 * (value / best - 1):+.2f} %), first from: {label}")


if __name__ == "__main__":
    main()
