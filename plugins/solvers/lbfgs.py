"""L-BFGS on the penalty formulation, by scipy (L-BFGS-B) and by nlopt (LD_LBFGS): one solver plugin each."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import positive, positive_integer
from motionpred.framework.numerics.optimizers import nlopt_minimize, scipy_minimize
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import IterationCallback, SolveResult, iterate_reporter, make_result, start_of
from motionpred.plugins.solvers.penalty import PenaltyFormulation


@register("solver", "scipy_lbfgsb")
class ScipyLBFGSBSolver(PenaltyFormulation):
    """The penalty formulation by scipy's L-BFGS-B (``scipy.optimize.minimize(method="L-BFGS-B")``).

    Parameters
    ----------
    weight, limit_weight : float
        The penalty formulation's weights.
    ftol, gtol : float
        scipy's ``ftol`` and ``gtol`` (defaults 1e-10, 1e-9).
    maxiter : int
        scipy's ``maxiter`` (default 3000).
    """

    def __init__(
        self,
        weight: float = 1000.0,
        limit_weight: float = 1.0e4,
        ftol: float = 1e-10,
        gtol: float = 1e-9,
        maxiter: int = 3000,
    ) -> None:
        super().__init__(weight, limit_weight)
        self.ftol = positive("solver.ftol", ftol)
        self.gtol = positive("solver.gtol", gtol)
        self.maxiter = positive_integer("solver.maxiter", maxiter)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        terms = self.penalized_terms(problem)
        start = start_of(problem, z0)
        began = time.perf_counter()
        reporter = None
        if callback is not None:
            reporter = iterate_reporter(problem, start, callback, lambda z: self.penalized(problem, terms, z)[0])
        outcome = scipy_minimize(
            "L-BFGS-B",
            lambda z: self.penalized(problem, terms, z),
            start,
            problem.maps.lower,
            problem.maps.upper,
            max_iter=self.maxiter,
            ftol=self.ftol,
            gtol=self.gtol,
            on_iterate=reporter,
        )
        return make_result(problem, outcome, time.perf_counter() - began)


@register("solver", "nlopt_lbfgs")
class NloptLBFGSSolver(PenaltyFormulation):
    """The penalty formulation by nlopt's LD_LBFGS (nlopt reports no iterations: no convergence trace).

    Parameters
    ----------
    weight, limit_weight : float
        The penalty formulation's weights.
    ftol_rel : float
        nlopt's relative tolerance on the objective (default 1e-10).
    maxeval : int
        nlopt's evaluation limit (default 3000).
    """

    def __init__(
        self, weight: float = 1000.0, limit_weight: float = 1.0e4, ftol_rel: float = 1e-10, maxeval: int = 3000
    ) -> None:
        super().__init__(weight, limit_weight)
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.maxeval = positive_integer("solver.maxeval", maxeval)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        terms = self.penalized_terms(problem)
        began = time.perf_counter()
        outcome = nlopt_minimize(
            "LD_LBFGS",
            lambda z: self.penalized(problem, terms, z),
            start_of(problem, z0),
            problem.maps.lower,
            problem.maps.upper,
            ftol_rel=self.ftol_rel,
            max_evaluations=self.maxeval,
        )
        return make_result(problem, outcome, time.perf_counter() - began)
