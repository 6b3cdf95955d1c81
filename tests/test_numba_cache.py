"""How the kernels compile: numba's level set on its config (not inherited by child processes), a dense run
compiling no banded kernel, with the seed's optimum, and the compile helper's kernels loaded by a run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from motionpred.framework.numerics import compile_helper
from motionpred.framework.numerics.interior_point import interior_point
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.testing import small_problem
from numba import typeof

#: Solves the seed example in a fresh process with an empty cache; prints numba's level, what a child process
#: finds in NUMBA_OPT, how many signatures of the banded solve, of the dense solve's Python twin and of the kernels'
#: dense solve were compiled, the iterations and the displacement.
DENSE_RUN = """
import subprocess, sys
import numba
from motionpred.framework.numerics import banded, lifted_kernels
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
result = run(composed_config(["plots=false"])).result
child = subprocess.run(
    [sys.executable, "-c", "import os; print(os.environ.get('NUMBA_OPT', 'unset'))"], capture_output=True, text=True
).stdout.strip()
print(
    int(numba.config.OPT), child, len(banded.band_cholesky_solve.signatures),
    len(lifted_kernels.cholesky_solve.signatures), len(lifted_kernels._cholesky_solve.signatures), result.iterations,
    repr(result.objective),
)
"""


@pytest.mark.slow
def test_a_dense_run_compiles_at_level_1_without_the_banded_solve_nor_exporting_numba_opt(tmp_path: Path) -> None:
    environment = {key: value for key, value in os.environ.items() if key != "NUMBA_OPT"}
    environment["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    environment[compile_helper.HELPER_VARIABLE] = "0"  # every kernel compiled here
    completed = subprocess.run(
        [sys.executable, "-c", DENSE_RUN], capture_output=True, text=True, env=environment, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    opt, child, banded_solves, python_solves, kernel_solves, iterations, objective = completed.stdout.split()[-7:]
    assert (opt, child) == ("1", "unset")
    assert (banded_solves, python_solves, kernel_solves) == ("0", "0", "1")  # the kernels' wrapper-less solve only
    assert int(iterations) == 46 and float(objective) == pytest.approx(110.5614, abs=1e-4)  # the seed's optimum


def test_the_helper_compiles_the_signatures_a_dense_solve_calls() -> None:
    problem = small_problem(seed=None)
    interior_point(LiftedProblem(problem, factorization="dense"), problem.maps.z0)
    for dispatcher, arguments in compile_helper.late_kernels():
        assert tuple(typeof(argument) for argument in arguments) in dispatcher.signatures, dispatcher


#: The kernels of the helper that the seed run called: how many loaded from the cache, how many compiled.
HELPED_RUN = """
from motionpred.framework.numerics.compile_helper import late_kernels
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
result = run(composed_config(["plots=false"])).result
stats = [dispatcher.stats for dispatcher, _ in late_kernels()]
print(sum(sum(each.cache_hits.values()) for each in stats), sum(sum(each.cache_misses.values()) for each in stats))
print(result.iterations, repr(result.objective))
"""


@pytest.mark.slow
def test_a_run_loads_what_the_helper_compiled(tmp_path: Path) -> None:
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), compile_helper.HELPER_VARIABLE: "0"}
    helper = [sys.executable, "-m", "motionpred.framework.numerics.compile_helper"]
    subprocess.run(helper, env=environment, check=True, timeout=600)
    completed = subprocess.run(
        [sys.executable, "-c", HELPED_RUN], capture_output=True, text=True, env=environment, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    (hits, misses), (iterations, objective) = (line.split() for line in completed.stdout.strip().split("\n")[-2:])
    assert (int(hits), int(misses)) == (len(compile_helper.late_kernels()), 0)
    assert int(iterations) == 46 and float(objective) == pytest.approx(110.5614, abs=1e-4)


class _Popen:
    """Stands in for subprocess.Popen: records the command and its environment."""

    started: list[tuple[list[str], dict[str, str]]] = []

    def __init__(self, command: list[str], env: dict[str, str], **_) -> None:
        _Popen.started.append((command, env))


@pytest.mark.parametrize(
    "chosen, load, module, starts, cores",
    [
        (None, 1.4, "motionpred.framework.numerics.lifted_kernels", True, 2),
        (None, 1.6, "motionpred.framework.numerics.dh_numba", False, 2),  # less than half a core spare
        (None, 0.0, "motionpred.framework.numerics.dh_numba", False, 1),  # one core: nothing to share
        ("1", 7.5, "motionpred.framework.numerics.lifted_kernels", True, 2),
        ("0", 0.0, "motionpred.framework.numerics.lifted_kernels", False, 2),
        (None, 0.0, "motionpred.framework.dynamics.dh_rnea", False, 2),  # not a kernel the helper compiles
    ],
)
def test_the_helper_starts_once_where_a_core_is_spare_or_as_asked(
    monkeypatch, chosen, load, module, starts, cores
) -> None:
    monkeypatch.setattr(compile_helper, "_STARTED", [])
    monkeypatch.setattr(compile_helper.subprocess, "Popen", _Popen)
    monkeypatch.setattr(compile_helper.atexit, "register", lambda *_: None)
    monkeypatch.setattr(compile_helper.os, "getloadavg", lambda: (load, load, load))
    monkeypatch.setattr(compile_helper.os, "cpu_count", lambda: cores)
    if chosen is None:
        monkeypatch.delenv(compile_helper.HELPER_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(compile_helper.HELPER_VARIABLE, chosen)
    _Popen.started.clear()
    compile_helper.start_helper(module)
    compile_helper.start_helper(module)  # once per process
    assert len(_Popen.started) == int(starts)
    if starts:
        command, environment = _Popen.started[0]
        assert command[1:] == ["-m", "motionpred.framework.numerics.compile_helper"]
        assert environment[compile_helper.HELPER_VARIABLE] == "0"  # the helper starts no helper of its own
