"""IPOPT on the lifted problem (:mod:`motionpred.framework.numerics.ipopt_lifted`) as a solver plugin."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import positive, positive_integer
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import IterationCallback, Solver, SolveResult, make_result, start_of


@register("solver", "ipopt")
class IpoptSolver(Solver):
    """Minimize the objectives subject to the path constraints, the joint limits and the terms imposed as
    constraints (``objective.clearance.as_constraint=true``) by IPOPT itself.

    The same lifted problem as ``interior_point`` solves, so that IPOPT's result is the reference the interior
    point is measured against. Needs the optional cyipopt (``pip install 'motionpred[ipopt]'``), checked
    when the solver is built.

    Parameters
    ----------
    tol : float
        IPOPT's ``tol`` (default 1e-8).
    max_iter : int
        IPOPT's ``max_iter`` (default 1000).
    acceptable_tol : float
        IPOPT's ``acceptable_tol`` (default 1e-6, IPOPT's).
    acceptable_iter : int
        IPOPT's ``acceptable_iter`` (default 15, IPOPT's).
    """

    objective_scaling = True
    every_instant = True
    term_constraints = True

    def __init__(
        self, tol: float = 1e-8, max_iter: int = 1000, acceptable_tol: float = 1e-6, acceptable_iter: int = 15
    ) -> None:
        from motionpred.framework.numerics.ipopt_lifted import require_cyipopt

        require_cyipopt("solver")
        self.tol = positive("solver.tol", tol)
        self.max_iter = positive_integer("solver.max_iter", max_iter)
        self.acceptable_tol = positive("solver.acceptable_tol", acceptable_tol)
        self.acceptable_iter = positive_integer("solver.acceptable_iter", acceptable_iter)

    def solve(
        self,
        problem: MotionProblem,
        z0: np.ndarray | None = None,
        callback: IterationCallback | None = None,
        objective_scale: float = 1.0,
    ) -> SolveResult:
        """Solve from ``z0`` with the objective multiplied by ``objective_scale``."""
        from motionpred.framework.numerics.ipopt_lifted import ipopt_lifted
        from motionpred.framework.numerics.lifted_problem import LiftedProblem

        began = time.perf_counter()
        options = {"acceptable_tol": self.acceptable_tol, "acceptable_iter": self.acceptable_iter}
        outcome = ipopt_lifted(
            LiftedProblem(problem, objective_scale), start_of(problem, z0), self.tol, self.max_iter, options, callback
        )
        return make_result(problem, outcome, time.perf_counter() - began)
