"""The lifted primal-dual interior point (:mod:`motionpred.framework.numerics.interior_point`) as a solver plugin."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import open_fraction, positive, positive_integer
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import IterationCallback, Solver, SolveResult, make_result, start_of


@register("solver", "interior_point")
class InteriorPointSolver(Solver):
    """Minimize the objectives subject to the path constraints and the joint limits by the lifted interior point.

    The default solver: the path constraints lifted into hand offsets and balls, the exact Hessian, compiled
    kinematics. The options carry IPOPT's names and meanings
    (:class:`motionpred.framework.numerics.interior_point.InteriorPointOptions`).

    Parameters
    ----------
    tol : float
        Tolerance on the scaled optimality error (default 1e-8).
    max_iter : int
        Iteration limit (default 1000).
    acceptable_tol : float
        Optimality error of an acceptable iterate (default 1e-6).
    acceptable_iter : int
        Acceptable iterations in a row after which the method stops, converged (default 15).
    mu_init : float
        Initial barrier parameter (default 0.1).
    bound_push : float
        How far the start is pushed inside the bounds, relative to ``max(1, |bound|)`` (default 0.01).
    mu_linear_decrease_factor : float
        Factor of the barrier parameter's linear decrease, ``mu <- max(tol / 10, min(mu_linear_decrease_factor mu, mu^1.5))``
        (default 0.2).
    barrier_tol_factor : float
        The barrier parameter decreases once the barrier problem's error is at most ``barrier_tol_factor mu``
        (default 10).
    """

    objective_scaling = True
    every_instant = True

    def __init__(
        self,
        tol: float = 1e-8,
        max_iter: int = 1000,
        acceptable_tol: float = 1e-6,
        acceptable_iter: int = 15,
        mu_init: float = 0.1,
        bound_push: float = 1e-2,
        mu_linear_decrease_factor: float = 0.2,
        barrier_tol_factor: float = 10.0,
    ) -> None:
        from motionpred.framework.numerics.interior_point import InteriorPointOptions

        self.options = InteriorPointOptions(
            tol=positive("solver.tol", tol),
            max_iter=positive_integer("solver.max_iter", max_iter),
            acceptable_tol=positive("solver.acceptable_tol", acceptable_tol),
            acceptable_iter=positive_integer("solver.acceptable_iter", acceptable_iter),
            mu_init=positive("solver.mu_init", mu_init),
            bound_push=positive("solver.bound_push", bound_push),
            kappa_mu=open_fraction("solver.mu_linear_decrease_factor", mu_linear_decrease_factor),
            kappa_eps=positive("solver.barrier_tol_factor", barrier_tol_factor),
        )

    def solve(
        self,
        problem: MotionProblem,
        z0: np.ndarray | None = None,
        callback: IterationCallback | None = None,
        objective_scale: float = 1.0,
    ) -> SolveResult:
        """Solve from ``z0`` with the objective multiplied by ``objective_scale`` (the barrier's path, and so the
        local minimum reached, depends on it; docs/performance.md)."""
        from motionpred.framework.numerics.interior_point import interior_point
        from motionpred.framework.numerics.lifted_problem import LiftedProblem

        began = time.perf_counter()
        lifted = LiftedProblem(problem, objective_scale)
        outcome = interior_point(lifted, start_of(problem, z0), self.options, callback)
        return make_result(problem, outcome, time.perf_counter() - began)
