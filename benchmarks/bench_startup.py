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
loading out) and of the later runs' solves, and their ratios. ``--compile`` adds first-ever
compiles: ``--repeats`` whole runs (``python -m motionpred.framework plots=false``), each with an
empty ``NUMBA_CACHE_DIR`` of its own, with their wall and CPU time (the compile helper's
included), the run's ``kernel_seconds`` (numba holding its compiler lock: loading, here
compiling), the run's own CPU seconds while it holds the lock and, of its lock time, the wall
seconds it waited for kernels the helper compiled (the two add up to about ``kernel_seconds`` on a
quiet machine; under load the run's share of a core is smaller), and whether the progress line was
printed, with the compile helper and without (``MOTIONPRED_COMPILE_HELPER=1`` and ``0``);
``--base FOLDER`` runs the tree in ``FOLDER/motionpred`` (``git archive REV | tar -x -C
FOLDER/motionpred``, put first on ``PYTHONPATH``) in turns with this one (its waits read 0 where
its helper has none). Then one more process with an empty cache, without the helper, lists every
function numba compiled in the seed run, with its CPU seconds less those of the functions
compiled inside it, and the total. ``--only-compile`` skips everything before the compiles.
``--trace-helper`` runs the seed example once more with an empty cache and the helper on, and prints
when (s after the run's first compile) the run began each outermost compile of its own and for how
long, and when each kernel was claimed, by the run or the helper, and marked cached by the helper.

Usage::

    python benchmarks/bench_startup.py [--repeats 5] [--compile [--base FOLDER] [--only-compile]] [--trace-helper]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The compile helper's switch (:mod:`motionpred.framework.numerics.compile_helper`), "0" to compile in one process.
HELPER_VARIABLE = "MOTIONPRED_COMPILE_HELPER"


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


#: Runs the seed example with an empty cache and lists what numba compiled: the CPU seconds of each compilation
#: less those of the compilations inside it (a kernel's callees, numpy's functions), as ``seconds name signature``.
COMPILE_LIST = """
import time
from numba.core import event
open_ = []
rows = []

class Compiles(event.Listener):
    def on_start(self, event_):
        open_.append([time.process_time(), 0.0])

    def on_end(self, event_):
        began, inner = open_.pop()
        seconds = time.process_time() - began
        if open_:
            open_[-1][1] += seconds
        signature = ", ".join(str(kind) for kind in event_.data["args"])
        rows.append((seconds - inner, event_.data["dispatcher"].py_func.__qualname__, signature))

event.register("numba:compile", Compiles())
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
run(composed_config(["plots=false"]))
for seconds, name, signature in sorted(rows, reverse=True):
    print(f"{seconds:.3f} {name} ({signature[:90]})")
"""


#: Runs ``python -m motionpred.framework`` with the arguments given, and at its exit writes to stderr the CPU seconds
#: this process spent holding numba's compiler lock (outermost holds) and the wall seconds of that it waited for
#: the compile helper (``wait_for_helper``, where the tree has it), as ``COMPILE-CPU seconds WAITED seconds``.
RUN_WITH_COMPILE_CPU = """
import atexit, runpy, sys, time
from numba.core import event
from motionpred.framework.numerics import compile_helper
held = [0, 0.0, 0.0]  # depth, the CPU clock where the outermost hold began, CPU seconds held


class Held(event.Listener):
    def on_start(self, event_):
        if held[0] == 0:
            held[1] = time.process_time()
        held[0] += 1

    def on_end(self, event_):
        held[0] -= 1
        if held[0] == 0:
            held[2] += time.process_time() - held[1]


event.register("numba:compiler_lock", Held())
waited = [0.0]
if hasattr(compile_helper, "wait_for_helper"):
    wait_for_helper = compile_helper.wait_for_helper

    def timed_wait(key):
        began = time.perf_counter()
        try:
            return wait_for_helper(key)
        finally:
            waited[0] += time.perf_counter() - began

    compile_helper.wait_for_helper = timed_wait
atexit.register(lambda: print(f"COMPILE-CPU {held[2]:.3f} WAITED {waited[0]:.3f}", file=sys.stderr, flush=True))
sys.argv = ["motionpred", *sys.argv[1:]]
runpy.run_module("motionpred.framework", run_name="__main__")
"""


def first_compile(
    folder: Path, base: Path | None, helper: bool, index: int
) -> tuple[float, float, float, float, float, bool]:
    """A whole run with an empty kernel cache (with the compile helper, or without): wall time, CPU time (the
    helper's included), ``kernel_seconds``, the run's own CPU while compiling, its waits for the helper (s), the
    progress line."""
    cache = folder / f"empty-numba-cache-{index}"
    environment = {
        key: value
        for key, value in os.environ.items()
        if key not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "PYTHONPATH", "NUMBA_OPT")
    }
    environment["NUMBA_CACHE_DIR"] = str(cache)
    environment[HELPER_VARIABLE] = "1" if helper else "0"
    if base is not None:
        environment["PYTHONPATH"] = str(base)
    output = folder / f"compile-{index}"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    completed = subprocess.run(
        [sys.executable, "-c", RUN_WITH_COMPILE_CPU, "plots=false", f"hydra.run.dir={output}"],
        cwd=folder,
        capture_output=True,
        text=True,
        env=environment,
    )
    seconds = time.perf_counter() - began
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if completed.returncode != 0:
        raise SystemExit(f"the first compile's run failed: {completed.stderr.strip()[-300:]}")
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    kernels = json.loads((output / "result.json").read_text())["metrics"]["kernel_seconds"]
    own = completed.stderr.rsplit("COMPILE-CPU", 1)[-1].split()
    notice = "compiling the numerical kernels" in completed.stderr
    return seconds, cpu, kernels, float(own[0]), float(own[2]), notice


def first_compiles(folder: Path, base: Path | None, repeats: int) -> None:
    """``repeats`` first-ever compiles of this tree, with its compile helper and without (and of ``base``), in
    turns, then the list of one without the helper."""
    trees = [("this tree, compile helper on", None, True), ("this tree, no compile helper", None, False)]
    trees += [(f"base {base}", base, True)] if base is not None else []
    print(
        "first-ever compile, whole run with an empty cache: wall s, CPU s (helper included), kernel_seconds, "
        "the run's own compile CPU s, its waits for the helper s, progress line"
    )
    for repeat in range(repeats):
        for number, (label, tree, helper) in enumerate(trees):
            seconds, cpu, kernels, own, waited, notice = first_compile(
                folder, tree, helper, len(trees) * repeat + number
            )
            load = os.getloadavg()[0]
            print(
                f"  {label:30s} {seconds:6.2f} {cpu:6.2f} {kernels:6.2f} {own:6.2f} {waited:6.2f}  {notice}"
                f"  (load {load:.2f})"
            )
    environment = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "NUMBA_OPT")}
    environment["NUMBA_CACHE_DIR"] = str(folder / "empty-numba-cache-list")
    environment[HELPER_VARIABLE] = "0"
    listing = subprocess.run(
        [sys.executable, "-c", COMPILE_LIST], cwd=folder, capture_output=True, text=True, env=environment, check=True
    ).stdout.splitlines()
    total = sum(float(line.split()[0]) for line in listing)
    print(f"what this tree compiles in the seed run: {len(listing)} functions, {total:.2f} s CPU")
    for line in listing:
        print(f"  {line}")


#: The seed run with the helper on: the run's outermost compiles (``compile START SECONDS NAME``) and the claims
#: folder's files by time (``claim TIME OWNER KEY`` and ``cached TIME KEY``), seconds after the first compile.
TRACE_HELPER = """
import os, time
from numba.core import event
from motionpred.framework.numerics import compile_helper
began, compiles = [], []


class Compiles(event.Listener):
    def on_start(self, event_):
        began.append(time.time())

    def on_end(self, event_):
        start = began.pop()
        if not began:
            compiles.append((start, time.time() - start, event_.data["dispatcher"].py_func.__qualname__))


event.register("numba:compile", Compiles())
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
result = run(composed_config(["plots=false"])).result
first = compiles[0][0]
for start, seconds, name in compiles:
    print(f"compile {start - first:6.2f} {seconds:5.2f} {name}")
helper, folder, _ = compile_helper._STARTED[0]
helper.wait()
for path in sorted(folder.iterdir(), key=lambda path: path.stat().st_mtime):
    when, name = path.stat().st_mtime - first, path.name.split("-")[0].rsplit(".", 1)[-1]
    if path.suffix == ".done":
        print(f"cached  {when:6.2f}       {name}")
    else:
        owner = "run" if path.read_text() == str(os.getpid()) else "helper"
        print(f"claim   {when:6.2f} {owner:6s} {name}")
print(f"kernel_seconds {result.kernel_seconds:.2f}")
"""


def trace_helper(folder: Path) -> None:
    """One seed run with an empty cache and the helper on: who compiled what, when (:data:`TRACE_HELPER`)."""
    environment = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "NUMBA_OPT")}
    environment["NUMBA_CACHE_DIR"] = str(folder / "empty-numba-cache-trace")
    environment[HELPER_VARIABLE] = "1"
    load = os.getloadavg()[0]
    traced = subprocess.run(
        [sys.executable, "-c", TRACE_HELPER], cwd=folder, capture_output=True, text=True, env=environment, check=True
    )
    print(f"the run and its helper, s after the run's first compile (load {load:.2f}):")
    for line in traced.stdout.splitlines():
        print(f"  {line}")


def startup(folder: Path, repeats: int) -> None:
    """The commands' wall times, what a run imports, and the first solve in a fresh process against the steady one."""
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
        seconds = timed(command, folder, repeats, expect)
        print(f"{label:45s} {statistics.median(seconds):9.2f} {min(seconds):10.2f}")
    for module, present in imported(("torch", "pytorch_kinematics", "pandas"), folder).items():
        print(f"the run imports {module}: {'yes' if present else 'no'}")
    first_and_steady(repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--compile", action="store_true", help="also time first-ever compiles (empty caches)")
    parser.add_argument("--base", type=Path, help="with --compile: a tree to compile in turns (FOLDER/motionpred)")
    parser.add_argument("--only-compile", action="store_true", help="time the compiles (and the trace) only")
    parser.add_argument("--trace-helper", action="store_true", help="who compiled what, when, in a run with the helper")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        if not args.only_compile:
            startup(folder, args.repeats)
        if args.compile:
            first_compiles(folder, args.base, args.repeats)
        if args.trace_helper:
            trace_helper(folder)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
