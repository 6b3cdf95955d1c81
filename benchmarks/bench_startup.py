"""Start-up of the command line: ``motionpred --help``, a config error, a whole run, beside ``python -c pass``.

Each command runs ``--repeats`` times from a temporary folder, with the environment as a user has it
(no thread variables set); the script prints the median and the fastest wall time of each, in
seconds, and what the run imported of torch and pandas (``python -X importtime``), since those two
cost most of a start. Targets: ``--help`` and a config error under 1.5 s; the whole
``motionpred plots=false`` run, the seed's 21-DOF example, under 2 s once the caches are warm.

Then the first solve in a fresh process against the steady solve: ``--repeats`` fresh
processes (the kernel cache warm) each run the seed example through
:func:`motionpred.framework.run.pipeline.run` four times; printed are the medians of the
first run's kernel loading (``kernel_seconds``: numba loading its cached kernels), of the
imports the first solve makes (numba, scipy.linalg and the kernel modules, timed in a
process of their own), of the first run's own solve time (``solve_seconds``, which leaves the
loading out) and of the later runs' solves, and their ratios. ``--compile`` adds a first-ever
compile: the whole run with an empty ``NUMBA_CACHE_DIR``, its wall time and whether it printed
the progress line.

Usage::

    python benchmarks/bench_startup.py [--repeats 5] [--compile]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def motionpred() -> str:
    """The ``motionpred`` console script of this interpreter's environment."""
    found = Path(sys.executable).with_name("motionpred")
    return str(found) if found.exists() else shutil.which("motionpred") or "motionpred"


def timed(command: list[str], folder: Path, repeats: int, expect: int) -> list[float]:
    """Wall times of ``repeats`` runs of ``command`` in ``folder``; each must exit with ``expect``."""
    seconds = []
    environment = {
        key: value
        for key, value in os.environ.items()
        if key not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
    }
    for _ in range(repeats):
        began = time.perf_counter()
        completed = subprocess.run(command, cwd=folder, capture_output=True, text=True, env=environment)
        seconds.append(time.perf_counter() - began)
        if completed.returncode != expect:
            raise SystemExit(
                f"{' '.join(command)} exited {completed.returncode}, expected {expect}: "
                f"{completed.stderr.strip()[-300:]}"
            )
    return seconds


def imported(modules: tuple[str, ...], folder: Path) -> dict[str, bool]:
    """Whether a ``motionpred plots=false`` run imports each of ``modules``."""
    completed = subprocess.run(
        [
            sys.executable,
            "-X",
            "importtime",
            "-m",
            "motionpred.framework",
            "plots=false",
            f"hydra.run.dir={folder / 'importtime'}",
        ],
        cwd=folder,
        capture_output=True,
        text=True,
    )
    names = {line.rsplit("|", 1)[-1].strip() for line in completed.stderr.splitlines() if "|" in line}
    return {module: module in names for module in modules}


#: Four runs of the seed example in one process: the first run's kernel loading and solve, the later solves.
FIRST_AND_STEADY = """
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
config = composed_config(["plots=false"])
results = [run(config).result for _ in range(4)]
print(results[0].kernel_seconds, results[0].solve_seconds, *(r.solve_seconds for r in results[1:]))
"""

#: The imports a first interior-point solve makes, in a fresh process (the framework's own imported first).
SOLVE_IMPORTS = """
import time
import motionpred.framework.run.pipeline
began = time.perf_counter()
import motionpred.framework.numerics.interior_point, motionpred.framework.numerics.lifted_problem
print(time.perf_counter() - began)
"""


def python_output(code: str, environment: dict[str, str] | None = None) -> list[float]:
    """The numbers a fresh ``python -c code`` prints."""
    completed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=environment
    )
    return [float(value) for value in completed.stdout.split()]


def first_and_steady(repeats: int) -> None:
    """Kernel loading, imports, the first run's own solve and the steady solve, medians over fresh processes."""
    runs = [python_output(FIRST_AND_STEADY) for _ in range(repeats)]
    imports = statistics.median(python_output(SOLVE_IMPORTS)[0] for _ in range(repeats))
    loading = statistics.median(values[0] for values in runs)
    first = statistics.median(values[1] for values in runs)
    steady = statistics.median(value for values in runs for value in values[2:])
    print(f"first solve in a fresh process (kernel cache warm; medians of {repeats} processes):")
    print(f"  kernel loading (kernel_seconds)          {1e3 * loading:8.1f} ms  ({loading / steady:5.1f}x steady)")
    print(f"  imports of the solve (numba, scipy, ...) {1e3 * imports:8.1f} ms  ({imports / steady:5.1f}x steady)")
    print(f"  first solve, its own (solve_seconds)     {1e3 * first:8.1f} ms  ({first / steady:5.1f}x steady)")
    print(f"  steady solve (runs 2-4)                  {1e3 * steady:8.1f} ms")


def first_compile(folder: Path) -> None:
    """A whole run with an empty kernel cache: wall time and the progress line."""
    cache = folder / "empty-numba-cache"
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    began = time.perf_counter()
    completed = subprocess.run(
        [motionpred(), "plots=false", f"hydra.run.dir={folder / 'compile'}"],
        cwd=folder,
        capture_output=True,
        text=True,
        env=environment,
    )
    seconds = time.perf_counter() - began
    notice = "compiling the numerical kernels" in completed.stderr
    print(f"first-ever compile (empty cache), whole run: {seconds:.2f} s, progress line printed: {notice}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--compile", action="store_true", help="also time a first-ever compile (empty cache)")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        cases = [
            ("python -c pass", [sys.executable, "-c", "pass"], 0),
            ("motionpred --help", [motionpred(), "--help"], 0),
            ("motionpred n_time=abc (config error)", [motionpred(), "n_time=abc"], 2),
            (
                "motionpred plots=false (seed 21-DOF run)",
                [motionpred(), "plots=false", f"hydra.run.dir={folder / 'run'}"],
                0,
            ),
        ]
        timed(cases[-1][1], folder, 1, 0)  # warm the caches (compiled kernels, byte code) once
        print(f"{'command':45s} {'median s':>9s} {'fastest s':>10s}")
        for label, command, expect in cases:
            seconds = timed(command, folder, args.repeats, expect)
            print(f"{label:45s} {statistics.median(seconds):9.2f} {min(seconds):10.2f}")
        for module, present in imported(("torch", "pytorch_kinematics", "pandas"), folder).items():
            print(f"the run imports {module}: {'yes' if present else 'no'}")
        first_and_steady(args.repeats)
        if args.compile:
            first_compile(folder)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
