"""A solver plugin: a quadratic penalty whose weight grows until the path constraints hold."""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import (
    FEASIBILITY_SLACK,
    IterationCallback,
    Solver,
    SolveResult,
    SolverOutcome,
    SolveStatus,
    make_result,
)
from scipy.optimize import minimize


@register("solver", "continuation")
class PenaltyContinuation(Solver):
    """L-BFGS-B on f + mu * (sum_j max(0, c_j)^2 + sum max(0, A z - b)^2), mu grown until every constraint holds.

    ``c_j = ||x_j - p_j||^2 - eps`` are the path constraints, ``A z <= b`` the
    sampled joint limits (if any); the bounds on z are kept exactly. Each round
    starts from the last one's result.

    Parameters
    ----------
    weight : float
        mu of the first round.
    growth : float
        Factor on mu from one round to the next (> 1).
    max_rounds : int
        Rounds before giving up.
    """

    def __init__(self, weight: float = 10.0, growth: float = 10.0, max_rounds: int = 15) -> None:
        if not weight > 0 or not growth > 1 or max_rounds < 1:
            raise UserError(
                f"solver: need weight > 0, growth > 1, max_rounds >= 1; got {weight!r}, {growth!r}, {max_rounds!r}"
            )
        self.weight, self.growth, self.max_rounds = weight, growth, max_rounds

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        lower, upper = problem.maps.lower, problem.maps.upper
        z = np.clip(problem.maps.z0 if z0 is None else z0, lower, upper)
        bounds = list(zip(np.where(np.isfinite(lower), lower, None), np.where(np.isfinite(upper), upper, None)))
        a, b = problem.limit_constraints()
        weight, iterations, evaluations = self.weight, 0, 0
        began = time.perf_counter()

        def penalized(x: np.ndarray) -> tuple[float, np.ndarray]:
            value, grad = problem.objective(x)
            values, jacobian = problem.distance_constraints(x)
            excess, over = np.maximum(values, 0.0), np.maximum(a @ x - b, 0.0)
            value += weight * (excess @ excess + over @ over)
            return value, grad + 2.0 * weight * (excess @ jacobian + over @ a)

        for rounds in range(1, self.max_rounds + 1):
            result = minimize(
                penalized,
                z,
                jac=True,
                method="L-BFGS-B",
                bounds=bounds,
                options={"maxiter": 2000, "ftol": 1e-12, "gtol": 1e-8},
            )
            z, iterations, evaluations = result.x, iterations + result.nit, evaluations + result.nfev
            if problem.max_violation(z) <= FEASIBILITY_SLACK * problem.eps:
                message = f"continuation: constraints met after {rounds} round(s), weight {weight:g}"
                outcome = SolverOutcome(z, SolveStatus.CONVERGED, message, iterations, evaluations)
                return make_result(problem, outcome, time.perf_counter() - began)
            weight *= self.growth
        message = f"continuation: constraints still violated after {self.max_rounds} rounds"
        outcome = SolverOutcome(z, SolveStatus.MAXITER_REACHED, message, iterations, evaluations)
        return make_result(problem, outcome, time.perf_counter() - began)
