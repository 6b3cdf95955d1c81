"""The torque objective's cost: the seed's 21-DOF solve with the torque objective against the displacement one.

Both solve the seed example (santos21 from the all-zero posture toward (41, -55, 32) cm, minimum-jerk
path, 43 instants, 8 B-spline coefficients with zero end velocities, SQP) in one process, each once
before the timed repeats (imports, compiled kernels, caches); the figures are the medians of
``--repeat`` solves, with the iteration counts, and their ratio. It also times one evaluation of the
torques with their derivatives at the 43 instants (Pinocchio's RNEA and computeRNEADerivatives, one
call per instant) and one Hessian of the torque term in the design variables.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dynamics.py [--repeat 3] [--n-time 43]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from motionpred.framework.run.pipeline import run  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402


def solve_seconds(overrides: list[str], repeat: int) -> tuple[float, int, object]:
    """The median solve time (s) of ``repeat`` runs after a first, the last run's iterations and the run."""
    config = composed_config(overrides + ["plots=false"])
    run(config)
    times, solved = [], None
    for _ in range(repeat):
        solved = run(config)
        times.append(solved.result.solve_seconds)
    return statistics.median(times), solved.result.iterations, solved


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--n-time", type=int, default=43)
    args = parser.parse_args()
    common = [f"n_time={args.n_time}"]
    displacement, displacement_iterations, _ = solve_seconds(common + ["objective=[displacement]"], args.repeat)
    torque, torque_iterations, solved = solve_seconds(common + ["objective=[torque]"], args.repeat)
    problem = solved.problem
    samples = problem.samples(solved.result.z)
    dynamics = problem.context.dynamics
    count = 50
    began = time.perf_counter()
    for _ in range(count):
        dynamics.derivatives(samples.q[0], samples.q[1], samples.q[2])
    derivatives_ms = 1000 * (time.perf_counter() - began) / count
    began = time.perf_counter()
    for _ in range(count):
        problem.objective_hessian(solved.result.z)
    hessian_ms = 1000 * (time.perf_counter() - began) / count
    print(f"seed 21-DOF example, {args.n_time} instants, median of {args.repeat} solves after a first:")
    print(f"  displacement objective  {1000 * displacement:9.1f} ms  {displacement_iterations:5d} iterations")
    print(f"  torque objective        {1000 * torque:9.1f} ms  {torque_iterations:5d} iterations")
    print(f"  ratio torque / displacement: {torque / displacement:.1f}")
    print(f"  torques and derivatives at {args.n_time} instants: {derivatives_ms:.2f} ms")
    print(f"  Hessian of the torque term (exact_hessian: true; torques cached): {hessian_ms:.2f} ms")


if __name__ == "__main__":
    main()
