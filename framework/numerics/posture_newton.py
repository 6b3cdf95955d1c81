"""Newton's method for posture prediction: the least weighted displacement with the hand on a point.

Solves ``min (q - qN)^T W (q - qN)`` subject to ``x(q) = p`` and ``lower <= q <= upper``
by an SQP with the exact Lagrangian Hessian

    H = 2 W + sum_a lambda_a d2 x_a / dq2

(``KinematicModel.fk_hessian`` contracted with the multipliers, from the same
pass of the chain as the hand and its Jacobian). Each step solves
the KKT system on the free joints; a joint the line search leaves at a bound is
fixed there and released when its bound multiplier changes sign (a primal
active set; steps stop at the first bound they reach). Far from the target the linearization is poor, so a step aims to
reduce the hand residual by at most ``reach`` cm (doubled after a step that
delivers at least half of that, halved otherwise): a continuation toward the
target. Steps are accepted by backtracking on the l1 merit ``f + rho ||x - p||``;
when the line search fails, the next step uses the convex model ``H = 2 W``.

Three equality rows model the point target far better than one linearized
distance row, whose curvature near a tight tolerance is huge: from the neutral
posture this converges in about ten iterations (quadratically at the end)
where SLSQP needs about a hundred.

A further smooth term ``g(q)`` may join the objective (:class:`PostureTerm`, e.g. the static effort of
holding the posture): its gradient and Hessian join the KKT system, its value the merit, and the convex
model then adds the term's own convex part (a Gauss-Newton matrix).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from motionpred.framework.model import KinematicModel

#: Initial cap (cm) on the hand-residual reduction one step aims for; adapted as the iteration goes.
INITIAL_REACH = 10.0
#: Smallest step length of the backtracking line search.
MIN_STEP = 1e-4
#: After a step shorter than this, the next step uses the convex model ``H = 2 W``.
CONVEX_AFTER = 1e-3


class PostureTerm(Protocol):
    """A smooth term ``g(q)`` added to the weighted displacement."""

    def value(self, q: np.ndarray) -> float:
        """g at posture ``q`` (n,)."""
        ...

    def newton_terms(self, q: np.ndarray, exact: bool) -> tuple[float, np.ndarray, np.ndarray]:
        """g (float), its gradient (n,) and its Hessian (n, n) at ``q`` (n,); with ``exact`` false a convex
        (positive semi-definite) model of the Hessian instead."""
        ...


@dataclass(frozen=True)
class NewtonPosture:
    """Outcome of :func:`newton_posture`.

    Attributes
    ----------
    q : ndarray, shape (n,)
    multipliers : ndarray, shape (3,)
        Lagrange multipliers of ``x(q) = p``: ``-d f* / d p`` (per cm).
    converged : bool
    evaluations : int
        Kinematics evaluations (hand positions, with or without Jacobians).
    """

    q: np.ndarray
    multipliers: np.ndarray
    converged: bool
    evaluations: int


def newton_posture(
    model: KinematicModel,
    target: np.ndarray,
    start: np.ndarray,
    weights: np.ndarray,
    tol: float,
    multipliers: np.ndarray | None = None,
    max_iter: int = 60,
    reference: np.ndarray | None = None,
    term: PostureTerm | None = None,
) -> NewtonPosture:
    """The posture of least weighted displacement from ``reference`` (neutral), plus ``term`` where given, with
    the hand at ``target``.

    Parameters
    ----------
    model : KinematicModel
    target : ndarray, shape (3,)
        Hand target p, cm.
    start : ndarray, shape (n,)
        Start posture; clipped to the limits.
    weights : ndarray, shape (n,)
        W, the discomfort weights.
    tol : float
        Converged when the hand is within ``tol`` cm of the target and the step
        is below 1e-10 (relative, max norm).
    multipliers : ndarray, shape (3,), optional
        Start multipliers (those of a nearby solve); zero by default.
    max_iter : int
    reference : ndarray, shape (n,), optional
        The posture displacement counts from; the model's neutral posture by default.
    term : PostureTerm, optional
        A further term of the objective; none by default.

    Returns
    -------
    NewtonPosture
    """
    lower, upper = model.lower, model.upper
    neutral = model.neutral if reference is None else np.asarray(reference, dtype=float)
    n = model.dof
    q = np.clip(np.asarray(start, dtype=float), lower, upper)
    at_upper, at_lower = q >= upper, q <= lower
    multipliers = np.zeros(3) if multipliers is None else np.asarray(multipliers, dtype=float)
    reach, exact = INITIAL_REACH, True
    hand, jacobian, hessian = model.fk_derivatives(q, multipliers)
    held = None if term is None else term.newton_terms(q, True)
    evaluations = 1
    diagonal = np.diag_indices(n)
    for _ in range(max_iter):
        residual = hand - target
        distance = float(np.linalg.norm(residual))
        gradient = 2.0 * weights * (q - neutral)
        hessian[diagonal] += 2.0 * weights
        if held is not None:
            gradient += held[1]
            hessian += held[2]
        aim = min(1.0, reach / max(distance, 1e-300))
        step, multipliers_new = _kkt_step(hessian, gradient, jacobian, aim * residual, at_upper, at_lower)
        penalty = 1.5 * float(np.abs(multipliers_new).max()) + 1e-3
        current = float(np.sum(weights * (q - neutral) ** 2)) + penalty * distance
        if held is not None:
            current += held[0]
        slope = float(gradient @ step) - penalty * aim * distance
        to_bound = np.full(n, np.inf)  # step length to each joint's bound in the step's direction
        np.divide(upper - q, step, out=to_bound, where=step > 0)
        np.divide(lower - q, step, out=to_bound, where=step < 0)
        longest = min(1.0, float(np.min(to_bound, initial=np.inf)))
        alpha = longest
        while True:
            trial = np.clip(q + alpha * step, lower, upper)
            trial_hand = model.fk(trial)
            evaluations += 1
            trial_distance = float(np.linalg.norm(trial_hand - target))
            trial_merit = float(np.sum(weights * (trial - neutral) ** 2)) + penalty * trial_distance
            if term is not None:
                trial_merit += term.value(trial)
            if trial_merit <= current + 1e-4 * alpha * min(slope, 0.0) or alpha < MIN_STEP:
                break
            alpha *= 0.5
        exact = alpha >= CONVEX_AFTER
        if aim < 1.0:
            reach = 2.0 * reach if distance - trial_distance >= 0.5 * aim * distance else max(0.5 * reach, 1.0)
        if alpha == longest < 1.0:
            hit = to_bound <= longest * (1.0 + 1e-12)
            at_upper |= hit & (step > 0)
            at_lower |= hit & (step < 0)
        moved = float(np.max(np.abs(trial - q)))
        q, multipliers = trial, multipliers_new
        if exact:
            hand, jacobian, hessian = model.fk_derivatives(q, multipliers)
        else:
            (hand, jacobian), hessian = model.fk_jacobian(q), np.zeros((n, n))
        if term is not None:
            held = term.newton_terms(q, exact)
        evaluations += 1
        if trial_distance <= tol and moved <= 1e-10 * (1.0 + float(np.max(np.abs(q)))):
            return NewtonPosture(q=q, multipliers=multipliers, converged=True, evaluations=evaluations)
    return NewtonPosture(q=q, multipliers=multipliers, converged=False, evaluations=evaluations)


def _kkt_step(
    hessian: np.ndarray,
    gradient: np.ndarray,
    jacobian: np.ndarray,
    residual: np.ndarray,
    at_upper: np.ndarray,
    at_lower: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The Newton step on the free joints and the multipliers of ``J d = -residual``.

    Joints fixed at a bound whose multiplier says they want to leave it are
    released (``at_upper`` / ``at_lower`` are updated in place) and the step is
    solved again. Returns the step (n,), zero on the fixed joints, and the
    multipliers (3,).
    """
    n = gradient.shape[0]
    while True:
        free = ~(at_upper | at_lower)
        size = int(free.sum())
        kkt = np.zeros((size + 3, size + 3))
        if size == n:
            kkt[:n, :n] = hessian
            kkt[:n, n:] = jacobian.T
            kkt[n:, :n] = jacobian
        else:
            kkt[:size, :size] = hessian[np.ix_(free, free)]
            kkt[:size, size:] = jacobian[:, free].T
            kkt[size:, :size] = jacobian[:, free]
        rhs = np.concatenate([-gradient[free], -residual])
        try:
            solution = np.linalg.solve(kkt, rhs)
        except np.linalg.LinAlgError:
            solution = np.linalg.lstsq(kkt, rhs, rcond=1e-12)[0]
        step = np.zeros(n)
        step[free] = solution[:size]
        multipliers = solution[size:]
        if size == n:  # no joint at a bound: none to release
            return step, multipliers
        bound_multipliers = -(gradient + hessian @ step + jacobian.T @ multipliers)
        leaving = (at_upper & (bound_multipliers < 0.0)) | (at_lower & (bound_multipliers > 0.0))
        if not np.any(leaving):
            return step, multipliers
        at_upper &= ~leaving
        at_lower &= ~leaving
