"""How the kernels compile: numba's level set on its config (not inherited by child processes), a dense run
compiling no banded kernel, with the seed's optimum, the compile helper's kernels loaded by a run, and each kernel
claimed and compiled by one process, the run or its helper, with the same solution to the bit."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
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
    monkeypatch, tmp_path, chosen, load, module, starts, cores
) -> None:
    claims = tmp_path / "claims"
    monkeypatch.setattr(compile_helper, "_STARTED", [])
    monkeypatch.setattr(compile_helper.tempfile, "mkdtemp", lambda prefix: claims.mkdir() or str(claims))
    monkeypatch.setattr(compile_helper.subprocess, "Popen", _Popen)
    monkeypatch.setattr(compile_helper.atexit, "register", lambda *_: None)
    monkeypatch.setattr(compile_helper.os, "getloadavg", lambda: (load, load, load))
    monkeypatch.setattr(compile_helper.os, "cpu_count", lambda: cores)
    if chosen is None:
        monkeypatch.delenv(compile_helper.HELPER_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(compile_helper.HELPER_VARIABLE, chosen)
    _Popen.started.clear()
    compile_helper.start_helper(module, "module.first_kernel-0123")
    compile_helper.start_helper(module)  # once per process
    assert len(_Popen.started) == int(starts)
    if starts:
        command, environment = _Popen.started[0]
        assert command[1:] == ["-m", "motionpred.framework.numerics.compile_helper"]
        assert environment[compile_helper.HELPER_VARIABLE] == "0"  # the helper starts no helper of its own
        assert environment[compile_helper.CLAIMS_VARIABLE] == str(claims)
        assert (claims / "module.first_kernel-0123").read_text() == str(os.getpid())  # the run compiles that one
    else:
        assert not claims.exists()


class _Helper:
    """Stands in for the helper's Popen: running until ``ended`` is set."""

    def __init__(self) -> None:
        self.ended = False

    def poll(self) -> int | None:
        return 0 if self.ended else None


def test_a_kernel_is_claimed_once_by_the_process_that_claims_it_first(tmp_path: Path) -> None:
    assert compile_helper.claim(tmp_path, "module.kernel")
    assert not compile_helper.claim(tmp_path, "module.kernel")
    assert (tmp_path / "module.kernel").read_text() == str(os.getpid())


def test_without_a_helper_the_run_claims_nothing_and_compiles(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setattr(compile_helper, "_STARTED", [])
    assert not compile_helper.wait_for_helper("module.kernel")


def test_a_forked_process_neither_claims_nor_waits_where_its_parent_started_the_helper(monkeypatch, tmp_path) -> None:
    monkeypatch.setattr(compile_helper, "_STARTED", [(_Helper(), tmp_path, os.getpid() + 1)])
    assert not compile_helper.wait_for_helper("module.kernel")
    assert list(tmp_path.iterdir()) == []  # the parent and its helper find the kernel unclaimed


def test_a_kernel_nobody_claimed_is_claimed_by_the_run_and_compiled_there(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setattr(compile_helper, "_STARTED", [(_Helper(), tmp_path, os.getpid())])
    assert not compile_helper.wait_for_helper("module.kernel")
    assert (tmp_path / "module.kernel").read_text() == str(os.getpid())
    assert not compile_helper.claim(tmp_path, "module.kernel")  # the helper, claiming it next, passes it by


def test_the_run_waits_for_a_kernel_the_helper_compiles_and_loads_it(monkeypatch, tmp_path: Path) -> None:
    helper = _Helper()
    monkeypatch.setattr(compile_helper, "_STARTED", [(helper, tmp_path, os.getpid())])
    signature = ("float64",)  # the argument types (numba's)
    key = compile_helper.claim_key("module.kernel", signature)
    (tmp_path / key).write_text("1")  # claimed by the helper
    cached: list[str] = []
    looked_up: list[tuple[str, ...]] = []

    class Cache:  # numba's cache of the kernel: empty until the helper has written it
        def load_overload(self, signature, target_context):
            looked_up.append(signature)
            return cached[0] if cached else None

        folder = "where numba keeps it"

    def helper_finishes() -> None:
        time.sleep(0.05)
        cached.append("compiled kernel")
        (tmp_path / f"{key}.done").touch()

    finisher = threading.Thread(target=helper_finishes)
    finisher.start()
    shared = compile_helper.SharedCache(Cache(), "module.kernel")
    assert shared.load_overload(signature, None) == "compiled kernel"
    finisher.join()
    assert looked_up == [signature, signature]  # once before waiting, once after
    assert shared.folder == "where numba keeps it"  # everything else is numba's cache's


def test_the_run_compiles_a_kernel_the_helper_claimed_but_ended_without(monkeypatch, tmp_path: Path) -> None:
    helper = _Helper()
    helper.ended = True
    monkeypatch.setattr(compile_helper, "_STARTED", [(helper, tmp_path, os.getpid())])
    (tmp_path / "module.kernel").write_text("1")
    assert not compile_helper.wait_for_helper("module.kernel")
    (tmp_path / "module.kernel.done").touch()  # it had cached it before it ended
    assert compile_helper.wait_for_helper("module.kernel")


#: The seed run with an empty cache, the helper on where the argument says: the displacement and the solution
#: (hex), then, with the helper, for each kernel claimed, who claimed it (run/helper), whether it was marked done, and
#: the run's cache misses (compilations) and hits (loads) of that kernel.
SHARED_RUN = """
import os, sys
from motionpred.framework.numerics import compile_helper
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
result = run(composed_config(["plots=false"])).result
print(repr(result.objective), result.iterations, result.z.tobytes().hex())
from numba import typeof
for helper, folder, _ in compile_helper._STARTED:
    helper.wait()
    for dispatcher, arguments in compile_helper.late_kernels():
        signature = tuple(typeof(argument) for argument in arguments)
        key = compile_helper.claim_key(compile_helper.kernel_name(dispatcher), signature)
        if (folder / key).exists():
            owner = "run" if (folder / key).read_text() == str(os.getpid()) else "helper"
            done = (folder / (key + ".done")).exists()
            misses, hits = dispatcher.stats.cache_misses[signature], dispatcher.stats.cache_hits[signature]
            print(compile_helper.kernel_name(dispatcher), owner, done, misses, hits)
"""


@pytest.mark.slow
def test_with_the_helper_each_kernel_compiles_once_and_the_solution_is_the_same_to_the_bit(tmp_path: Path) -> None:
    outputs = []
    for helper in ("0", "1"):
        environment = {
            **os.environ,
            "NUMBA_CACHE_DIR": str(tmp_path / f"cache-{helper}"),
            compile_helper.HELPER_VARIABLE: helper,
        }
        completed = subprocess.run(
            [sys.executable, "-c", SHARED_RUN], capture_output=True, text=True, env=environment, timeout=600
        )
        assert completed.returncode == 0, completed.stderr
        outputs.append(completed.stdout.strip().split("\n"))
    alone, shared = outputs
    assert shared[0] == alone[0] and alone[0].split()[1] == "46"  # objective, iterations and z to the bit
    rows = [line.split() for line in shared[1:]]
    assert len(rows) == len(compile_helper.late_kernels())  # every kernel of the helper's list was claimed
    owners = {owner for _, owner, _, _, _ in rows}
    assert owners == {"run", "helper"}  # both compiled some of them (the Newton direction, the helper's first)
    for name, owner, done, misses, hits in rows:
        if owner == "helper":  # compiled there, marked done, loaded by the run, which compiled nothing of it
            assert (done, misses, hits) == ("True", "0", "1"), name
        else:  # compiled by the run only
            assert (done, misses, hits) == ("False", "1", "0"), name
    assert ("motionpred.framework.numerics.lifted_kernels.newton_direction", "helper") in {
        (name, owner) for name, owner, *_ in rows
    }


def test_a_compilation_is_claimed_by_its_kernel_and_argument_types() -> None:
    dense, banded = (np.zeros((2, 2), order="F"), None), (np.zeros((2, 2), order="F"), np.zeros(2, dtype=np.intp))
    keys = {
        compile_helper.claim_key("module.kernel", tuple(typeof(value) for value in case)) for case in (dense, banded)
    }
    assert len(keys) == 2 and all(key.startswith("module.kernel-") for key in keys)
    again = compile_helper.claim_key("module.kernel", tuple(typeof(value) for value in dense))
    assert again in keys  # the same types, in another process too (a digest of their names)
