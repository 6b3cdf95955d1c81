"""Time a sweep or batch report figure by figure, against the solving it reports on.

    python benchmarks/bench_report.py BATCH_OR_SWEEP_DIR [--pdf]

Prints the seconds each figure takes to draw and to save as PNG, the page, the PDF where asked,
and the total (wall and this process's CPU seconds, the steadier figure on a loaded machine), beside the batch's own solving time (``solve_wall_seconds`` of batch_info.json) or
the sum of the jobs' ``total_seconds`` for a sweep. The folder's report is rewritten.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import pandas as pd
from motionpred.framework.report import drawing, report
from motionpred.framework.results.provenance import machine, machine_text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--pdf", action="store_true")
    args = parser.parse_args()
    summary = pd.read_csv(args.folder / "summary.csv")
    timings: list[tuple[str, float]] = []
    original = drawing.save_figure

    def timed_save(fig, path, *rest, **options):
        began = time.perf_counter()
        written = original(fig, path, *rest, **options)
        timings.append((f"save {Path(path).name}", time.perf_counter() - began))
        return written

    report.save_figure = timed_save
    for name in (
        "metric_bars",
        "solve_time_figure",
        "joints_figure",
        "snapshots_figure",
        "reach_figure",
        "target_map",
        "sweep_convergence_figure",
    ):
        made = getattr(report, name)

        def timed(*arguments, _made=made, _name=name):
            began = time.perf_counter()
            result = _made(*arguments)
            timings.append((f"draw {_name}", time.perf_counter() - began))
            return result

        setattr(report, name, timed)
    began, cpu = time.perf_counter(), time.process_time()
    report.write_report(args.folder, summary, pdf=args.pdf)
    total, cpu = time.perf_counter() - began, time.process_time() - cpu
    print(f"machine: {machine_text(machine())}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    for name, seconds in timings:
        print(f"  {name:32s} {seconds:7.2f} s")
    print(
        f"report total{' (with PDF)' if args.pdf else ''}: {total:.2f} s wall, {cpu:.2f} s CPU for {len(summary)} jobs"
    )
    info = args.folder / "batch_info.json"
    if info.is_file():
        print(f"the batch's solving: {json.loads(info.read_text())['solve_wall_seconds']:.2f} s wall")
    elif "total_seconds" in summary.columns:
        print(f"the jobs' own run time, summed: {summary['total_seconds'].sum():.2f} s")


if __name__ == "__main__":
    main()
