"""The reach envelope at scale: `motionpred-batch +experiment=reach_envelope`, timed, its memory sampled.

Runs the command in a subprocess (a fresh batch folder under a temporary directory) and
prints the targets, the wall time of the solving and of the report (the envelope's table
and slices), targets per second, the peak resident memory of the batch's processes
together (the batch and its local workers, sampled every 0.2 s from /proc; on Ray the
workers are the cluster's processes and are not counted) and of the batch process alone, and the machine's load average before and after. ``--report-only`` times
the table and the slices alone on a synthetic summary of the same size (no solving).

    python benchmarks/bench_envelope.py                         # 46 x 46 x 47 = 99,452 targets, 2 workers
    python benchmarks/bench_envelope.py --counts 22,22,21       # 10,164 targets
    python benchmarks/bench_envelope.py --counts 22,22,21 --ray-address 127.0.0.1:6379   # on a Ray cluster
    python benchmarks/bench_envelope.py --report-only           # the report of 99,452 rows alone
    python benchmarks/bench_envelope.py --counts 10,10,10 --against OTHER/bin/python --turns 2

``--against PYTHON`` runs the same batch with another installation's interpreter (e.g. a virtual
environment of another version of motionpred) in turns with this one, ``--turns`` times each, and prints
both rates and their ratio: on a shared machine only a ratio measured in turns means much.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path


def tree_rss_bytes(root: int) -> tuple[int, int]:
    """Resident memory (bytes) of ``root`` and its descendants together, and of ``root`` alone (Linux /proc)."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            status = (entry / "status").read_text()
        except OSError:
            continue
        parent = re.search(r"^PPid:\s+(\d+)", status, re.M)
        resident = re.search(r"^VmRSS:\s+(\d+) kB", status, re.M)
        if parent:
            children.setdefault(int(parent.group(1)), []).append(int(entry.name))
        rss[int(entry.name)] = int(resident.group(1)) * 1024 if resident else 0
    total, queue = 0, [root]
    while queue:
        pid = queue.pop()
        total += rss.get(pid, 0)
        queue.extend(children.get(pid, []))
    return total, rss.get(root, 0)


def run_envelope(
    counts: str, workers: int, ray_address: str | None, extra: list[str], python: str = sys.executable
) -> dict[str, float]:
    """Run the envelope batch with the interpreter ``python``; returns its figures."""
    folder = Path(tempfile.mkdtemp(prefix="bench_envelope_")) / "batch"
    command = [
        python,
        "-m",
        "motionpred.framework.cli.batch",
        "+experiment=reach_envelope",
        f"envelope.counts=[{counts}]",
        f"batch.workers={workers}",
        f"batch.dir={folder}",
        *extra,
    ]
    if ray_address:
        command += ["batch.executor=ray", f"batch.ray_address={ray_address}"]
    load_before = os.getloadavg()
    began = time.perf_counter()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    peak = {"tree": 0, "batch": 0}
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            tree, alone = tree_rss_bytes(process.pid)
            peak["tree"], peak["batch"] = max(peak["tree"], tree), max(peak["batch"], alone)
            done.wait(0.2)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    output = process.communicate()[0]
    done.set()
    sampler.join()
    wall = time.perf_counter() - began
    if process.returncode != 0:
        raise SystemExit(f"bench_envelope: the batch exited with status {process.returncode}:\n{output[-3000:]}")
    info = json.loads((folder / "batch_info.json").read_text())
    report = re.search(r"report ([0-9.]+) s", output)
    table_lines = sum(1 for _ in open(folder / "envelope.csv", encoding="utf-8")) - 1
    return {
        "targets": info["targets"],
        "rows in envelope.csv": table_lines,
        "reachable": sum(info["status_counts"].values()) and _reachable(folder),
        "solve wall (s)": info["solve_wall_seconds"],
        "report (s)": float(report.group(1)) if report else float("nan"),
        "command wall (s)": wall,
        "targets/s": info["targets"] / info["solve_wall_seconds"],
        "peak RSS, batch and workers (MB)": peak["tree"] / 1e6,
        "peak RSS, batch process (MB)": peak["batch"] / 1e6,
        "load before (1 min)": load_before[0],
        "load after (1 min)": os.getloadavg()[0],
        "folder": str(folder),
    }


def _reachable(folder: Path) -> int:
    import pandas as pd

    return int(pd.read_csv(folder / "envelope.csv", usecols=["reachable"])["reachable"].sum())


def report_only(counts: str) -> dict[str, float]:
    """The envelope's table and slices of a synthetic summary of ``counts`` targets (reachable inside a ball)."""
    import numpy as np
    import pandas as pd
    from motionpred.framework.report.envelope_plots import write_envelope

    sizes = [int(value) for value in counts.split(",")]
    axes = [np.linspace(-77.2, 77.2, size) for size in sizes]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    radius = np.linalg.norm(grid, axis=1)
    reachable = radius <= 77.2
    summary = pd.DataFrame(
        {
            "job": np.arange(len(grid)),
            "label": [f"({x:g}, {y:g}, {z:g}) cm" for x, y, z in grid],
            "status": "success",
            "success": True,
            "target_x": grid[:, 0],
            "target_y": grid[:, 1],
            "target_z": grid[:, 2],
            "reachable": reachable,
            "distance_cm": np.where(reachable, 0.01, radius - 77.2),
            "displacement": np.where(reachable, radius / 10, np.nan),
            "discomfort": np.where(reachable, radius / 1000, np.nan),
            "seconds": 0.01,
        }
    )
    folder = Path(tempfile.mkdtemp(prefix="bench_envelope_report_"))
    began = time.perf_counter()
    write_envelope(folder, summary, [0.0, 0.0, 0.0])
    return {"targets": len(grid), "table and slices (s)": time.perf_counter() - began, "folder": str(folder)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--counts", default="46,46,47", help="grid points along x,y,z (default 46,46,47)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ray-address", default=None, help="run on this Ray cluster (batch.executor=ray)")
    parser.add_argument("--report-only", action="store_true", help="time the table and slices of a synthetic summary")
    parser.add_argument("--against", default=None, help="another interpreter to run the same batch with, in turns")
    parser.add_argument("--turns", type=int, default=1, help="runs of each interpreter with --against (default 1)")
    parser.add_argument("overrides", nargs="*", help="further overrides, e.g. subject=male_p50")
    arguments = parser.parse_args()
    print(f"bench_envelope: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}", flush=True)
    if arguments.against:
        compare(arguments)
        return
    if arguments.report_only:
        figures = report_only(arguments.counts)
    else:
        figures = run_envelope(arguments.counts, arguments.workers, arguments.ray_address, arguments.overrides)
    for name, value in figures.items():
        print(f"  {name:34s} {value:.2f}" if isinstance(value, float) else f"  {name:34s} {value}")


def compare(arguments: argparse.Namespace) -> None:
    """Run the batch with ``--against`` and with this interpreter in turns; print each run and the rate ratio."""
    rates: dict[str, list[float]] = {"against": [], "this": []}
    for turn in range(arguments.turns):
        for name, python in (("against", arguments.against), ("this", sys.executable)):
            figures = run_envelope(
                arguments.counts, arguments.workers, arguments.ray_address, arguments.overrides, python
            )
            rates[name].append(figures["targets/s"])
            print(
                f"  turn {turn + 1} {name:7s} {figures['targets/s']:6.2f} targets/s, {figures['reachable']} reachable, "
                f"load {figures['load before (1 min)']:.1f}-{figures['load after (1 min)']:.1f} ({python})",
                flush=True,
            )
    ratios = [this / against for this, against in zip(rates["this"], rates["against"])]
    print(f"  this / against, targets/s, turn by turn: {', '.join(f'{ratio:.2f}x' for ratio in ratios)}")


if __name__ == "__main__":
    main()
