"""Load test: a large sweep on the joblib launcher and a large batch; memory high-water marks and accounting.

Two runs, each a command started as a child of a small measuring process
(``--measure``), so that each one's figures are its own:

* a sweep of ``--jobs`` jobs (default 500): ``python -m motionpred.framework -m hydra/launcher=joblib
  hydra.launcher.n_jobs=W +repeat=range(J) n_time=N plots=false``;
* a batch of ``--targets`` targets (default 10000, a grid in front of the right shoulder):
  ``python -m motionpred.framework.cli.batch n_time=N batch.workers=W batch.executor=E ...``, report included.

For each it prints the wall time, the rate, the memory high-water marks (the
largest process, from ``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``, and the
whole process tree's resident memory, sampled every 0.2 s from /proc), and whether
every job or target is accounted for exactly once: summary.csv has one row per
job number / target index, no more, no fewer; for the sweep, every job folder
holds a result.json; for the batch, batch_rows.jsonl holds each target's row
once. Also the summary's memory per row (the batch keeps every row until it
writes the summary; :data:`motionpred.framework.run.batch.limits.MAX_TARGETS`).

Usage::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_load.py [--jobs 500] [--targets 10000] [--n-time 5]
        [--workers 2] [--executor local|ray] [--skip sweep|batch]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
from bench_sweep import sweep_command  # the script's folder is on sys.path

REPO = Path(__file__).resolve().parents[1]
#: Sampling period (s) of the process tree's resident memory.
SAMPLE_SECONDS = 0.2


def tree_rss_bytes(root: int) -> int:
    """Resident memory (bytes) of ``root`` and all its descendants, from /proc (0 where /proc is absent)."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    page = os.sysconf("SC_PAGE_SIZE")
    for entry in Path("/proc").iterdir() if Path("/proc").is_dir() else []:
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            rss[int(entry.name)] = int(fields[21]) * page
            children.setdefault(int(fields[1]), []).append(int(entry.name))
        except (OSError, IndexError, ValueError):
            continue
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        total += rss.get(pid, 0)
        stack.extend(children.get(pid, []))
    return total


def measure(command: list[str]) -> None:
    """Run ``command`` as a child; print one JSON line: exit status, wall time, memory high-water marks."""
    began = time.perf_counter()
    process = subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    peak = [0]

    def sample() -> None:
        while process.poll() is None:
            peak[0] = max(peak[0], tree_rss_bytes(process.pid))
            time.sleep(SAMPLE_SECONDS)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    output, _ = process.communicate()
    sampler.join()
    largest = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # kB on Linux
    print(
        json.dumps(
            {
                "returncode": process.returncode,
                "wall_s": time.perf_counter() - began,
                "largest_process_bytes": largest,
                "tree_peak_bytes": peak[0],
                "tail": output[-3000:],
            }
        )
    )


def measured(command: list[str]) -> dict:
    """:func:`measure` ``command`` in a fresh process (its RUSAGE_CHILDREN is this command's alone)."""
    done = subprocess.run(
        [sys.executable, __file__, "--measure", "--", *command], capture_output=True, text=True, cwd=REPO, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def sweep_load(root: Path, jobs: int, workers: int, n_time: int) -> None:
    folder = root / "sweep"
    figures = measured(sweep_command(folder, jobs, workers, n_time))
    summary = pd.read_csv(folder / "summary.csv")
    numbers = summary["job"].tolist()
    folders = [path for path in folder.iterdir() if path.is_dir() and path.name.isdigit()]
    with_result = sum((path / "result.json").is_file() for path in folders)
    once = sorted(numbers) == list(range(jobs))
    print(
        f"sweep: {jobs} jobs, joblib launcher, {workers} workers, n_time={n_time}, plots off: exit "
        f"{figures['returncode']}, wall {figures['wall_s']:.1f} s ({jobs / figures['wall_s']:.2f} jobs/s)"
    )
    _memory(figures)
    print(
        f"  accounting: summary.csv {len(numbers)} rows, job numbers 0..{jobs - 1} each exactly once: {once}; "
        f"{len(folders)} job folders, {with_result} with result.json; statuses "
        f"{summary['status'].value_counts().to_dict()}"
    )
    if figures["returncode"] != 0 or not once:
        print(figures["tail"])


def batch_load(root: Path, targets: int, workers: int, n_time: int, executor: str) -> None:
    folder = root / "batch"
    x, y, z = _grid(targets)
    figures = measured(
        [
            sys.executable,
            "-m",
            "motionpred.framework.cli.batch",
            f"n_time={n_time}",
            "plots=false",
            f"batch.x={x}",
            f"batch.y={y}",
            f"batch.z={z}",
            f"batch.workers={workers}",
            f"batch.executor={executor}",
            f"batch.dir={folder}",
        ]
    )
    summary = pd.read_csv(folder / "summary.csv", low_memory=False)
    rows = [json.loads(line)["job"] for line in (folder / "batch_rows.jsonl").read_text().splitlines()]
    count = len(summary)
    once = sorted(summary["job"]) == list(range(count)) and sorted(rows) == list(range(count))
    info = json.loads((folder / "batch_info.json").read_text())
    report = (folder / "report.html").is_file()
    per_row = summary.memory_usage(deep=True).sum() / max(count, 1)
    shape = " x ".join(str(axis.count(",") + 1) for axis in (x, y, z))
    print(
        f"batch: {count} targets (a {shape} grid), {executor} executor, {workers} workers, n_time={n_time}: "
        f"exit {figures['returncode']}, wall {figures['wall_s']:.1f} s of which solving "
        f"{info.get('solve_wall_seconds', float('nan')):.1f} s ({count / info.get('solve_wall_seconds', 1):.1f} "
        f"targets/s), report written: {report}"
    )
    _memory(figures)
    print(
        f"  accounting: summary.csv {count} rows and batch_rows.jsonl {len(rows)} lines, target indices "
        f"0..{count - 1} each exactly once in both: {once}; statuses {summary['status'].value_counts().to_dict()}; "
        f"summary in memory {per_row / 1024:.2f} kB per row ({summary.shape[1]} columns)"
    )
    if figures["returncode"] != 0 or not once:
        print(figures["tail"])


def _grid(targets: int) -> tuple[str, str, str]:
    """Axis values (cm, comma lists) of at least ``targets`` targets in front of and beside the right shoulder:
    ``side`` values of y and z, as many of x as it takes."""
    side = max(1, round(targets ** (1 / 3)))
    count_x = math.ceil(targets / side**2)
    axes = ((20.0, 50.0, count_x), (-65.0, -25.0, side), (0.0, 45.0, side))
    return tuple(",".join(f"{value:.4g}" for value in np.linspace(low, high, count)) for low, high, count in axes)


def _memory(figures: dict) -> None:
    print(
        f"  memory high-water: largest process {figures['largest_process_bytes'] / 2**20:.0f} MiB "
        f"(getrusage RUSAGE_CHILDREN), whole process tree {figures['tree_peak_bytes'] / 2**20:.0f} MiB "
        f"(sampled every {SAMPLE_SECONDS} s)"
    )


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--measure":
        measure(sys.argv[3:])
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=500, help="sweep jobs (default 500)")
    parser.add_argument("--targets", type=int, default=10000, help="batch targets, about (default 10000)")
    parser.add_argument("--n-time", type=int, default=5, help="instants per motion (default 5: a cheap problem)")
    parser.add_argument("--workers", type=int, default=2, help="joblib workers and batch workers (default 2)")
    parser.add_argument("--executor", default="local", choices=["local", "ray"], help="the batch's executor")
    parser.add_argument("--skip", nargs="*", default=[], choices=["sweep", "batch"])
    args = parser.parse_args()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with tempfile.TemporaryDirectory() as root:
        if "sweep" not in args.skip:
            sweep_load(Path(root), args.jobs, args.workers, args.n_time)
        if "batch" not in args.skip:
            batch_load(Path(root), args.targets, args.workers, args.n_time, args.executor)


if __name__ == "__main__":
    main()
