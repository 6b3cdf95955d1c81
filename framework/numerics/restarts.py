"""Multi-start: solve from the initial guess and from perturbed copies of it, keep the best result.

Motion problems have local minima close together, and which one a solver
reaches can change with perturbations of the start far below any physical
meaning (docs/performance.md, section Local minima); solving from a few
perturbed starts makes the optimum reported less a matter of chance.
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.numerics.kernel_timing import kernel_seconds
from motionpred.framework.problem import MotionProblem
from motionpred.framework.solver import Solver, SolveResult, ranking


def perturbed_starts(start: np.ndarray, count: int, scale: float, seed: int = 0) -> list[np.ndarray]:
    """``count`` copies of ``start`` (N,) plus Gaussian noise of standard deviation ``scale``, from ``seed``."""
    rng = np.random.default_rng(seed)
    return [start + scale * rng.standard_normal(start.shape[0]) for _ in range(count)]


def solve_with_restarts(
    solver: Solver, problem: MotionProblem, restarts: int = 0, scale: float = 1e-4, seed: int = 0
) -> SolveResult:
    """Solve from ``problem.maps.z0`` and from ``restarts`` copies perturbed by Gaussian noise of ``scale``.

    Parameters
    ----------
    solver : Solver
    problem : MotionProblem
    restarts : int
        Perturbed starts besides the initial guess; 0 is one plain solve.
    scale : float
        Standard deviation of the perturbations of the design variables (rad for
        joint-angle coefficients).
    seed : int
        Seed of the perturbations, so that a run can be repeated exactly.

    Returns
    -------
    SolveResult
        The best result (:func:`motionpred.framework.solver.ranking`: the successful one of
        lowest objective, else the one nearest to feasible). Its ``iterations``,
        ``evaluations`` and ``solve_seconds`` are those of all starts together (the
        work the run did, counted as the ``sqp`` solver counts its attempts), and ``starts`` lists every
        start's objective, success, iterations and time. The times leave out the loading and compiling of
        compiled kernels (:mod:`motionpred.framework.numerics.kernel_timing`).
    """
    starts = [problem.maps.z0] + perturbed_starts(problem.maps.z0, restarts, scale, seed)
    results = [_solve_without_loading(solver, problem, start) for start in starts]
    best = min(results, key=ranking)
    if restarts:
        best.starts = [
            {
                "objective": result.objective,
                "success": result.success,
                "iterations": result.iterations,
                "solve_seconds": result.solve_seconds,
            }
            for result in results
        ]
        best.iterations = sum(result.iterations for result in results)
        best.evaluations = sum(result.evaluations for result in results)
        best.solve_seconds = sum(result.solve_seconds for result in results)
    return best


def _solve_without_loading(solver: Solver, problem: MotionProblem, start: np.ndarray) -> SolveResult:
    """``solver.solve(problem, start)``, with the time numba spent loading or compiling kernels during it taken
    out of its ``solve_seconds``."""
    loaded = kernel_seconds()
    result = solver.solve(problem, start)
    result.solve_seconds -= kernel_seconds() - loaded
    return result
