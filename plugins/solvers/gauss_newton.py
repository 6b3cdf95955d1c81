"""A Gauss-Newton SQP for motion problems: exact objective curvature, Gauss-Newton path curvature.

Each path constraint is taken in its norm form, ``||r_j|| - sqrt(eps) <= 0``
with ``r_j = x(q(t_j)) - p_j`` (the same feasible set as the squared form, but
its linearization predicts the distance, not half its square). The Lagrangian
Hessian is

    H = H_f + sum_j mu_j J_j^T (I - u_j u_j^T) J_j / ||r_j||,    u_j = r_j / ||r_j||,

with H_f the objectives' own (exact for the quadratic terms) and J_j the hand
Jacobian in z: the Gauss-Newton part of each constraint's curvature, which a
quasi-Newton method has to learn over hundreds of iterations. Each step solves
the QP subproblem by a dense interior-point method (:mod:`motionpred.framework.numerics.qp`) in
elastic mode (a linearization that cannot be met gives the step that reduces
its violation most, as in SNOPT), and is accepted by a backtracking line search
on the l1 merit function ``f + rho * sum max(0, c)``, with a second-order
correction when a full step strays from the path. The iteration may stop
within 1 % of the tube's radius and then projects the last point inside.

The solver plugin ``gauss_newton_sqp`` (:class:`GaussNewtonSQPSolver`) runs it.
"""

from __future__ import annotations

import time

import numpy as np
from motionpred.framework.checks import positive, positive_integer
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import (
    Iteration,
    IterationCallback,
    Solver,
    SolveResult,
    SolverOutcome,
    SolveStatus,
    make_result,
    start_of,
)

#: Iterations without progress of the merit function, away from feasibility, before giving up.
STALL_ITERATIONS = 5
#: Cap on the l1 merit penalty (and so on the elastic weight): an infeasible problem must not overflow.
MAX_PENALTY = 1e8
#: Relative slack on the tube radius within which the iteration may stop and project back inside.
NEAR = 1e-2


@register("solver", "gauss_newton_sqp")
class GaussNewtonSQPSolver(Solver):
    """The Gauss-Newton SQP (:func:`gauss_newton_sqp`) as a solver plugin (constrained formulation).

    Parameters
    ----------
    ftol_rel, xtol_rel : float
        Stop when, with the constraints met, the objective changes by less than ``ftol_rel (1 + |f|)`` or the
        step is below ``xtol_rel (1 + ||z||)`` (max norms). Defaults 1e-6 and 1e-8.
    max_iter : int
        Iteration limit (default 1000).
    """

    every_instant = True

    def __init__(self, ftol_rel: float = 1e-6, xtol_rel: float = 1e-8, max_iter: int = 1000) -> None:
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.xtol_rel = positive("solver.xtol_rel", xtol_rel)
        self.max_iter = positive_integer("solver.max_iter", max_iter)

    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        began = time.perf_counter()
        outcome = gauss_newton_sqp(
            problem, start_of(problem, z0), self.ftol_rel, self.xtol_rel, self.max_iter, callback=callback
        )
        return make_result(problem, outcome, time.perf_counter() - began)


def gauss_newton_sqp(
    problem: MotionProblem,
    z0: np.ndarray,
    ftol_rel: float = 1e-8,
    xtol_rel: float = 1e-8,
    max_iter: int = 200,
    callback: IterationCallback | None = None,
) -> SolverOutcome:
    """Minimize the problem's objectives subject to its path constraints, bounds and sampled limits.

    Parameters
    ----------
    problem : MotionProblem
    z0 : ndarray, shape (N,)
        Start; clipped to the bounds.
    ftol_rel, xtol_rel : float
        Stop when, with the constraints met, the objective changes by less than
        ``ftol_rel (1 + |f|)`` and the step is below ``xtol_rel (1 + ||z||)`` (max norms).
    max_iter : int
    callback : callable, optional
        Gets each iterate's :class:`~motionpred.framework.solver.Iteration`: the objective, the largest
        ``||x_j - p_j||^2 - eps`` or joint-limit excess (0 when feasible) and the step's max norm.

    Returns
    -------
    SolverOutcome
    """
    from motionpred.framework.numerics.qp import solve_qp  # scipy.linalg: imported by the runs that use it

    lower, upper = problem.maps.lower, problem.maps.upper
    limit_rows, limit_bound = problem.limit_constraints()
    radius = np.sqrt(problem.eps)
    target = radius * (1.0 - 1e-3)
    z, evaluations = np.clip(z0, lower, upper), 0
    multipliers = np.zeros(problem.n_time)
    rho = 1.0
    stalled = 0
    last_alpha = 1.0
    active_set = None

    def constraints(point: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        samples = problem.samples(point)
        value, _ = problem.objective_at(samples)
        gap = samples.hand - problem.context.path
        distance = np.sqrt(np.einsum("tk,tk->t", gap, gap))
        limits = limit_rows @ point - limit_bound if limit_rows.shape[0] else np.zeros(0)
        return value, distance, limits

    def merit(value: float, distance: np.ndarray, limits: np.ndarray) -> float:
        return value + rho * (
            float(np.sum(np.maximum(0.0, distance - target))) + float(np.sum(np.maximum(0.0, limits)))
        )

    for iteration in range(1, max_iter + 1):
        samples = problem.samples(z)
        value, gradient = problem.objective_at(samples)
        evaluations += 1
        gap = samples.hand - problem.context.path
        distance = np.maximum(np.sqrt(np.einsum("tk,tk->t", gap, gap)), 1e-12)
        direction = gap / distance[:, None]
        jz = problem.hand_jacobian_z(samples)
        rows = np.einsum("tk,tkn->tn", direction, jz)
        weight = np.maximum(multipliers, 0.0) / distance
        weighted = (jz * np.sqrt(weight)[:, None, None]).reshape(-1, problem.n_design)
        hessian = problem.objective_hessian(z) + weighted.T @ weighted - (rows * weight[:, None]).T @ rows
        hessian = 0.5 * (hessian + hessian.T)
        limits = limit_rows @ z - limit_bound if limit_rows.shape[0] else np.zeros(0)
        elastic = max(1e3, 10.0 * rho)
        qp = solve_qp(
            hessian,
            gradient,
            np.vstack([rows, limit_rows]),
            np.concatenate([target - distance, -limits]),
            lower - z,
            upper - z,
            elastic=elastic,
            warm=active_set,
        )
        active_set = qp.active_set
        step = np.clip(z + qp.x, lower, upper) - z
        multipliers = qp.multipliers[: problem.n_time]
        held = qp.violation <= 1e-9
        rho = min(max(rho, 1.1 * float(np.max(qp.multipliers[held], initial=0.0))), MAX_PENALTY)
        current = merit(value, distance, limits)
        infeasibility = float(np.sum(np.maximum(0.0, distance - target))) + float(np.sum(np.maximum(0.0, limits)))
        slope = float(gradient @ step) - rho * infeasibility
        alpha = min(1.0, 4.0 * last_alpha)
        while True:
            trial = z + alpha * step
            trial_value, trial_distance, trial_limits = constraints(trial)
            evaluations += 1
            accepted = merit(trial_value, trial_distance, trial_limits) <= current + 1e-4 * alpha * min(slope, 0.0)
            strayed = trial_distance > target
            if not accepted and alpha == 1.0 and np.any(strayed):
                corrected = np.clip(
                    trial + _second_order_correction(rows[strayed], target - trial_distance[strayed]), lower, upper
                )
                corrected_value, corrected_distance, corrected_limits = constraints(corrected)
                evaluations += 1
                if merit(corrected_value, corrected_distance, corrected_limits) <= current + 1e-4 * min(slope, 0.0):
                    trial, trial_value, trial_distance, trial_limits = (
                        corrected,
                        corrected_value,
                        corrected_distance,
                        corrected_limits,
                    )
                    accepted = True
            if accepted or alpha < 1e-4:
                break
            alpha *= 0.5
        last_alpha = alpha
        moved = np.max(np.abs(trial - z))
        z = trial
        if callback is not None:
            excess = max(
                0.0, float(np.max(trial_distance)) ** 2 - problem.eps, float(np.max(trial_limits, initial=0.0))
            )
            callback(Iteration(iteration, float(trial_value), excess, float(moved)))
        nearly_feasible = np.all(trial_distance <= radius * (1.0 + NEAR)) and np.all(trial_limits <= 1e-9)
        small_change = abs(trial_value - value) <= ftol_rel * (1.0 + abs(value))
        small_step = moved <= xtol_rel * (1.0 + np.max(np.abs(z)))
        stalled = (
            stalled + 1
            if abs(merit(trial_value, trial_distance, trial_limits) - current) <= ftol_rel * (1.0 + abs(current))
            else 0
        )
        if nearly_feasible and (small_change or small_step or stalled >= STALL_ITERATIONS):
            projected, used = _project(problem, z, target, radius)
            evaluations += used
            if problem.max_distance(projected) > radius:
                continue
            z = projected
            reason = (
                "objective change below ftol_rel"
                if small_change
                else "step below xtol_rel"
                if small_step
                else "merit function settled"
            )
            return SolverOutcome(
                z, SolveStatus.CONVERGED, f"Gauss-Newton SQP converged: {reason}", iteration, evaluations
            )
        if rho >= MAX_PENALTY:
            return SolverOutcome(
                z,
                SolveStatus.PENALTY_LIMIT,
                "Gauss-Newton SQP stopped: the merit penalty reached "
                f"its cap {MAX_PENALTY:g} (the linearized path constraints are nearly inconsistent "
                f"here; hand up to {float(trial_distance.max()):.3g} cm off the path)",
                iteration,
                evaluations,
            )
        if stalled >= STALL_ITERATIONS:
            return SolverOutcome(
                z,
                SolveStatus.STALLED,
                "Gauss-Newton SQP stalled: the path constraints cannot "
                f"be met from here (hand up to {float(trial_distance.max()):.3g} cm off the path)",
                iteration,
                evaluations,
            )
        if alpha < 1e-4 and not qp.converged:
            return SolverOutcome(
                z, SolveStatus.QP_FAILED, "Gauss-Newton SQP stopped: the QP subproblem failed", iteration, evaluations
            )
    return SolverOutcome(
        z,
        SolveStatus.MAXITER_REACHED,
        f"Gauss-Newton SQP stopped: {max_iter} iterations without convergence",
        max_iter,
        evaluations,
    )


def _project(
    problem: MotionProblem, z: np.ndarray, target: float, radius: float, max_iter: int = 5
) -> tuple[np.ndarray, int]:
    """Pull the hand back within ``radius`` at the instants where it strays, by least-norm Gauss-Newton steps.

    The end game of the SQP zig-zags across the tube's wall; once the objective
    has settled, this puts the last point strictly inside. Returns the point
    and the evaluations used.
    """
    lower, upper = problem.maps.lower, problem.maps.upper
    for used in range(max_iter):
        samples = problem.samples(z)
        gap = samples.hand - problem.context.path
        distance = np.maximum(np.sqrt(np.einsum("tk,tk->t", gap, gap)), 1e-12)
        strayed = distance > target
        if not np.any(strayed):
            return z, used
        rows = np.einsum(
            "tk,tkn->tn", gap[strayed] / distance[strayed, None], problem.hand_jacobian_z(samples)[strayed]
        )
        z = np.clip(z + _second_order_correction(rows, target - distance[strayed]), lower, upper)
    return z, max_iter


def _second_order_correction(rows: np.ndarray, shortfall: np.ndarray) -> np.ndarray:
    """The least-norm step d with ``rows @ d = shortfall``: it puts the strayed constraints back on their bound.

    Taken when a full SQP step is rejected because the constraints' curvature
    made it stray from the path (the Maratos effect).
    """
    return np.linalg.lstsq(rows, shortfall, rcond=1e-6)[0]
