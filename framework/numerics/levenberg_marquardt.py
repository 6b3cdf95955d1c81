"""Levenberg-Marquardt for the penalty form: the objective terms and the path penalty are sums of squares.

With the path penalty ``W sum_j ||r_j||^2`` among the terms, the Gauss-Newton
Hessian ``H_f + 2 W J_z^T J_z`` (the problem's :meth:`objective_hessian`) is
the natural model; each step minimizes it plus a damping term within the
bounds (a bound-constrained QP) and the damping follows the ratio of actual to
predicted decrease.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from motionpred.framework.numerics.qp import solve_qp
from motionpred.framework.problem import MotionProblem
from motionpred.framework.solver import Iteration, IterationCallback, SolverOutcome, SolveStatus


def levenberg_marquardt(
    problem: MotionProblem,
    terms: list,
    z0: np.ndarray,
    extra: Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray]] | None = None,
    ftol_rel: float = 1e-10,
    max_iter: int = 200,
    rows: tuple[np.ndarray, np.ndarray] | None = None,
    callback: IterationCallback | None = None,
) -> SolverOutcome:
    """Minimize ``sum of terms + extra`` within the design bounds (and ``rows``).

    Parameters
    ----------
    problem : MotionProblem
    terms : list of Objective
        The terms to minimize (objectives and the path penalty).
    z0 : ndarray, shape (N,)
    extra : callable, optional
        ``z -> (value, gradient (N,), Gauss-Newton Hessian (N, N))`` of a further
        penalty (the sampled joint limits); None: none.
    ftol_rel : float
        Stop when an accepted step changes the value by less than ``ftol_rel (1 + |F|)``.
    max_iter : int
    rows : (ndarray (M, N), ndarray (M,)), optional
        Linear inequalities ``A z <= b`` every step keeps (the sampled joint limits,
        imposed instead of penalized); z0 should meet them. A step whose QP
        fails counts as rejected.
    callback : callable, optional
        Gets each accepted iterate's :class:`~motionpred.framework.solver.Iteration`: the minimized sum, the
        problem's largest constraint violation (``max_violation``) and the step's max norm.

    Returns
    -------
    SolverOutcome
    """
    lower, upper = problem.maps.lower, problem.maps.upper
    a, b = rows if rows is not None else (np.zeros((0, problem.n_design)), np.zeros(0))

    def total(point: np.ndarray) -> tuple[float, np.ndarray]:
        value, gradient = problem.objective(point, terms)
        if extra is None:
            return value, gradient
        more, more_gradient, _ = extra(point)
        return value + more, gradient + more_gradient

    z = np.clip(z0, lower, upper)
    value, gradient = total(z)
    evaluations = 1
    damping = 1e-6
    active_set = None
    for iteration in range(1, max_iter + 1):
        hessian = problem.objective_hessian(z, terms) + (extra(z)[2] if extra is not None else 0.0)
        scale = np.maximum(np.diag(hessian), 1e-12 * max(1.0, float(np.max(np.diag(hessian)))))
        while True:
            damped = hessian + damping * np.diag(scale)
            qp = solve_qp(damped, gradient, a, b - a @ z, lower - z, upper - z, warm=active_set)
            active_set = qp.active_set or active_set
            step = qp.x
            step = np.clip(z + step, lower, upper) - z
            predicted = -(gradient @ step + 0.5 * step @ hessian @ step)
            trial_value, trial_gradient = total(z + step)
            evaluations += 1
            if (qp.converged or rows is None) and predicted > 0 and value - trial_value > 1e-4 * predicted:
                change = value - trial_value
                z, value, gradient = z + step, trial_value, trial_gradient
                if callback is not None:
                    callback(Iteration(iteration, value, problem.max_violation(z), float(np.max(np.abs(step)))))
                damping = max(damping / 3.0, 1e-12)
                break
            damping *= 4.0
            if damping > 1e12:
                return SolverOutcome(
                    z,
                    SolveStatus.CONVERGED,
                    "Levenberg-Marquardt converged: no step decreases the objective",
                    iteration,
                    evaluations,
                )
        if change <= ftol_rel * (1.0 + abs(value)):
            return SolverOutcome(
                z,
                SolveStatus.CONVERGED,
                "Levenberg-Marquardt converged: objective change below ftol_rel",
                iteration,
                evaluations,
            )
    return SolverOutcome(
        z,
        SolveStatus.MAXITER_REACHED,
        f"Levenberg-Marquardt stopped: {max_iter} iterations without convergence",
        max_iter,
        evaluations,
    )
