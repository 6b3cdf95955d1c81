"""Interior-point solve time against the number of B-spline coefficients, dense and banded factorization.

Problems: the seed 21-DOF example (default config) with ``trajectory.n_coeffs``
8, 12, 20 and 40 (4, 8, 16 and 36 free coefficients per joint: 84 to 756
design variables), and ``+experiment=natural`` (12 coefficients, a
non-quadratic objective). Each is solved by the lifted interior point
(:func:`motionpred.framework.numerics.interior_point.interior_point`, alone: no
retries or fallback) at its config's objective scale (the first of
``strategy.objective_scales``: 1 for the seed, 0.1 for natural), with the
reduced matrix factored dense (LAPACK dpotrf) and banded in the
coefficient-major order (dpbtrf, :mod:`motionpred.framework.numerics.banded`),
after one warm-up solve each; each round solves every case with each
factorization in turn, so that load on a shared machine falls on all alike.
Printed per problem: design variables, band width, objective scale, iterations,
the median and fastest solve in ms of each factorization, their ratio, the
factorization that ``factorization="auto"`` picks, and the largest difference
of the two optima in z; then each problem's median solve (the automatic choice)
over the seed example's, in wall and in CPU time (the process's own, less moved
by other work on the machine). With ``--split``, then per case the CPU time per
iteration of each part of a solve (assembly and factorization, the objective's
Hessian, kinematics, Cholesky, the Newton direction, the line search with the
objective's value and gradient), timed around each function.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_coefficients.py [--repeats 7] [--cases LABEL ...] [--split]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from typing import Callable, Iterator  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.numerics import interior_point as interior_point_module  # noqa: E402
from motionpred.framework.numerics.interior_point import _Solver, interior_point  # noqa: E402
from motionpred.framework.numerics.lifted_problem import LiftedProblem  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.solve_strategy import StrategySettings  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

SEED = "8 coefficients (seed)"
CASES = {
    SEED: ["trajectory.n_coeffs=8"],
    "12 coefficients": ["trajectory.n_coeffs=12"],
    "20 coefficients": ["trajectory.n_coeffs=20"],
    "40 coefficients": ["trajectory.n_coeffs=40"],
    "+experiment=natural (12)": ["+experiment=natural"],
}
FACTORIZATIONS = ("dense", "banded")
#: What ``--split`` times within a solve: (owner, function, label); indented labels lie within the one above.
SPLIT_PARTS = (
    (_Solver, "_factor", "assembly and factorization of the reduced matrix"),
    (LiftedProblem, "objective_hessian", "  objective Hessian (dense path)"),
    (LiftedProblem, "objective_hessian_band", "  objective Hessian (band path)"),
    (LiftedProblem, "joint_matrices", "  joint-space matrices (the hand Hessians contracted in the same pass)"),
    (LiftedProblem, "pull_back", "  pull-back to z (dense)"),
    (LiftedProblem, "pull_back_band", "  pull-back to z (band)"),
    (interior_point_module, "_dense_cholesky", "  Cholesky (dense, LAPACK dpotrf)"),
    (interior_point_module, "_band_cholesky", "  Cholesky (band, LAPACK dpbtrf)"),
    (_Solver, "_direction", "Newton direction (solves with the factor)"),
    (_Solver, "_line_search", "line search (trial points, second-order corrections)"),
    (LiftedProblem, "hand_jacobians", "  kinematics: hand and Jacobians"),
    (LiftedProblem, "objective", "  objective value and gradient"),
    (_Solver, "_error", "optimality error"),
)


def problem_of(overrides: list[str]):
    """The motion problem of a config and the config's (first) objective scale."""
    config = composed_config(overrides)
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem, StrategySettings.from_config(config).objective_scales[0]


def solve_seconds(problem, scale: float, factorization: str) -> tuple[float, float, object]:
    """Wall and CPU seconds of one interior-point solve from the problem's start (the lifted problem built
    inside), and its outcome."""
    wall, cpu = time.perf_counter(), time.process_time()
    outcome = interior_point(LiftedProblem(problem, scale, factorization=factorization), problem.maps.z0)
    return time.perf_counter() - wall, time.process_time() - cpu, outcome


def _timed(function: Callable, label: str, totals: dict[str, list[float]]) -> Callable:
    def timed(*args, **kwargs):
        began = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            totals[label][0] += time.process_time() - began
            totals[label][1] += 1

    return timed


@contextmanager
def timed_parts(totals: dict[str, list[float]]) -> Iterator[None]:
    """Within the block, every function of :data:`SPLIT_PARTS` adds its CPU seconds and calls to ``totals``."""
    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in SPLIT_PARTS]
    for (owner, name, original), (_, _, label) in zip(originals, SPLIT_PARTS):
        setattr(owner, name, _timed(original, label, totals))
    try:
        yield
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)


def print_split(label: str, problem, scale: float, repeats: int) -> None:
    """CPU time per iteration of the parts of a solve (the automatic factorization), over ``repeats`` solves."""
    totals: dict[str, list[float]] = defaultdict(lambda: [0.0, 0])
    iterations = 0
    began = time.process_time()
    with timed_parts(totals):
        for _ in range(repeats):
            iterations += interior_point(LiftedProblem(problem, scale), problem.maps.z0).iterations
    per = 1e6 / iterations
    print(
        f"{label}: {iterations // repeats} iterations, {1e3 * (time.process_time() - began) / repeats:.1f} ms CPU "
        f"per solve, {(time.process_time() - began) * per:.0f} us per iteration (timers included)"
    )
    for _, _, part in SPLIT_PARTS:
        if part in totals:
            seconds, calls = totals[part]
            print(f"  {part:<56} {seconds * per:7.1f} us/iteration {calls / iterations:5.2f} calls/iteration")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument(
        "--cases", nargs="+", default=list(CASES), metavar="LABEL", help="cases to run (default: all), by label"
    )
    parser.add_argument(
        "--split", action="store_true", help="then the CPU time per iteration of each part of a solve, per case"
    )
    args = parser.parse_args()
    unknown = [label for label in args.cases if label not in CASES]
    if unknown:
        parser.error(f"--cases: unknown {unknown}; accepted: {list(CASES)}")
    labels = [SEED, *(label for label in args.cases if label != SEED)]
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    problems = {label: problem_of(CASES[label]) for label in labels}
    wall: dict[tuple[str, str], list[float]] = {}
    cpu: dict[tuple[str, str], list[float]] = {}
    outcomes = {}
    for label, (problem, scale) in problems.items():
        for factorization in FACTORIZATIONS:
            solve_seconds(problem, scale, factorization)  # warm-up: compiles or loads the kernels
            wall[label, factorization], cpu[label, factorization] = [], []
    for _ in range(args.repeats):  # every case and factorization in turn, so that load falls on all alike
        for label, (problem, scale) in problems.items():
            for factorization in FACTORIZATIONS:
                seconds, cpu_seconds, outcomes[label, factorization] = solve_seconds(problem, scale, factorization)
                wall[label, factorization].append(seconds)
                cpu[label, factorization].append(cpu_seconds)
    print(
        f"{'problem':<26} {'N':>4} {'width':>5} {'scale':>5} {'iter':>4} {'dense ms':>15} {'banded ms':>15} "
        f"{'b/d':>5} {'auto':>6} {'max |dz|':>9}"
    )
    auto_of = {}
    for label, (problem, _) in problems.items():
        dense, band = (statistics.median(wall[label, key]) for key in FACTORIZATIONS)
        width = LiftedProblem(problem, factorization="banded").layout.width
        auto_of[label] = "banded" if LiftedProblem(problem).layout is not None else "dense"
        difference = float(np.abs(outcomes[label, "dense"].z - outcomes[label, "banded"].z).max())
        print(
            f"{label:<26} {problem.n_design:>4} {width:>5} {problems[label][1]:>5g} "
            f"{outcomes[label, 'banded'].iterations:>4} "
            f"{1e3 * dense:>7.1f} ({1e3 * min(wall[label, 'dense']):>5.1f}) "
            f"{1e3 * band:>7.1f} ({1e3 * min(wall[label, 'banded']):>5.1f}) {band / dense:>5.2f} "
            f"{auto_of[label]:>6} {difference:>9.1e}"
        )
    print("median solve (the automatic factorization) over the seed example's, wall and CPU time:")
    seed_wall, seed_cpu = (statistics.median(times[SEED, auto_of[SEED]]) for times in (wall, cpu))
    for label in problems:
        key = (label, auto_of[label])
        print(
            f"  {label:<26} {statistics.median(wall[key]) / seed_wall:5.2f}x wall "
            f"{statistics.median(cpu[key]) / seed_cpu:5.2f}x CPU"
        )
    if args.split:
        print("CPU time per iteration, by part (the automatic factorization):")
        for label, (problem, scale) in problems.items():
            print_split(label, problem, scale, args.repeats)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
