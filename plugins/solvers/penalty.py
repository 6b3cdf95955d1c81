"""The penalty formulation of the seed's DOT runs: the path distance folded into the objective, bounds only.

:class:`PenaltyFormulation` is what the penalty solvers share (the penalty weight lives here, with the
formulation); each algorithm is its own plugin: ``levenberg_marquardt``, ``scipy_lbfgsb``, ``nlopt_lbfgs``.
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.checks import positive
from motionpred.framework.measures import SquaredPathDistance
from motionpred.framework.objective import Objective
from motionpred.framework.problem import MotionProblem
from motionpred.framework.solver import Formulation, Solver


class PenaltyFormulation(Solver):
    """Minimize objectives + ``weight * sum_j ||x_j - p_j||^2`` with bounds only.

    The path constraints are not imposed: the result reports how far the hand
    strays (``max_violation``). Where the parameterization's joint limits are
    sampled inequalities (poly6), they are folded in as well, as
    ``limit_weight * sum max(0, A z - b)^2``.

    Parameters
    ----------
    weight : float
        Weight of the path penalty when the objectives hold no ``path_penalty`` term (1000, as the seed).
    limit_weight : float
        Weight of the sampled joint-limit penalty.
    """

    formulation = Formulation.PENALTY

    def __init__(self, weight: float = 1000.0, limit_weight: float = 1.0e4) -> None:
        self.weight = positive("solver.weight", weight)
        self.limit_weight = positive("solver.limit_weight", limit_weight)

    def penalized_terms(self, problem: MotionProblem) -> list[Objective]:
        """The problem's objectives, with a path penalty added unless one is there."""
        terms = list(problem.objectives)
        if not any(isinstance(term, SquaredPathDistance) for term in terms):
            terms.append(SquaredPathDistance(weight=self.weight))
        return terms

    def limit_penalty(self, problem: MotionProblem, z: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """The joint-limit penalty at z (N,): value, gradient (N,) and Gauss-Newton Hessian (N, N)."""
        a, b = problem.limit_constraints()
        excess = np.maximum(0.0, a @ z - b)
        violated = a[excess > 0]
        return (
            self.limit_weight * float(excess @ excess),
            2.0 * self.limit_weight * (excess @ a),
            2.0 * self.limit_weight * violated.T @ violated,
        )

    def penalized(self, problem: MotionProblem, terms: list[Objective], z: np.ndarray) -> tuple[float, np.ndarray]:
        """The penalized objective at z (N,): value and gradient (N,)."""
        value, grad = problem.objective(z, terms)
        more, more_grad, _ = self.limit_penalty(problem, z)
        return value + more, grad + more_grad
