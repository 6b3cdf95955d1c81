"""SLSQP on the constrained formulation, by scipy and by nlopt: one solver plugin each, with its library's options."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import positive, positive_integer
from motionpred.framework.numerics.optimizers import Inequality, nlopt_minimize, scipy_minimize
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import IterationCallback, Solver, SolveResult, iterate_reporter, make_result, start_of

#: nlopt's tolerances on the sampled joint limits (rad, cm) and on the rows of the constraint terms (cm for a
#: clearance); the path's is 1e-3 eps.
LIMIT_TOLERANCE = 1e-9
TERM_TOLERANCE = 1e-6


def inequalities(problem: MotionProblem) -> list[Inequality]:
    """The path constraints, the sampled joint limits and the rows of the terms imposed as constraints (e.g. the
    arm's clearances) as ``c(z) <= 0`` (the limits and the terms' rows only where there are some)."""
    constraints: list[Inequality] = [problem.distance_constraints]
    a, b = problem.limit_constraints()
    if a.shape[0]:
        constraints.append(lambda z: (a @ z - b, a))
    if problem.constraint_terms:
        constraints.append(problem.term_constraints)
    return constraints


@register("solver", "scipy_slsqp")
class ScipySLSQPSolver(Solver):
    """scipy's SLSQP (``scipy.optimize.minimize(method="SLSQP")``) on the path constraints, the joint limits and
    the terms imposed as constraints.

    Parameters
    ----------
    ftol : float
        scipy's ``ftol``: precision goal for the objective in the stopping criterion (default 1e-6).
    maxiter : int
        scipy's ``maxiter`` (default 1000).
    """

    term_constraints = True

    def __init__(self, ftol: float = 1e-6, maxiter: int = 1000) -> None:
        self.ftol = positive("solver.ftol", ftol)
        self.maxiter = positive_integer("solver.maxiter", maxiter)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        start = start_of(problem, z0)
        began = time.perf_counter()
        outcome = scipy_minimize(
            "SLSQP",
            problem.objective,
            start,
            problem.maps.lower,
            problem.maps.upper,
            inequalities(problem),
            max_iter=self.maxiter,
            ftol=self.ftol,
            on_iterate=None if callback is None else iterate_reporter(problem, start, callback),
        )
        return make_result(problem, outcome, time.perf_counter() - began)


@register("solver", "nlopt_slsqp")
class NloptSLSQPSolver(Solver):
    """nlopt's LD_SLSQP on the path constraints (tolerance 1e-3 eps), the joint limits (1e-9) and the terms
    imposed as constraints (1e-6).

    nlopt reports no iterations: no convergence trace.

    Parameters
    ----------
    ftol_rel, xtol_rel : float
        nlopt's relative tolerances on the objective and the design variables (defaults 1e-6, 1e-8).
    maxeval : int
        nlopt's evaluation limit (default 1000).
    """

    term_constraints = True

    def __init__(self, ftol_rel: float = 1e-6, xtol_rel: float = 1e-8, maxeval: int = 1000) -> None:
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.xtol_rel = positive("solver.xtol_rel", xtol_rel)
        self.maxeval = positive_integer("solver.maxeval", maxeval)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        began = time.perf_counter()
        constraints = inequalities(problem)
        tolerances = [1e-3 * problem.eps] + [LIMIT_TOLERANCE] * (len(constraints) - 1)
        if problem.constraint_terms:
            tolerances[-1] = TERM_TOLERANCE
        outcome = nlopt_minimize(
            "LD_SLSQP",
            problem.objective,
            start_of(problem, z0),
            problem.maps.lower,
            problem.maps.upper,
            list(zip(constraints, tolerances)),
            ftol_rel=self.ftol_rel,
            xtol_rel=self.xtol_rel,
            max_evaluations=self.maxeval,
        )
        return make_result(problem, outcome, time.perf_counter() - began)
