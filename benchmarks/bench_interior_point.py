"""The lifted interior point against the Gauss-Newton SQP and IPOPT: time, iterations, optimum and feasibility.

Problems: the seed 21-DOF example (default config: santos21, 43 instants,
84 design variables, eps = 1e-4 cm^2) from its initial guess and from 4
perturbed starts (:func:`motionpred.framework.solve_strategy.perturbed_starts`,
1e-4 rad, seed 1), and a few targets of ``+experiment=sweep_targets`` from
their initial guess. Methods: ``solver=gauss_newton_sqp`` and ``solver=interior_point``
(``strategy.objective_scales`` ``[1.0]``, the default, ``[0.1]`` and ``[1.0, 0.3]``) and,
where cyipopt is installed, ``solver=ipopt`` (IPOPT on the same lifted problem, objective
scales ``[1.0]`` and ``[0.1]``), each through the solve strategy as a run calls it
(retries and fallback included where they run: not for ipopt, which runs alone).

Time per solve: median of ``--repeats`` solves after one warm-up solve, so that
numba's compilation (or loading of its cache) is excluded. The compile time is
measured apart: the time of the first interior-point solve in a fresh process
with an empty cache folder, then in a second process that finds the cache.

``--grid`` instead solves all 27 targets of ``+experiment=sweep_targets`` once
each by the Gauss-Newton SQP and by the interior point at objective scales 0.1,
0.3 and 1 (each alone: no retries, fallback or path fit), and the best of 1 and
0.3 and of all three, and counts how often each ends within 1 % of the best that
any of them found.

``--hard`` instead solves the targets where the interior point at objective
scale 1 alone does not converge, once each by IPOPT and by the interior point
(alone) at objective scales 1 and 0.1: is the failure the problem's or the
solver's? (needs cyipopt)

``--base FOLDER`` instead times the seed solve (:func:`interior_point` alone, from
the initial guess) of this tree against the tree in ``FOLDER/motionpred``
(``git archive REV | tar -x -C FOLDER/motionpred``) in paired turns: two worker
processes, one per tree, take turns at ``--turns`` turns of ``--repeats`` solves
each, so that both meet the same load; printed are each tree's iterations,
evaluations and displacement, the medians of the turns' fastest CPU times and the
median (and quartiles) of the per-turn ratios, which on a shared machine move far
less than the times themselves.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_interior_point.py [--repeats 7] [--no-compile] [--grid | --hard]
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_interior_point.py --base FOLDER [--turns 24] [--repeats 3]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import itertools  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.registry import REGISTRY  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.solve_strategy import SolveStrategy, StrategySettings, perturbed_starts  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

#: A method: the solver's config node and the strategy's settings.
Method = tuple[dict, dict]
#: Each method alone: no retries, fallback or path fit.
ALONE = {"retries": 0, "fallback": "none", "path_fit": False}
METHODS: dict[str, Method] = {
    "gauss_newton": ({"name": "gauss_newton_sqp"}, {}),
    "interior_point": ({"name": "interior_point"}, {}),
    "ip scale 0.1": ({"name": "interior_point"}, {"objective_scales": [0.1]}),
    "ip scales [1, 0.3]": ({"name": "interior_point"}, {"objective_scales": [1.0, 0.3]}),
}
#: IPOPT on the lifted problem, where cyipopt is installed; alone, so that its result is IPOPT's own.
IPOPT_METHODS: dict[str, Method] = {
    "ipopt": ({"name": "ipopt"}, ALONE),
    "ipopt scale 0.1": ({"name": "ipopt"}, {"objective_scales": [0.1], **ALONE}),
}
TARGETS = [(20, -65, 0), (20, -65, 25), (35, -65, 25), (50, -40, 25), (35, -15, 0)]
#: What a worker process of ``--base`` runs: it builds the seed problem, answers "ready" with its result, then for
#: each number k it reads, solves k times and answers the fastest CPU time (s).
PAIRED_WORKER = """
import sys, time
from motionpred.framework.numerics.interior_point import interior_point
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.testing import composed_config
config = composed_config([])
problem, _, _ = build_problem(config, build_plugins(config))
def solve():
    began = time.process_time()
    outcome = interior_point(LiftedProblem(problem), problem.maps.z0)
    return time.process_time() - began, outcome
for _ in range(2):
    _, outcome = solve()
print(outcome.iterations, outcome.evaluations, repr(problem.objective(outcome.z)[0]), flush=True)
for line in sys.stdin:
    print(min(solve()[0] for _ in range(int(line))), flush=True)
"""
#: What a fresh process runs to time the first solve (compilation or cache loading included).
FIRST_SOLVE = """
import time
began = time.perf_counter()
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.numerics.interior_point import interior_point
from motionpred.framework.testing import small_problem
imported = time.perf_counter()
problem = small_problem(n_time=21, eps=1e-2, seed=None)
built = time.perf_counter()
interior_point(LiftedProblem(problem), problem.maps.z0)
solved = time.perf_counter()
interior_point(LiftedProblem(problem), problem.maps.z0)
print(imported - began, solved - built, time.perf_counter() - solved)
"""


def problem_of(overrides: list[str]):
    config = composed_config(overrides)
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def strategy_of(method: Method) -> SolveStrategy:
    """The solve strategy a run of ``method`` uses."""
    solver, settings = method
    return SolveStrategy(REGISTRY.create("solver", solver), StrategySettings(**settings))


def timed(method: Method, problem, start: np.ndarray, repeats: int) -> tuple[float, object]:
    """Median seconds of ``repeats`` solves after one warm-up, and the last result."""
    solver = strategy_of(method)
    result = solver.solve(problem, start)
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        result = solver.solve(problem, start)
        times.append(time.perf_counter() - began)
    return statistics.median(times), result


def row(label: str, seconds: float, result, problem) -> str:
    distance = problem.max_distance(result.z)
    feasible = distance**2 <= problem.eps * 1.01
    return (
        f"{label:<40} {result.iterations:>6d} {result.objective:>11.4f} {1e3 * seconds:>9.1f} "
        f"{10 * distance:>9.4f} {'yes' if feasible and result.success else 'NO':>5}"
    )


def compile_times() -> None:
    """First solve in a fresh process with an empty cache folder, then with that cache."""
    with tempfile.TemporaryDirectory() as folder:
        env = {**os.environ, "NUMBA_CACHE_DIR": folder}
        for label in ("empty cache (compiles)", "cache from the first run"):
            out = subprocess.run(
                [sys.executable, "-c", FIRST_SOLVE], env=env, capture_output=True, text=True, check=True
            ).stdout.split()
            imported, first, second = (float(value) for value in out)
            print(
                f"  {label:<26} import {imported:6.2f} s, first solve {first:6.2f} s, second solve "
                f"{1e3 * second:6.1f} ms"
            )


#: The grid study's methods, each alone (no retries, fallback or path fit).
GRID_METHODS: dict[str, Method] = {"gauss_newton": ({"name": "gauss_newton_sqp"}, ALONE)} | {
    f"scale {scale:g}": ({"name": "interior_point"}, {"objective_scales": [scale], **ALONE})
    for scale in (0.1, 0.3, 1.0)
}
GRID_BEST_OF = {
    "best of scales 1, 0.3": ("scale 1", "scale 0.3"),
    "best of scales 0.1, 0.3, 1": ("scale 0.1", "scale 0.3", "scale 1"),
}


def grid_study() -> None:
    """All 27 sweep_targets targets, each method once from the initial guess; the within-1 % counts."""
    optima: dict[str, list[float]] = {name: [] for name in GRID_METHODS}
    for target in itertools.product((20, 35, 50), (-65, -40, -15), (0, 25, 50)):
        problem = problem_of(["+experiment=sweep_targets", *(f"grid.{a}={v}" for a, v in zip("xyz", target))])
        cells = []
        for name, method in GRID_METHODS.items():
            result = strategy_of(method).solve(problem)
            value = result.objective if result.success else float("nan")
            optima[name].append(value)
            cells.append(f"{name} {value:9.3f} {result.iterations:4d} it")
        print(f"{target}: " + " | ".join(cells), flush=True)
    table = {name: np.array(values) for name, values in optima.items()}
    for name, members in GRID_BEST_OF.items():
        table[name] = np.nanmin(np.array([table[member] for member in members]), axis=0)
    best = np.nanmin(np.array(list(table.values())), axis=0)
    print(f"\n{'configuration':<28} {'within 1 %':>10} {'mean excess':>12} {'max excess':>11} {'failures':>9}")
    for name, values in table.items():
        excess = values / best - 1.0
        print(
            f"{name:<28} {int(np.sum(excess <= 0.01)):>7d}/{len(values)} {100 * np.nanmean(excess):>+11.2f}% "
            f"{100 * np.nanmax(excess):>+10.1f}% {int(np.sum(np.isnan(values))):>9d}"
        )


#: Targets of ``sweep_targets`` where the interior point at objective scale 1 alone does not converge.
HARD_TARGETS = [(20, -20, 45), (32, -25, 40), (24, -30, 25), (48, -30, 35), (24, -20, 30), (52, -55, 0)]


def hard_targets() -> None:
    """IPOPT and the interior point, each alone, at objective scales 1 and 0.1 on :data:`HARD_TARGETS`; one
    solve each, after a warm-up solve of each library on the seed example."""
    seed = problem_of([])
    for library in ("ipopt", "interior_point"):
        strategy_of(({"name": library}, ALONE)).solve(seed)
    print(f"{'target / method':<40} {'status':<28} {'iters':>6} {'objective':>10} {'max mm':>8} {'ms':>8}")
    for target in HARD_TARGETS:
        problem = problem_of(["+experiment=sweep_targets", *(f"grid.{a}={v}" for a, v in zip("xyz", target))])
        for scale in (1.0, 0.1):
            for library in ("ipopt", "interior_point"):
                method = ({"name": library}, {"objective_scales": [scale], **ALONE})
                began = time.perf_counter()
                result = strategy_of(method).solve(problem)
                seconds = time.perf_counter() - began
                print(
                    f"{f'{target} {library} scale {scale:g}':<40} {result.status:<28} {result.iterations:>6d} "
                    f"{result.objective:>10.3f} {10 * problem.max_distance(result.z):>8.4f} {1e3 * seconds:>8.1f}",
                    flush=True,
                )


def paired_turns(base: Path, turns: int, repeats: int) -> None:
    """The seed solve of this tree against the tree in ``base/motionpred``, in paired turns (see the module
    docstring)."""
    here = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    trees = {"base": {**here, "PYTHONPATH": str(base)}, "this tree": here}
    workers = {
        name: subprocess.Popen(
            [sys.executable, "-c", PAIRED_WORKER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env
        )
        for name, env in trees.items()
    }
    times: dict[str, list[float]] = {name: [] for name in workers}
    try:
        for name, worker in workers.items():
            assert worker.stdout is not None
            iterations, evaluations, displacement = worker.stdout.readline().split()
            print(f"{name:<10} {iterations} iterations, {evaluations} evaluations, displacement {displacement}")
        for turn in range(turns):
            order = list(workers.items()) if turn % 2 == 0 else list(reversed(workers.items()))
            for name, worker in order:
                assert worker.stdin is not None and worker.stdout is not None
                worker.stdin.write(f"{repeats}\n")
                worker.stdin.flush()
                times[name].append(float(worker.stdout.readline()))
    finally:
        for worker in workers.values():
            if worker.stdin is not None:
                worker.stdin.close()
            worker.wait()
    ratios = [old / new for old, new in zip(times["base"], times["this tree"])]
    quartiles = statistics.quantiles(ratios, n=4)
    for name, values in times.items():
        print(
            f"{name:<10} fastest of {repeats} per turn, median over {turns} turns: {1e3 * statistics.median(values):.2f} ms CPU"
        )
    print(
        f"base / this tree per turn: median {statistics.median(ratios):.3f} (quartiles {quartiles[0]:.3f}-"
        f"{quartiles[2]:.3f})"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--repeats", type=int, help="timed solves per start (default 7); with --base, per turn (default 3)"
    )
    parser.add_argument("--no-compile", action="store_true", help="skip the compile-time measurement")
    parser.add_argument("--grid", action="store_true", help="the 27-target objective-scale study instead")
    parser.add_argument("--hard", action="store_true", help="IPOPT on the targets where the interior point fails")
    parser.add_argument("--base", type=Path, help="the seed solve against the tree in FOLDER/motionpred, in turns")
    parser.add_argument("--turns", type=int, default=24, help="with --base: paired turns (default 24)")
    args = parser.parse_args()
    print(
        f"load average {', '.join(f'{v:.2f}' for v in os.getloadavg())}; "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}"
    )
    if args.grid:
        grid_study()
        return
    if args.hard:
        hard_targets()
        return
    if args.base is not None:
        paired_turns(args.base, args.turns, args.repeats or 3)
        print(f"load average at the end {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
        return
    args.repeats = args.repeats or 7
    if not args.no_compile:
        print("numba compile time (a fresh process, the small test problem):")
        compile_times()
    methods = dict(METHODS)
    if importlib.util.find_spec("cyipopt") is None:
        print("cyipopt is not installed: no IPOPT rows (pip install 'motionpred[ipopt]')")
    else:
        methods |= IPOPT_METHODS
    header = f"{'method / start':<40} {'iters':>6} {'objective':>11} {'ms':>9} {'max mm':>9} {'ok':>5}"
    seed = problem_of([])
    starts = [("initial guess", seed.maps.z0)] + [
        (f"perturbed {k + 1}", start) for k, start in enumerate(perturbed_starts(seed.maps.z0, 4, 1e-4, seed=1))
    ]
    print("\nseed 21-DOF example (default config; best known optimum 109.903):")
    print(header)
    for name, method in methods.items():
        for label, start in starts:
            seconds, result = timed(method, seed, start, args.repeats)
            print(row(f"{name}: {label}", seconds, result, seed), flush=True)
    print("\n+experiment=sweep_targets, from the initial guess:")
    print(header)
    for target in TARGETS:
        problem = problem_of(["+experiment=sweep_targets", *(f"grid.{a}={v}" for a, v in zip("xyz", target))])
        for name, method in methods.items():
            seconds, result = timed(method, problem, problem.maps.z0, max(1, args.repeats // 3))
            print(row(f"{target}: {name}", seconds, result, problem), flush=True)
    print(f"\nload average at the end {', '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    main()
