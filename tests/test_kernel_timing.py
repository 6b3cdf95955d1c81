"""The clock of kernel loading and compiling, and the notice of a first compilation."""

from __future__ import annotations

import io
import time

import numpy as np
from motionpred.framework.numerics import kernel_timing, numba_cache  # noqa: F401  (numba_cache starts the clock)
from motionpred.framework.solve_strategy import SolveStrategy, StrategySettings
from motionpred.framework.solver import Solver, SolveResult, SolveStatus
from motionpred.framework.testing import small_problem
from numba import njit


def fresh_kernel():
    """A kernel numba has not compiled yet (a new function object each call, not cached)."""

    @njit(cache=False)
    def doubled(values):  # pragma: no cover - compiled
        return 2.0 * values

    return doubled


def test_a_compilation_is_timed_and_announced_once() -> None:
    stream = io.StringIO()
    kernel_timing.announce_compiles(stream)
    kernel = fresh_kernel()
    before = kernel_timing.kernel_seconds()
    began = time.perf_counter()
    np.testing.assert_array_equal(kernel(np.ones(3)), [2.0, 2.0, 2.0])
    elapsed = time.perf_counter() - began
    compiled = kernel_timing.kernel_seconds() - before
    assert 0.0 < compiled <= elapsed
    kernel(np.ones(3))  # compiled: no more time on the clock
    assert kernel_timing.kernel_seconds() - before == compiled
    fresh_kernel()(np.ones(2))  # a second compilation: the notice was written once
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("motionpred: compiling the numerical kernels")
    assert numba_cache.cache_folder().name in lines[0]


def test_a_compilation_skips_the_streams_of_runs_that_ended() -> None:
    ended, live = io.StringIO(), io.StringIO()
    kernel_timing.announce_compiles(ended)
    ended.close()  # a run's captured stderr, closed when the run ended
    kernel_timing.announce_compiles(live)
    fresh_kernel()(np.ones(2))
    assert live.getvalue().startswith("motionpred: compiling the numerical kernels")


class CompilingSolver(Solver):
    """A solver whose solve compiles a kernel and reports its whole wall time."""

    plugin_name = "compiling"

    def solve(self, problem, z0=None, callback=None) -> SolveResult:
        began = time.perf_counter()
        fresh_kernel()(np.ones(2))
        self.wall = time.perf_counter() - began
        return SolveResult(
            z=np.zeros(1),
            q=np.zeros((1, 1)),
            status=SolveStatus.CONVERGED,
            success=True,
            message="",
            iterations=1,
            evaluations=1,
            objective=0.0,
            max_violation=0.0,
            solve_seconds=self.wall,
        )


def test_solve_times_leave_out_kernel_compilation() -> None:
    solver = CompilingSolver()
    before = kernel_timing.kernel_seconds()
    result = SolveStrategy(solver, StrategySettings(retries=0, fallback="none", path_fit=False)).solve(small_problem())
    compiled = kernel_timing.kernel_seconds() - before
    assert compiled > 0.0
    assert result.solve_seconds == solver.wall - compiled
