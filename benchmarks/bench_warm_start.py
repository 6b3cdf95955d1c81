"""Warm-started reach studies against cold starts: iterations, CPU time and optima, target by target.

Solves the targets of a reach grid in grid order in this one process, each
twice in turn: from the cold start (the parameterization's initial guess) and
warm (``batch.warm_start``: from its nearest solved neighbour's motion, shifted to
its own end postures; the cold start where that fails), exactly as a batch task
does (:func:`motionpred.framework.run.batch.solve.solve_target`). Alternating
the two per target and timing each by the process's CPU time
(``time.process_time``) keeps the comparison fair on a loaded, shared machine,
where a wall-time ratio of two batches run one after the other is not. Prints
the totals of iterations (a discarded warm attempt's included) and CPU seconds,
the ratios, the starts used, the feasibility of both, and how the optima differ.

Usage::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_warm_start.py [--targets 100] [OVERRIDES ...]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from collections import Counter  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.run.batch.driver import grid_targets  # noqa: E402
from motionpred.framework.run.batch.solve import solve_target  # noqa: E402
from motionpred.framework.run.batch.warm_start import WarmStarts  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

#: The reach-study grid of benchmarks/bench_performance.py (cm): 10 x 10 x 10 targets, x slowest.
REACH_GRID = ("20:56:4", "-65:-20:5", "0:45:5")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=100, help="the first this many grid targets (default 100)")
    parser.add_argument("overrides", nargs="*", help="config overrides (default: +experiment=sweep_targets)")
    args = parser.parse_args()
    config = composed_config(["+experiment=sweep_targets", *args.overrides])
    plugins = build_plugins(config)
    targets = grid_targets(*REACH_GRID)[: args.targets]
    warm = WarmStarts()
    totals = {"cold": np.zeros(2), "warm": np.zeros(2)}
    feasible, starts, changes = Counter(), Counter(), []
    for target in targets:
        records = {}
        for name, starts_from in (("cold", None), ("warm", warm)):
            began = time.process_time()
            record = solve_target(config, plugins, target, warm=starts_from)
            seconds = time.process_time() - began
            metrics = record.get("metrics") or {}
            iterations = metrics.get("iterations", 0) + metrics.get("discarded_iterations", 0)
            totals[name] += (iterations, seconds)
            feasible[name] += bool(metrics.get("eps_met_at_instants")) and record["status"] == "success"
            records[name] = metrics
        starts[record.get("start", "none")] += 1
        if "displacement" in records["cold"] and "displacement" in records["warm"]:
            changes.append(records["warm"]["displacement"] / records["cold"]["displacement"] - 1.0)
    (cold_it, cold_s), (warm_it, warm_s) = totals["cold"], totals["warm"]
    changes = np.asarray(changes) * 100
    print(f"{len(targets)} reach targets in grid order (config: {' '.join(args.overrides) or 'default'}), one process")
    print(f"  cold: {cold_it:.0f} iterations, {cold_s:.1f} s CPU, {feasible['cold']} feasible successes")
    print(
        f"  warm: {warm_it:.0f} iterations, {warm_s:.1f} s CPU, {feasible['warm']} feasible successes; "
        f"starts {dict(starts)}"
    )
    print(f"  cold / warm: iterations {cold_it / warm_it:.2f}x, CPU time {cold_s / warm_s:.2f}x")
    print(
        f"  displacement warm vs cold: median {np.median(changes):+.2f} %, from {changes.min():+.2f} % to "
        f"{changes.max():+.2f} %; lower on {int((changes < -0.01).sum())}, higher on {int((changes > 0.01).sum())}"
    )


if __name__ == "__main__":
    main()
