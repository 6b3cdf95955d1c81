"""Interior-point solve time against the number of B-spline coefficients, dense and banded factorization.

Problems: the seed 21-DOF example (default config) with ``trajectory.n_coeffs``
8, 12, 20 and 40 (4, 8, 16 and 36 free coefficients per joint: 84 to 756
design variables), and ``+experiment=natural`` (12 coefficients, a
non-quadratic objective). Each is solved by the lifted interior point
(:func:`motionpred.framework.numerics.interior_point.interior_point`, alone: no
retries or fallback) with the reduced matrix factored dense (LAPACK dpotrf)
and banded in the coefficient-major order (dpbtrf,
:mod:`motionpred.framework.numerics.banded`), the two alternating in the same
run after one warm-up solve each, so that load on a shared machine falls on
both alike. Printed per problem: design variables, band width, iterations, the
median and fastest solve in ms of each factorization, their ratio, the
factorization that ``factorization="auto"`` picks, and the largest difference
of the two optima in z; then each problem's time (the automatic choice) over the
seed example's.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_coefficients.py [--repeats 7]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.numerics.interior_point import interior_point  # noqa: E402
from motionpred.framework.numerics.lifted_problem import LiftedProblem  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

CASES = {
    "8 coefficients (seed)": ["trajectory.n_coeffs=8"],
    "12 coefficients": ["trajectory.n_coeffs=12"],
    "20 coefficients": ["trajectory.n_coeffs=20"],
    "40 coefficients": ["trajectory.n_coeffs=40"],
    "+experiment=natural (12)": ["+experiment=natural"],
}


def problem_of(overrides: list[str]):
    config = composed_config(overrides)
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def solve_seconds(problem, factorization: str) -> tuple[float, object]:
    """Seconds of one interior-point solve from the problem's start (the lifted problem built inside)."""
    began = time.perf_counter()
    outcome = interior_point(LiftedProblem(problem, factorization=factorization), problem.maps.z0)
    return time.perf_counter() - began, outcome


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print(
        f"{'problem':<26} {'N':>4} {'width':>5} {'iter':>4} {'dense ms':>15} {'banded ms':>15} "
        f"{'b/d':>5} {'auto':>6} {'max |dz|':>9}"
    )
    auto_times = {}
    for label, overrides in CASES.items():
        problem = problem_of(overrides)
        times: dict[str, list[float]] = {"dense": [], "banded": []}
        outcomes = {}
        for factorization in times:
            solve_seconds(problem, factorization)  # warm-up: compiles or loads the kernels
        for _ in range(args.repeats):
            for factorization in times:
                seconds, outcomes[factorization] = solve_seconds(problem, factorization)
                times[factorization].append(seconds)
        dense, band = (statistics.median(times[key]) for key in ("dense", "banded"))
        width = LiftedProblem(problem, factorization="banded").layout.width
        auto = "banded" if LiftedProblem(problem).layout is not None else "dense"
        auto_times[label] = statistics.median(times[auto])
        difference = float(np.abs(outcomes["dense"].z - outcomes["banded"].z).max())
        print(
            f"{label:<26} {problem.n_design:>4} {width:>5} {outcomes['banded'].iterations:>4} "
            f"{1e3 * dense:>7.1f} ({1e3 * min(times['dense']):>5.1f}) "
            f"{1e3 * band:>7.1f} ({1e3 * min(times['banded']):>5.1f}) {band / dense:>5.2f} {auto:>6} "
            f"{difference:>9.1e}"
        )
    seed = auto_times["8 coefficients (seed)"]
    print("median solve (the automatic factorization) over the seed example's:")
    for label, seconds in auto_times.items():
        print(f"  {label:<26} {seconds / seed:5.2f}x")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
