"""A batch's report against its solving, as ``motionpred-batch`` prints them, in turns.

    python benchmarks/bench_batch_report.py [--turns 3] [--base FOLDER] [--grid 8|27]

Each turn runs ``motionpred-batch`` in a fresh process (``python -m motionpred.framework.cli.batch``,
two workers, a temporary ``batch.dir``) on the 8-target grid ``batch.x=30,40 batch.y=-50,-40
batch.z=10,30`` or the 27-target grid ``batch.x=30,35,40 batch.y=-50,-45,-40 batch.z=10,20,30``,
and prints the seconds of solving and of the report that the command printed, the report's share of
the solving, the command's total and the load average (1 min) just before the run.

``--base FOLDER`` runs another tree the same way, in turns with this one: ``FOLDER/motionpred``
holds it (``git archive REV | tar -x -C FOLDER/motionpred``), put first on ``PYTHONPATH``. Each
tree runs once first, untimed (its compiled kernels and byte code).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

GRIDS = {
    8: ["batch.x=30,40", "batch.y=-50,-40", "batch.z=10,30"],
    27: ["batch.x=30,35,40", "batch.y=-50,-45,-40", "batch.z=10,20,30"],
}
PRINTED = re.compile(r"solving ([\d.]+) s wall, report ([\d.]+) s, total ([\d.]+) s")


def environment(base: Path | None) -> dict[str, str]:
    """This environment with ``base`` (if any) first on ``PYTHONPATH``."""
    kept = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    if base is not None:
        kept["PYTHONPATH"] = str(base)
    return kept


def one_batch(base: Path | None, grid: int, folder: Path) -> tuple[float, float, float, float]:
    """(solving s, report s, total s, load average before) of one ``motionpred-batch`` run into ``folder``."""
    load = os.getloadavg()[0]
    command = [sys.executable, "-m", "motionpred.framework.cli.batch", *GRIDS[grid], "batch.workers=2"]
    done = subprocess.run(
        [*command, f"batch.dir={folder}"], env=environment(base), capture_output=True, text=True, check=False
    )
    found = PRINTED.search(done.stdout)
    if done.returncode != 0 or found is None:
        raise SystemExit(f"motionpred-batch failed (exit {done.returncode}): {done.stderr.strip()[-400:]}")
    solving, report, total = (float(value) for value in found.groups())
    return solving, report, total, load


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--turns", type=int, default=3, help="timed runs of each tree, in turns (default 3)")
    parser.add_argument("--base", type=Path, help="a folder holding another tree as motionpred/, run in turns")
    parser.add_argument("--grid", type=int, choices=sorted(GRIDS), default=8, help="targets in the batch (default 8)")
    args = parser.parse_args()
    trees: list[tuple[str, Path | None]] = [("this tree", None)]
    if args.base is not None:
        trees.insert(0, ("base", args.base.resolve()))
    runs: dict[str, list[tuple[float, float, float, float]]] = {label: [] for label, _ in trees}
    with tempfile.TemporaryDirectory() as name:
        for index, (_, base) in enumerate(trees):  # compiled kernels and byte code, once per tree
            one_batch(base, args.grid, Path(name) / f"warm_{index}")
        for turn in range(args.turns):
            for index, (label, base) in enumerate(trees):
                solving, report, total, load = one_batch(base, args.grid, Path(name) / f"turn_{turn}_{index}")
                runs[label].append((solving, report, total, load))
                print(
                    f"{label:9s} {args.grid} targets: solving {solving:5.1f} s, report {report:5.1f} s "
                    f"({report / solving:4.2f} of the solving), total {total:5.1f} s; load average {load:.2f}",
                    flush=True,
                )
    for label, rows in runs.items():
        solving, report, total = (statistics.median(row[k] for row in rows) for k in range(3))
        print(
            f"{label:9s} median of {len(rows)}: solving {solving:.1f} s, report {report:.1f} s "
            f"({report / solving:.2f} of the solving), total {total:.1f} s"
        )


if __name__ == "__main__":
    main()
