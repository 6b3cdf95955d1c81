"""Where the time of one ``motionpred plots=false`` run goes, phase by phase, and its first solve against the steady one.

Each repeat is a fresh process (the kernel cache warm, the environment as a user has
it: no thread variables set) that runs the seed's 21-DOF example through the
``motionpred`` console script's own entry (:func:`motionpred.framework.cli.launch.main`,
``plots=false``), with a timer around each phase:

* ``interpreter``: ``python -c pass``, timed in processes of its own;
* ``imports``: importing the command's module (Hydra, OmegaConf, the config code) and the modules
  the job imports as it goes, imported here up front to put timers in them (the pipeline, the
  metrics and the result files, with what they import: the scene's clearance, ...);
* ``plugin registration``: the command-line check that loads the plugin packages and their
  config folders (:func:`~motionpred.framework.config.guard.preflight`);
* ``Hydra compose``: from the check to the job's first line (composing the config, the output folder);
* ``plugin build`` (which imports the solver's numerics: numba, scipy.linalg), ``problem build``
  (its end postures aside), ``posture prediction`` (the run's ``posture_seconds``), ``solve``
  (the solve strategy's wall time): the run (:func:`~motionpred.framework.run.pipeline.run`);
* ``kernel loading``: numba loading its cached kernels during any of the phases of the job
  (:func:`~motionpred.framework.numerics.kernel_timing.kernel_seconds`), left out of each of them;
* ``dense samples``, ``metrics: realism``, ``metrics: criteria``, ``metrics: clearance``, ``metrics: rest``;
* ``writing files``: trajectory.csv, problem.json, result.json;
* ``job: rest``: the rest of the job (checking the scene, the summary);
* ``exit and the rest``: the plain command's wall time (``motionpred plots=false``, timed in
  processes of its own, alternating with the timed ones) less all of the above.

Then the same process solves the seed example four more times
(:func:`~motionpred.framework.run.pipeline.run`): the steady solve, against which the first
solve's own time (``solve_seconds``, kernel loading apart) is given as a ratio.

``--base FOLDER`` times another tree in the same way, alternating with this one process by
process: ``FOLDER/motionpred`` holds it (``git archive REV | tar -x -C FOLDER/motionpred``), put
first on ``PYTHONPATH``.

Usage::

    python benchmarks/bench_first_solve.py [--repeats 5] [--base FOLDER]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Runs the command with timers around its phases, then four steady solves; prints one JSON line.
RUNNER = r"""
import json, sys, time
from functools import wraps

began = time.perf_counter()
spent = {}


def timed(owner, name, phase):
    # each call's wall time goes to spent[phase], numba's loading during it to spent[phase + " kernels"]
    original = getattr(owner, name)

    @wraps(original)
    def wrapper(*args, **kwargs):
        start, kernels = time.perf_counter(), kernel_seconds()
        try:
            return original(*args, **kwargs)
        finally:
            spent[phase] = spent.get(phase, 0.0) + time.perf_counter() - start
            spent[phase + " kernels"] = spent.get(phase + " kernels", 0.0) + kernel_seconds() - kernels

    setattr(owner, name, wrapper)


import motionpred.framework.cli.main as main
import motionpred.framework.results.files as files
from motionpred.framework.cli.launch import main as console_script
import motionpred.framework.results.metrics as metrics
import motionpred.framework.run.pipeline as pipeline
from motionpred.framework.numerics.kernel_timing import kernel_seconds
from motionpred.framework.solve_strategy import SolveStrategy

spent["imports"] = time.perf_counter() - began

timed(main, "preflight", "plugin registration")
timed(main, "predict", "job")
timed(pipeline, "build_plugins", "plugin build")
timed(pipeline, "build_problem", "problem build")
timed(SolveStrategy, "solve", "solve")
timed(metrics, "dense_trajectory", "dense samples")
timed(metrics, "compute_metrics", "metrics")
timed(metrics, "realism_metrics", "metrics: realism")
timed(metrics, "criteria_metrics", "metrics: criteria")
timed(metrics, "collision_metrics", "metrics: clearance")
timed(files, "write_run", "writing files")
solved = []
original_run = pipeline.run


def recording_run(*args, **kwargs):
    outcome = original_run(*args, **kwargs)
    solved.append(outcome.result)
    return outcome


pipeline.run = recording_run
sys.argv = ["motionpred", "plots=false", "hydra.run.dir=" + sys.argv[1]]
command = time.perf_counter()
try:
    console_script()
except SystemExit as stop:
    if stop.code:
        raise
spent["command"] = time.perf_counter() - command
spent["in process"] = time.perf_counter() - began
phases = dict(spent)  # the steady runs below add to spent
first = solved[0]
from motionpred.framework.testing import composed_config

config = composed_config(["plots=false"])
steady = [original_run(config).result.solve_seconds for _ in range(4)]
phases["posture prediction"] = first.posture_seconds
phases["solve_seconds"] = first.solve_seconds
phases["steady solve"] = sorted(steady)[len(steady) // 2]
phases["iterations"] = first.iterations
phases["displacement"] = first.objective
print(json.dumps(phases))
"""

#: The phases printed, in order.
PHASES = (
    "interpreter",
    "imports",
    "plugin registration",
    "Hydra compose",
    "plugin build",
    "posture prediction",
    "problem build",
    "kernel loading",
    "solve",
    "dense samples",
    "metrics: realism",
    "metrics: criteria",
    "metrics: clearance",
    "metrics: rest",
    "writing files",
    "job: rest",
    "exit and the rest",
)


def environment(base: Path | None) -> dict[str, str]:
    """The user's environment without thread variables, with ``base`` first on ``PYTHONPATH``."""
    kept = {
        key: value
        for key, value in os.environ.items()
        if key not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "PYTHONPATH")
    }
    if base is not None:
        kept["PYTHONPATH"] = str(base)
    return kept


def motionpred() -> str:
    """The ``motionpred`` console script of this interpreter's environment."""
    found = Path(sys.executable).with_name("motionpred")
    return str(found) if found.exists() else shutil.which("motionpred") or "motionpred"


def one_process(folder: Path, base: Path | None) -> dict[str, float]:
    """The phases of one fresh process, seconds, and the wall time of a plain run (``wall``)."""
    completed = subprocess.run(
        [sys.executable, "-c", RUNNER, str(folder / "timed")],
        cwd=folder,
        capture_output=True,
        text=True,
        env=environment(base),
    )
    if completed.returncode != 0:
        raise SystemExit(f"the timed run failed: {completed.stderr.strip()[-600:]}")
    spent = json.loads(completed.stdout.strip().splitlines()[-1])
    began = time.perf_counter()
    subprocess.run(
        [motionpred(), "plots=false", f"hydra.run.dir={folder / 'plain'}"],
        cwd=folder,
        capture_output=True,
        check=True,
        env=environment(base),
    )
    spent["wall"] = time.perf_counter() - began
    own = ("plugin build", "problem build", "solve", "dense samples", "metrics", "writing files")
    spent["kernel loading"] = sum(spent[phase + " kernels"] for phase in own)
    spent["job: rest"] = (
        spent["job"] - spent["job kernels"] - sum(spent[phase] - spent[phase + " kernels"] for phase in own)
    )
    for phase in own:
        spent[phase] -= spent[phase + " kernels"]  # numba's loading is a row of its own
    spent["problem build"] -= spent["posture prediction"]
    spent["Hydra compose"] = spent["command"] - spent["plugin registration"] - spent["job"]
    spent["metrics: rest"] = spent["metrics"] - sum(
        spent[p] for p in ("metrics: realism", "metrics: criteria", "metrics: clearance")
    )
    return spent


def interpreter_seconds(repeats: int) -> float:
    """Median wall time of ``python -c pass``."""
    seconds = []
    for _ in range(repeats):
        began = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        seconds.append(time.perf_counter() - began)
    return statistics.median(seconds)


def table(label: str, runs: list[dict[str, float]], interpreter: float) -> dict[str, float]:
    """Print the median of each phase over ``runs``; returns the medians."""
    median = {key: statistics.median(run[key] for run in runs) for key in runs[0]}
    median["interpreter"] = interpreter
    median["exit and the rest"] = median["wall"] - interpreter - median["in process"]
    print(f"\n{label}: medians of {len(runs)} processes")
    print(f"  {'phase':24s} {'seconds':>8s}")
    for phase in PHASES:
        print(f"  {phase:24s} {median[phase]:8.3f}")
    print(f"  {'whole run (wall)':24s} {median['wall']:8.3f}")
    steady = median["steady solve"]
    print(
        f"  first solve {1e3 * median['solve_seconds']:.1f} ms (solve_seconds), steady {1e3 * steady:.1f} ms: "
        f"{median['solve_seconds'] / steady:.2f}x; kernel loading "
        f"{median['kernel loading'] / steady:.1f}x; {int(median['iterations'])} iterations, displacement "
        f"{runs[0]['displacement']!r}"
    )
    return median


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--base", type=Path, help="a folder holding another tree as motionpred/, timed alternately")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    trees: list[tuple[str, Path | None]] = [("this tree", None)]
    if args.base is not None:
        trees.insert(0, (f"base ({args.base})", args.base.resolve()))
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        for _, base in trees:  # warm the caches (compiled kernels, byte code) once per tree
            one_process(folder, base)
        runs: dict[str, list[dict[str, float]]] = {label: [] for label, _ in trees}
        for _ in range(args.repeats):
            for label, base in trees:
                runs[label].append(one_process(folder, base))
        interpreter = interpreter_seconds(args.repeats)
    medians = [table(label, runs[label], interpreter) for label, _ in trees]
    if len(medians) == 2:
        print(f"\nwhole process: {medians[1]['wall'] / medians[0]['wall']:.2f}x the base's")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
