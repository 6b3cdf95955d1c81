"""The torque objective's cost: the seed's 21-DOF solve with the torque objective against the displacement one.

Both solve the seed example (santos21 from the all-zero posture toward (41, -55, 32) cm, minimum-jerk
path, 43 instants, 8 B-spline coefficients with zero end velocities, interior point) in one process,
each once before the timed repeats (imports, compiled kernels, caches); the figures are the medians
of ``--repeat`` solves, wall-clock and this thread's CPU time (on a shared machine the wall-clock
figures carry the other processes' load, the CPU times hardly), with the iteration and objective
evaluation counts, the objective values and their ratio. The torque
objective is solved as configured (its Hessian afresh at every ``hessian_every``-th iteration, 8)
and with a fresh Hessian at every iteration (``hessian_every=1``); each line counts the Hessians
computed. It also times, at the 43 instants of the torque solution, one evaluation of the compiled
Newton-Euler kernel (torques; torques with the gradient of ``sum_i w_i tau_i``) against Pinocchio's
(RNEA, one call per instant; computeRNEADerivatives contracted with w), and one exact Hessian of the
torque term in the design variables (Pinocchio's Jacobians included) with its parts (CPU ms). ``--load-effect`` also times
the solves of ``+experiment=load_effect``'s 12 jobs (each once before its timed solve).

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dynamics.py [--repeat 3] [--n-time 43] [--load-effect]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import itertools  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from typing import Callable  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.registry import REGISTRY  # noqa: E402
from motionpred.framework.run.pipeline import run  # noqa: E402
from motionpred.framework.solve_strategy import SolveStrategy  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402
from motionpred.plugins.objectives.torque import Torque  # noqa: E402


def solve_seconds(overrides: list[str], repeat: int) -> tuple[float, float, object]:
    """The median solve time (s) of ``repeat`` runs after a first, wall-clock and this thread's CPU time, and the
    last run. The CPU time counts the solve alone, not the time other processes on a loaded machine take."""
    config = composed_config(overrides + ["plots=false"])
    spent: list[float] = []
    solve = SolveStrategy.solve

    def timed(strategy: SolveStrategy, *args: object, **kwargs: object) -> object:
        began = time.thread_time()
        try:
            return solve(strategy, *args, **kwargs)  # type: ignore[arg-type]
        finally:
            spent.append(time.thread_time() - began)

    SolveStrategy.solve = timed  # type: ignore[method-assign,assignment]
    try:
        run(config)
        times, cpu, solved = [], [], None
        for _ in range(repeat):
            spent.clear()
            solved = run(config)
            times.append(solved.result.solve_seconds)
            cpu.append(sum(spent))
    finally:
        SolveStrategy.solve = solve  # type: ignore[method-assign]
    return statistics.median(times), statistics.median(cpu), solved


def counted_hessians(overrides: list[str]) -> int:
    """How many Hessians of the torque term one solve of ``overrides`` computes."""
    calls = []
    hessian = Torque.hessian

    def counting(term: Torque, samples: object) -> object:
        calls.append(1)
        return hessian(term, samples)

    Torque.hessian = counting  # type: ignore[method-assign]
    try:
        run(composed_config(overrides + ["plots=false"]))
    finally:
        Torque.hessian = hessian  # type: ignore[method-assign]
    return len(calls)


def milliseconds(call: Callable[[], object], count: int) -> float:
    """The mean CPU time of this thread over ``count`` calls, ms."""
    began = time.thread_time()
    for _ in range(count):
        call()
    return 1000 * (time.thread_time() - began) / count


def contracted_pinocchio(dynamics, q: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The weighted gradient (T, 3, n) from Pinocchio's full derivatives, as a URDF model takes it."""
    jacobian = dynamics.derivatives(q[0], q[1], q[2]).jacobian
    return np.einsum("ti,tikl->tkl", weights, jacobian)


def load_effect_seconds() -> list[tuple[str, float, int]]:
    """Each job of ``+experiment=load_effect``: its overrides, solve time (s, after a first solve) and iterations."""
    rows = []
    for mass, reach in itertools.product((0, 2, 5, 10), ("seed_066", "ahead_080", "ahead_110")):
        overrides = ["+experiment=load_effect", f"load.mass_kg={mass}", f"reach={reach}"]
        seconds, _, solved = solve_seconds(overrides, 1)
        rows.append((f"load.mass_kg={mass} reach={reach}", seconds, solved.result.iterations))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--n-time", type=int, default=43)
    parser.add_argument("--load-effect", action="store_true", help="also time the load study's 12 solves")
    args = parser.parse_args()
    common = [f"n_time={args.n_time}"]
    displacement, displacement_cpu, moved = solve_seconds(common + ["objective=[displacement]"], args.repeat)
    torque, torque_cpu, solved = solve_seconds(common + ["objective=[torque]"], args.repeat)
    every = common + ["objective=[torque]", "objective.torque.hessian_every=1"]
    fresh, fresh_cpu, freshly = solve_seconds(every, args.repeat)
    problem = solved.problem
    z = solved.result.z
    q = problem.samples(z).q
    dynamics = problem.context.dynamics
    weights = 2.0 * dynamics.torques(q[0], q[1], q[2]) / dynamics.strength**2
    count = 50
    kernel_torques = milliseconds(lambda: dynamics.torques(q[0], q[1], q[2]), count)
    pin_torques = milliseconds(lambda: dynamics.pinocchio_torques(q[0], q[1], q[2]), count)
    kernel_gradient = milliseconds(lambda: dynamics.weighted_gradient(q[0], q[1], q[2], weights), count)
    pin_gradient = milliseconds(lambda: contracted_pinocchio(dynamics, q, weights), count)
    exact = [REGISTRY.create("objective", {"name": "torque", "hessian_every": 1})]

    def exact_hessian() -> np.ndarray:
        dynamics._sampled = None  # the torques' Jacobians afresh too, as at a new iterate
        return problem.objective_hessian(z, exact)

    hessian = milliseconds(exact_hessian, count)
    shifted = milliseconds(lambda: dynamics.shifted_gradients(q[0], q[1], q[2], weights, Torque.STEP), count)
    jacobians = milliseconds(lambda: dynamics.derivatives(q[0], q[1], q[2]), count)
    masses = milliseconds(lambda: dynamics.mass_matrices(np.concatenate([q[0], q[0]])), count)
    print(f"seed 21-DOF example, {args.n_time} instants, median of {args.repeat} solves after a first (wall / CPU):")
    lagged = counted_hessians(common + ["objective=[torque]"])
    rows = (
        ("displacement objective ", displacement, displacement_cpu, moved, ""),
        ("torque objective       ", torque, torque_cpu, solved, f", {lagged} Hessians"),
        ("torque, hessian_every=1", fresh, fresh_cpu, freshly, f", {counted_hessians(every)} Hessians"),
    )
    for label, wall, cpu, result, extra in rows:
        print(
            f"  {label} {1000 * wall:9.1f} / {1000 * cpu:7.1f} ms  {result.result.iterations:5d} iterations"
            f"  {result.result.evaluations:5d} evaluations  (objective {result.result.objective:.10g}{extra})"
        )
    print(
        f"  ratio torque / displacement: wall {torque / displacement:.1f}, CPU {torque_cpu / displacement_cpu:.1f}"
        f" (hessian_every=1: {fresh / displacement:.1f}, {fresh_cpu / displacement_cpu:.1f})"
    )
    print(f"per evaluation at the {args.n_time} instants of the torque solution, CPU ms (compiled kernel / Pinocchio):")
    print(f"  torques                                  {kernel_torques:7.3f} / {pin_torques:7.3f}")
    print(f"  torques and gradient of w . tau          {kernel_gradient:7.3f} / {pin_gradient:7.3f}")
    print(f"  one exact Hessian of the torque term in z: {hessian:7.2f}, of it:")
    print(f"    the n + 1 gradients an instant (compiled, one call)  {shifted:7.2f}")
    print(f"    Pinocchio's derivatives (the Gauss-Newton part)      {jacobians:7.2f}")
    print(f"    Pinocchio's mass matrices (2 T, the q'-q' block)     {masses:7.2f}")
    print(f"    the rest (assembly, pull-back to z)                  {hessian - shifted - jacobians - masses:7.2f}")
    if args.load_effect:
        rows = load_effect_seconds()
        print("+experiment=load_effect, each solve after a first:")
        for name, seconds, iterations in rows:
            print(f"  {name:34s} {1000 * seconds:9.1f} ms  {iterations:5d} iterations")
        print(f"  mean {1000 * statistics.mean(row[1] for row in rows):.1f} ms per run")


if __name__ == "__main__":
    main()
