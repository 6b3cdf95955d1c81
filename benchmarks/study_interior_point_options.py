"""Interior-point option sets against the defaults over many problems: iterations, evaluations and optima.

Each option set (``--set "solver.mu_linear_decrease_factor=0.1 solver.barrier_tol_factor=100"``, repeatable) and the defaults solve the
same problems, each once, as a run solves them (the solver with its strategy: retries and fallback where they
run) from the initial posture: the seed example, ``+experiment=natural``, the seed with ``objective=[torque]``,
the 27 targets of ``+experiment=sweep_targets`` and the targets of a reach grid of that experiment (``--grid X
Y Z``, default a 100-target sub-grid of ``batch.x=20:56:4 batch.y=-65:-20:5 batch.z=0:45:5``). Printed per set:
the median and total iterations and evaluations, the targets solved, and each problem whose optimum is worse
than the defaults' by more than ``--rtol`` relative (``(f_set - f_default) / |f_default|``), with the largest
such difference and the largest improvement.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_interior_point_options.py \
        --set "solver.mu_linear_decrease_factor=0.1 solver.barrier_tol_factor=100" --set "solver.tol=1e-6" [--grid X Y Z]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
from typing import Any  # noqa: E402

from motionpred.framework.config.settings import Settings  # noqa: E402
from motionpred.framework.errors import UserError  # noqa: E402
from motionpred.framework.run.batch.driver import grid_targets  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.solve_strategy import SolveStrategy  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

#: 5 x 5 x 4 = 100 targets (cm), every other value of the 1000-target grid's axes.
GRID = ("20:56:8", "-65:-20:10", "0:45:15")
#: The problems besides the reach targets: name and overrides.
SINGLE = {
    "seed": [],
    "natural": ["+experiment=natural"],
    "torque": ["objective=[torque]"],
}


def problems(grid: tuple[str, str, str]) -> list[tuple[str, list[str], list[float] | None]]:
    """``(name, overrides, target or None)`` of every problem studied."""
    listed = [(name, overrides, None) for name, overrides in SINGLE.items()]
    sweep = grid_targets("20,35,50", "-65,-40,-15", "0,25,50")
    for label, targets in (("sweep", sweep), ("grid", grid_targets(*grid))):
        for target in targets.tolist():
            name = f"{label} ({target[0]:g}, {target[1]:g}, {target[2]:g})"
            listed.append((name, ["+experiment=sweep_targets"], target))
    return listed


def solved(overrides: list[str], target: list[float] | None, cache: dict[str, Any]) -> dict[str, Any] | None:
    """Iterations, evaluations, objective and success of one problem solved as a run solves it; None where
    the problem is refused (an unreachable target)."""
    key = " ".join(overrides)
    if key not in cache:
        config = composed_config([*overrides, "plots=false"])
        cache[key] = (config, build_plugins(config))
    config, plugins = cache[key]
    job = config if target is None else {**config, "target": target}
    try:
        problem, _, _ = build_problem(job, plugins, Settings.parse(job))
    except UserError:
        return None
    result = SolveStrategy.from_config(job, plugins.solver).solve(problem)
    return {
        "iterations": result.iterations,
        "evaluations": result.evaluations,
        "objective": result.objective,
        "success": result.success,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--set", action="append", default=[], help="overrides of one option set (space-separated)")
    parser.add_argument("--grid", nargs=3, default=GRID, metavar=("X", "Y", "Z"), help="axes start:stop:step, cm")
    parser.add_argument("--rtol", type=float, default=1e-6, help="relative objective difference reported")
    args = parser.parse_args()
    sets = {"defaults": [], **{text: text.split() for text in args.set}}
    listed = problems(tuple(args.grid))
    results: dict[str, dict[str, dict[str, Any] | None]] = {name: {} for name in sets}
    for name, extra in sets.items():
        cache: dict[str, Any] = {}
        for problem, overrides, target in listed:
            results[name][problem] = solved([*overrides, *extra], target, cache)
    base = results["defaults"]
    print(f"{len(listed)} problems; load average {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    for name in sets:
        rows = {problem: row for problem, row in results[name].items() if row is not None}
        iterations = [row["iterations"] for row in rows.values()]
        evaluations = [row["evaluations"] for row in rows.values()]
        print(
            f"\n{name}: {sum(row['success'] for row in rows.values())} of {len(rows)} solved; iterations median "
            f"{statistics.median(iterations):g}, total {sum(iterations)}; evaluations median "
            f"{statistics.median(evaluations):g}, total {sum(evaluations)}"
        )
        for problem in SINGLE:
            row = rows[problem]
            print(
                f"  {problem}: {row['iterations']} iterations, {row['evaluations']} evaluations, f {row['objective']!r}"
            )
        if name == "defaults":
            continue
        changes = {
            problem: (row["objective"] - base[problem]["objective"]) / abs(base[problem]["objective"])
            for problem, row in rows.items()
        }
        worse = {problem: change for problem, change in changes.items() if change > args.rtol}
        print(f"  worse than the defaults by more than {args.rtol:g} relative: {len(worse)}")
        for problem, change in sorted(worse.items(), key=lambda item: -item[1]):
            print(
                f"    {problem}: {change:+.3e} ({base[problem]['iterations']} -> {rows[problem]['iterations']} "
                f"iterations, success {base[problem]['success']} -> {rows[problem]['success']})"
            )
        print(f"  largest change {max(changes.values()):+.3e}, smallest {min(changes.values()):+.3e}")


if __name__ == "__main__":
    main()
