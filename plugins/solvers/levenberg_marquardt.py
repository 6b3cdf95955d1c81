"""Levenberg-Marquardt (:mod:`motionpred.framework.numerics.levenberg_marquardt`) on the penalty formulation."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import positive, positive_integer
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import IterationCallback, SolveResult, make_result, start_of
from motionpred.plugins.solvers.penalty import PenaltyFormulation


@register("solver", "levenberg_marquardt")
class LevenbergMarquardtSolver(PenaltyFormulation):
    """The penalty formulation (:class:`~motionpred.plugins.solvers.penalty.PenaltyFormulation`) by
    Levenberg-Marquardt on its sums of squares: the fast path of the seed's DOT runs.

    Parameters
    ----------
    weight, limit_weight : float
        The penalty formulation's weights.
    ftol_rel : float
        Stop when an accepted step changes the penalized objective by less than ``ftol_rel (1 + |F|)``
        (default 1e-10).
    max_iter : int
        Iteration limit (default 3000).
    """

    def __init__(
        self, weight: float = 1000.0, limit_weight: float = 1.0e4, ftol_rel: float = 1e-10, max_iter: int = 3000
    ) -> None:
        super().__init__(weight, limit_weight)
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.max_iter = positive_integer("solver.max_iter", max_iter)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        from motionpred.framework.numerics.levenberg_marquardt import levenberg_marquardt  # scipy.linalg, on use

        began = time.perf_counter()
        outcome = levenberg_marquardt(
            problem,
            self.penalized_terms(problem),
            start_of(problem, z0),
            lambda z: self.limit_penalty(problem, z),
            self.ftol_rel,
            self.max_iter,
            callback=callback,
        )
        return make_result(problem, outcome, time.perf_counter() - began)
