"""Time a sweep or batch report figure by figure, against the solving it reports on.

    python benchmarks/bench_report.py BATCH_OR_SWEEP_DIR [--pdf] [--runs N]

Prints the seconds each figure takes to draw and to save as PNG (every figure in this process,
one after the other), then ``N`` reports in turns of the way the report was written before and the
way it is now, each with its wall seconds and the CPU seconds of this process and of the forked one
(the steadier figure on a loaded machine), beside the batch's own solving time
(``solve_wall_seconds`` of batch_info.json) or the sum of the jobs' ``total_seconds`` for a sweep.
"Before" is the same code with every figure drawn here, one after the other, and none left out of
a batch's report (its solve-time figure and metric bars). The folder's report is rewritten.
Last, the wall and CPU seconds of the report's imports in a fresh process (``motionpred-batch``
does them while it solves: :mod:`motionpred.framework.report.in_advance`), which the reports
timed here do not include.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
from motionpred.framework.report import drawing, report
from motionpred.framework.results.provenance import machine, machine_text


def figure_timings(folder: Path, summary: pd.DataFrame, pdf: bool) -> list[tuple[str, float]]:
    """Seconds to draw and to save each figure, every one drawn in this process (as "before")."""
    timings: list[tuple[str, float]] = []
    original = drawing.save_figure

    def timed_save(fig, path, *rest, **options):
        began = time.perf_counter()
        written = original(fig, path, *rest, **options)
        timings.append((f"save {Path(path).name}", time.perf_counter() - began))
        return written

    report.save_figure = timed_save
    makers = {}
    for name in (
        "metric_bars",
        "solve_time_figure",
        "joints_figure",
        "snapshots_figure",
        "reach_figure",
        "target_map",
        "sweep_convergence_figure",
    ):
        made = makers[name] = getattr(report, name)

        def timed(*arguments, _made=made, _name=name):
            began = time.perf_counter()
            result = _made(*arguments)
            timings.append((f"draw {_name}", time.perf_counter() - began))
            return result

        setattr(report, name, timed)
    try:
        with before_mode():
            report.write_report(folder, summary, pdf=pdf)
    finally:
        report.save_figure = original
        for name, made in makers.items():
            setattr(report, name, made)
    return timings


class before_mode:
    """The report as it was written before: every figure here, in turn; none left out of a batch's."""

    def __enter__(self) -> None:
        self.saved = report.in_two_processes, report.batch_leaves_out
        report.in_two_processes = lambda first, second: (first(), second())
        report.batch_leaves_out = lambda name, finished: False

    def __exit__(self, *exc) -> None:
        report.in_two_processes, report.batch_leaves_out = self.saved


def timed_report(folder: Path, summary: pd.DataFrame, pdf: bool) -> tuple[float, float]:
    """(wall s, CPU s of this process and its waited-for children) of one write_report."""
    began, cpu = time.perf_counter(), os.times()
    report.write_report(folder, summary, pdf=pdf)
    ended = os.times()
    used = sum(getattr(ended, f) - getattr(cpu, f) for f in ("user", "system", "children_user", "children_system"))
    return time.perf_counter() - began, used


#: A fresh process importing the report's modules and loading the plugins; it prints its wall and CPU seconds.
IMPORTS = (
    "import os, time; began, cpu = time.perf_counter(), os.times(); "
    "import motionpred.framework.report.report; from motionpred.framework.registry import load_plugins; "
    "load_plugins(); ended = os.times(); "
    "print(time.perf_counter() - began, ended.user + ended.system - cpu.user - cpu.system)"
)


def import_seconds() -> tuple[float, float]:
    """(wall s, CPU s) of the report's imports and the plugins' loading in a fresh process."""
    printed = subprocess.run([sys.executable, "-c", IMPORTS], capture_output=True, text=True, check=True).stdout
    wall, cpu = (float(value) for value in printed.split())
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--pdf", action="store_true")
    parser.add_argument("--runs", type=int, default=3, help="reports of each kind, in turns (default 3)")
    args = parser.parse_args()
    summary = pd.read_csv(args.folder / "summary.csv")
    print(f"machine: {machine_text(machine())}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    for name, seconds in figure_timings(args.folder, summary, args.pdf):
        print(f"  {name:32s} {seconds:7.2f} s")
    kind = f"report{' (with PDF)' if args.pdf else ''} of {len(summary)} jobs"
    for _ in range(args.runs):
        with before_mode():
            wall, cpu = timed_report(args.folder, summary, args.pdf)
        print(f"before: {kind}: {wall:.2f} s wall, {cpu:.2f} s CPU; load average {os.getloadavg()[0]:.1f}")
        wall, cpu = timed_report(args.folder, summary, args.pdf)
        print(f"now:    {kind}: {wall:.2f} s wall, {cpu:.2f} s CPU; load average {os.getloadavg()[0]:.1f}")
    wall, cpu = import_seconds()
    print(
        f"the report's imports in a fresh process: {wall:.2f} s wall, {cpu:.2f} s CPU; load average {os.getloadavg()[0]:.1f}"
    )
    info = args.folder / "batch_info.json"
    if info.is_file():
        print(f"the batch's solving: {json.loads(info.read_text())['solve_wall_seconds']:.2f} s wall")
    elif "total_seconds" in summary.columns:
        print(f"the jobs' own run time, summed: {summary['total_seconds'].sum():.2f} s")


if __name__ == "__main__":
    main()
