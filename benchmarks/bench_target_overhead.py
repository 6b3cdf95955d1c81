"""What one target of a batch reach study costs, part by part: assembly, posture, solve, metrics, row.

A batch worker (:func:`motionpred.framework.run.batch.solve.solve_target`) spends each target's time in
five parts, timed here one by one on the targets of a small grid, with the plugins built once:

* assembly: :func:`motionpred.framework.run.pipeline.build_problem` less its posture prediction
  (instants, path points, weights, the trajectory's maps, the end-velocity check, the problem);
* posture: the final posture's prediction (:func:`motionpred.framework.run.posture.predict_posture`),
  ``posture_seconds`` of the same call;
* solve: the solver with its strategy (:class:`motionpred.framework.solve_strategy.SolveStrategy`);
* metrics: :func:`motionpred.framework.results.metrics.dense_trajectory` and
  :func:`~motionpred.framework.results.metrics.compute_metrics` (distances, measures, realism);
* row: :func:`motionpred.framework.results.files.summary_record` (a target without run files) and
  :func:`motionpred.framework.run.batch.solve.target_row`.

Every part but the solve runs ``--inner`` times per target (the median kept); the figures are
the medians and means over the grid's targets, in ms per target, with the solver's iterations. Config
overrides after the options (e.g. ``solver.tol=1e-6``) change the study's config. ``--summary FILE`` also runs
the grid through :func:`motionpred.framework.run.batch.driver.run_batch` (one process) and writes its
summary table, for comparing two versions' numbers with ``compare_summaries.py``.

Run (one BLAS thread, as a batch worker)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_target_overhead.py [--grid X Y Z] [--inner 3] [OVERRIDES]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from typing import Any, Callable  # noqa: E402

from motionpred.framework.config.settings import Settings  # noqa: E402
from motionpred.framework.errors import UserError  # noqa: E402
from motionpred.framework.results.files import summary_record  # noqa: E402
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings  # noqa: E402
from motionpred.framework.run.batch.driver import grid_targets, run_batch  # noqa: E402
from motionpred.framework.run.batch.solve import target_row  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.run_record import Plugins, Run  # noqa: E402
from motionpred.framework.solve_strategy import SolveStrategy  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

#: The small reach grid (cm): 5 x 5 x 4 = 100 targets of ``+experiment=sweep_targets``.
GRID = ("20:56:8", "-65:-20:10", "0:45:15")
PARTS = ("assembly", "posture", "solve", "metrics", "row")


def timed(call: Callable[[], Any], inner: int) -> tuple[float, Any]:
    """The median time (s) of ``inner`` calls and the last call's value."""
    times = []
    for _ in range(inner):
        began = time.perf_counter()
        value = call()
        times.append(time.perf_counter() - began)
    return statistics.median(times), value


def target_parts(config: dict[str, Any], plugins: Plugins, target: list[float], index: int, inner: int) -> dict:
    """The seconds of each of :data:`PARTS` for one target, following ``solve_target``'s steps (cold start), and
    the solver's ``iterations``."""
    job = {**config, "target": [float(value) for value in target]}
    settings = Settings.parse(job)
    assemblies, postures = [], []
    for _ in range(inner):
        began = time.perf_counter()
        problem, final, posture_seconds = build_problem(job, plugins, settings)
        assemblies.append(time.perf_counter() - began - posture_seconds)
        postures.append(posture_seconds)
    began = time.perf_counter()
    result = SolveStrategy.from_config(job, plugins.solver).solve(problem)
    solve = time.perf_counter() - began
    result = replace(result, posture_seconds=statistics.median(postures), total_seconds=solve)
    solved = Run(plugins=plugins, problem=problem, result=result, target=final)
    metrics_seconds, metrics = timed(
        lambda: compute_metrics(solved, dense_trajectory(solved), realism_settings(settings)), inner
    )
    metrics["total_seconds"] = solve

    def row() -> dict[str, Any]:
        record = summary_record(solved, metrics, job)
        record["target"] = job["target"]
        return target_row(index, record)

    row_seconds, _ = timed(row, inner)
    return {
        "iterations": result.iterations,
        "assembly": statistics.median(assemblies),
        "posture": statistics.median(postures),
        "solve": solve,
        "metrics": metrics_seconds,
        "row": row_seconds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--grid", nargs=3, default=GRID, metavar=("X", "Y", "Z"), help="axes start:stop:step, cm")
    parser.add_argument("--inner", type=int, default=3, help="calls per target of each part but the solve")
    parser.add_argument("--json", help="write the per-part figures (ms) to this file")
    parser.add_argument("--summary", help="also run the grid through run_batch and write its summary (CSV)")
    parser.add_argument("overrides", nargs="*", help="config overrides after +experiment=sweep_targets")
    args = parser.parse_args()
    config = composed_config(["+experiment=sweep_targets", *args.overrides])
    targets = grid_targets(*args.grid)
    plugins = build_plugins(config)
    target_parts(config, plugins, targets[0].tolist(), 0, 1)  # warm-up: the compiled kernels load on first use
    parts: dict[str, list[float]] = {part: [] for part in PARTS}
    iterations: list[int] = []
    failed = 0
    for index, target in enumerate(targets.tolist()):
        try:
            seconds = target_parts(config, plugins, target, index, args.inner)
        except UserError:
            failed += 1
            continue
        for part in PARTS:
            parts[part].append(seconds[part])
        iterations.append(seconds["iterations"])
    totals = [sum(values) for values in zip(*parts.values())]
    outside = [total - solve for total, solve in zip(totals, parts["solve"])]
    figures = {
        **{part: 1e3 * statistics.median(values) for part, values in parts.items()},
        "outside_solve": 1e3 * statistics.median(outside),
        "total": 1e3 * statistics.median(totals),
    }
    load = ", ".join(f"{value:.2f}" for value in os.getloadavg())
    print(f"{len(totals)} targets of the grid {' '.join(args.grid)} ({failed} failed), load average {load}")
    print(f"solver iterations: median {statistics.median(iterations):g}, mean {statistics.mean(iterations):.1f}")
    print(f"{'part':>14}  {'median ms':>10}  {'mean ms':>10}")
    for part, values in parts.items():
        print(f"{part:>14}  {1e3 * statistics.median(values):10.3f}  {1e3 * statistics.mean(values):10.3f}")
    print(f"{'outside solve':>14}  {figures['outside_solve']:10.3f}  {1e3 * statistics.mean(outside):10.3f}")
    print(f"{'total':>14}  {figures['total']:10.3f}  {1e3 * statistics.mean(totals):10.3f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(figures, handle, indent=2)
    if args.summary:
        run_batch(config, targets, workers=1).to_csv(args.summary, index=False)
        print(f"summary of run_batch: {args.summary}", file=sys.stderr)


if __name__ == "__main__":
    main()
