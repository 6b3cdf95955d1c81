"""What the exports of the seed run cost: reading the run folder, then each format's files, and their sizes.

Solves the seed (the default config: santos21, 43 instants) once into a temporary folder, then times, with
the libraries already imported (the first call of each, imports included, printed apart):

* read: :func:`motionpred.framework.export.run_motion.load_run_motion` (problem.json, trajectory.csv);
* each format of :data:`motionpred.framework.export.writers.FORMATS` alone
  (:func:`~motionpred.framework.export.writers.write_exports`);
* all: read and every format, as ``motionpred-export RUN --format all`` does after its imports.

Figures are medians of ``--repeat`` calls, in ms.

Run::

    python benchmarks/bench_export.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from motionpred.framework.cli.main import predict
from motionpred.framework.export.run_motion import load_run_motion
from motionpred.framework.export.writers import FORMATS, checked_formats, export_run, write_exports
from motionpred.framework.testing import composed_config


def timed(call: Callable[[], Any], repeat: int) -> tuple[float, float]:
    """The first call's time and the median of ``repeat`` further calls, s."""
    began = time.perf_counter()
    call()
    first = time.perf_counter() - began
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        call()
        times.append(time.perf_counter() - began)
    return first, statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed calls per figure after the first (default 5)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        run = Path(folder)
        predict({**composed_config(), "plots": False}, run)
        first, median = timed(lambda: load_run_motion(run), args.repeat)
        print(f"seed run (santos21, 43 instants); {args.repeat} timed calls after the first, ms")
        print(f"{'read':>8}: {1000 * median:8.1f}   (first call {1000 * first:.1f})")
        motion = load_run_motion(run)
        for name in FORMATS:
            formats = checked_formats("--format", [name])
            first, median = timed(lambda: write_exports(run, motion, formats), args.repeat)
            sizes = ", ".join(
                f"{file.name} {(run / file.name).stat().st_size / 1024:.1f} KiB" for file in FORMATS[name]
            )
            print(f"{name:>8}: {1000 * median:8.1f}   (first call {1000 * first:.1f}; {sizes})")
        every = checked_formats("--format", ["all"])
        first, median = timed(lambda: export_run(run, every), args.repeat)
        print(f"{'all':>8}: {1000 * median:8.1f}   (read and every format)")


if __name__ == "__main__":
    main()
