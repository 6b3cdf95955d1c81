"""Newton's method for posture prediction: the least weighted displacement with the hand on a point.

Solves ``min (q - qN)^T W (q - qN)`` subject to ``x(q) = p`` and ``lower <= q <= upper``
by an SQP with the exact Lagrangian Hessian

    H = 2 W + sum_a lambda_a d2 x_a / dq2

(``KinematicModel.fk_hessian`` contracted with the multipliers, from the same
pass of the chain as the hand and its Jacobian). Each step solves
the KKT system on the free joints; a joint the line search leaves at a bound is
fixed there and released when its bound multiplier changes sign, and a free joint on a
bound that the step would push through it is fixed before the step is taken (a primal
active set; steps stop at the first bound they reach). Far from the target the linearization is poor, so a step aims to
reduce the hand residual by at most ``reach`` cm (doubled after a step that
delivers at least half of that, halved otherwise): a continuation toward the
target. Steps are accepted by backtracking on the l1 merit ``f + rho ||x - p||``;
when the line search fails, the next step uses the convex model ``H = 2 W``.

The globalization keeps the iteration on its way to a local minimum:

* where the KKT step has no positive curvature ``d^T H d`` the step is solved in the null-space form with
  the reduced Hessian ``Z^T H Z`` made positive definite (its eigenvalues' magnitudes), so that it lowers
  the merit instead of climbing toward a saddle;
* the Jacobian's directions of vanishing singular values (an arm stretched toward a target at the edge
  of its reach) are dropped from that step, which then lowers the hand's distance as far as it can;
* a full step the merit rejects near the target is given a second-order correction (the hand's error
  after it, taken out along the Jacobian's rows), so that the constraint's curvature does not shrink
  the steps (the Maratos effect);
* convergence is declared on the full Newton step, never on a step the line search has shortened, and
  only where the reduced Hessian is positive definite: a first-order point that is a local minimum.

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
from typing import NamedTuple, Protocol

import numpy as np
from motionpred.framework.model import KinematicModel

#: Initial cap (cm) on the hand-residual reduction one step aims for; adapted as the iteration goes.
INITIAL_REACH = 10.0
#: Smallest step length of the backtracking line search.
MIN_STEP = 1e-4
#: After a step shorter than this, the next step uses the convex model ``H = 2 W``.
CONVEX_AFTER = 1e-3
#: Singular values of the Jacobian below this fraction of the largest count as zero (a direction the hand
#: cannot move in: the arm stretched toward the target).
RANK_CUTOFF = 1e-9
#: Eigenvalues of the reduced Hessian below this fraction of the largest (at least 1) are raised to it.
CURVATURE_FLOOR = 1e-8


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
        Converged when the hand is within ``tol`` cm of the target and the step along the constraint's
        tangent space (the step that lowers the objective) is below 1e-10 (relative, max norm) with the reduced
        Hessian positive definite: a first-order point that is a local minimum.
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

    def merit(posture: np.ndarray, penalty: float) -> tuple[np.ndarray, float, float]:
        """The hand (3,), its distance to the target (cm) and the merit at ``posture``."""
        at = model.fk(posture)
        gap = float(np.linalg.norm(at - target))
        value = float(np.sum(weights * (posture - neutral) ** 2)) + penalty * gap
        return at, gap, value if term is None else value + term.value(posture)

    for _ in range(max_iter):
        residual = hand - target
        distance = float(np.linalg.norm(residual))
        gradient = 2.0 * weights * (q - neutral)
        hessian[diagonal] += 2.0 * weights
        if held is not None:
            gradient += held[1]
            hessian += held[2]
        aim = min(1.0, reach / max(distance, 1e-300))
        kkt = _kkt_step(hessian, gradient, jacobian, aim * residual, at_upper, at_lower, q >= upper, q <= lower)
        step = kkt.step
        modelled = exact and not kkt.convexified  # the exact Hessian's Newton step, not a convexified one
        penalty = 1.5 * float(np.abs(kkt.multipliers).max()) + 1e-3
        current = float(np.sum(weights * (q - neutral) ** 2)) + penalty * distance
        if held is not None:
            current += held[0]
        slope = min(float(gradient @ step) - penalty * aim * distance, 0.0)
        to_bound = np.full(n, np.inf)  # step length to each joint's bound in the step's direction
        np.divide(upper - q, step, out=to_bound, where=step > 0)
        np.divide(lower - q, step, out=to_bound, where=step < 0)
        longest = min(1.0, float(np.min(to_bound, initial=np.inf)))
        alpha = longest
        trial = np.clip(q + alpha * step, lower, upper)
        trial_hand, trial_distance, trial_merit = merit(trial, penalty)
        evaluations += 1
        if trial_merit > current + 1e-4 * slope and aim == 1.0 and longest == 1.0:
            # second-order correction: the full step's hand error taken out along the Jacobian's rows, so
            # that curvature of the constraint does not stop full steps near the solution
            correction = np.zeros(n)
            correction[kkt.free] = np.linalg.lstsq(jacobian[:, kkt.free], trial_hand - target, rcond=None)[0]
            corrected = np.clip(trial - correction, lower, upper)
            corrected_hand, corrected_distance, corrected_merit = merit(corrected, penalty)
            evaluations += 1
            if corrected_merit <= current + 1e-4 * slope:
                step, trial, trial_distance, trial_merit = corrected - q, corrected, corrected_distance, corrected_merit
        while trial_merit > current + 1e-4 * alpha * slope and alpha >= MIN_STEP:
            alpha *= 0.5
            trial = np.clip(q + alpha * step, lower, upper)
            trial_hand, trial_distance, trial_merit = merit(trial, penalty)
            evaluations += 1
        if modelled and trial_distance <= tol and np.max(np.abs(step)) <= 1e-10 * (1.0 + float(np.max(np.abs(trial)))):
            # first order: the full Newton step (not the line search's fraction of it) vanishes; second order:
            # the reduced Hessian is positive definite, a local minimum (else not converged: a saddle)
            curvature = _reduced_hessian_eigenvalues(hessian, jacobian, kkt.free)
            minimum = bool(np.min(curvature, initial=np.inf) > 0.0)
            return NewtonPosture(q=trial, multipliers=kkt.multipliers, converged=minimum, evaluations=evaluations)
        exact = alpha >= CONVEX_AFTER
        if aim < 1.0:
            reach = 2.0 * reach if distance - trial_distance >= 0.5 * aim * distance else max(0.5 * reach, 1.0)
        if alpha == longest < 1.0:
            hit = to_bound <= longest * (1.0 + 1e-12)
            at_upper |= hit & (step > 0)
            at_lower |= hit & (step < 0)
        q, multipliers = trial, kkt.multipliers
        if exact:
            hand, jacobian, hessian = model.fk_derivatives(q, multipliers)
        else:
            (hand, jacobian), hessian = model.fk_jacobian(q), np.zeros((n, n))
        if term is not None:
            held = term.newton_terms(q, exact)
        evaluations += 1
    return NewtonPosture(q=q, multipliers=multipliers, converged=False, evaluations=evaluations)


class KKTStep(NamedTuple):
    """One Newton step of :func:`_kkt_step`.

    Attributes
    ----------
    step : ndarray, shape (n,)
        Zero on the fixed joints.
    multipliers : ndarray, shape (3,)
    free : ndarray of bool, shape (n,)
        The joints the step moves.
    convexified : bool
        Whether the reduced Hessian had an eigenvalue below the floor (the model is not a local minimum's):
        its eigenvalues were then replaced by their magnitudes, at least the floor.
    """

    step: np.ndarray
    multipliers: np.ndarray
    free: np.ndarray
    convexified: bool


def _kkt_step(
    hessian: np.ndarray,
    gradient: np.ndarray,
    jacobian: np.ndarray,
    residual: np.ndarray,
    at_upper: np.ndarray,
    at_lower: np.ndarray,
    on_upper: np.ndarray | None = None,
    on_lower: np.ndarray | None = None,
) -> KKTStep:
    """The Newton step on the free joints and the multipliers of ``J d = -residual``.

    The step solves the KKT system where its curvature ``d^T H d`` is positive; elsewhere it is solved in the
    null-space form with the reduced Hessian ``Z^T H Z`` made positive definite (:func:`_convexified_step`):
    a descent direction toward a local minimum, not toward a saddle.

    Joints fixed at a bound whose multiplier says they want to leave it are released, and free joints on a
    bound (``on_upper`` / ``on_lower``, default none) that the step would push through it are fixed
    (``at_upper`` / ``at_lower`` are updated in place); the step is then solved again. A joint is released at
    most once a call, so the rounds end.
    """
    n = gradient.shape[0]
    bounded = None if on_upper is None or on_lower is None or not np.any(on_upper | on_lower) else (on_upper, on_lower)
    released = np.zeros(n, bool)
    while True:
        fixed = at_upper | at_lower
        any_fixed = bool(np.any(fixed))
        free = ~fixed
        step, multipliers, convexified = _free_step(hessian, gradient, jacobian, residual, free if any_fixed else None)
        if bounded is not None:
            blocked = free & ((bounded[0] & (step > 0.0)) | (bounded[1] & (step < 0.0)))
            if np.any(blocked):
                at_upper |= blocked & bounded[0]
                at_lower |= blocked & bounded[1]
                continue
        if not any_fixed:  # no joint at a bound: none to release
            return KKTStep(step, multipliers, free, convexified)
        bound_multipliers = -(gradient + hessian @ step + jacobian.T @ multipliers)
        leaving = (at_upper & (bound_multipliers < 0.0)) | (at_lower & (bound_multipliers > 0.0))
        leaving &= ~released
        if not np.any(leaving):
            return KKTStep(step, multipliers, free, convexified)
        at_upper &= ~leaving
        at_lower &= ~leaving
        released |= leaving


def _free_step(
    hessian: np.ndarray, gradient: np.ndarray, jacobian: np.ndarray, residual: np.ndarray, free: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, bool]:
    """The step (n, zero off ``free``; None: every joint free), the multipliers (3,) and whether the model was
    convexified.

    The KKT system first; where the step's curvature ``d^T H d`` is not positive (the model is not convex
    along it, and the step need not lower the merit), :func:`_convexified_step` instead.
    """
    if free is None:
        h, g, j = hessian, gradient, jacobian
    else:
        h, g, j = hessian[np.ix_(free, free)], gradient[free], jacobian[:, free]
    size = h.shape[0]
    kkt = np.zeros((size + 3, size + 3))
    kkt[:size, :size] = h
    kkt[:size, size:] = j.T
    kkt[size:, :size] = j
    rhs = np.concatenate([-g, -residual])
    try:
        solution = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        solution = np.linalg.lstsq(kkt, rhs, rcond=1e-12)[0]
    move, multipliers, convexified = solution[:size], solution[size:], False
    if move @ h @ move <= CURVATURE_FLOOR * max(1.0, h.diagonal().max()) * (move @ move):
        move, multipliers, convexified = _convexified_step(h, g, j, residual)
    if free is None:
        return move, multipliers, convexified
    step = np.zeros(gradient.shape[0])
    step[free] = move
    return step, multipliers, convexified


def _reduced_hessian_eigenvalues(hessian: np.ndarray, jacobian: np.ndarray, free: np.ndarray) -> np.ndarray:
    """The eigenvalues of ``Z^T H Z`` on the joints ``free``, ``Z`` a basis of the null space of their Jacobian
    (the singular values below :data:`RANK_CUTOFF` of the largest count as zero)."""
    j = jacobian[:, free]
    _, singular, right = np.linalg.svd(j, full_matrices=True)
    rank = int(np.sum(singular > RANK_CUTOFF * singular[0])) if singular[0] > 0.0 else 0
    tangent = right[rank:].T
    return np.linalg.eigvalsh(tangent.T @ hessian[np.ix_(free, free)] @ tangent)


def _convexified_step(
    hessian: np.ndarray, gradient: np.ndarray, jacobian: np.ndarray, residual: np.ndarray
) -> tuple[np.ndarray, np.ndarray, bool]:
    """The null-space step (m,), the multipliers (3,) and whether the reduced Hessian was convexified.

    The normal part ``-J^+ residual`` (the pseudo-inverse: singular values below :data:`RANK_CUTOFF` of the
    largest count as zero, the directions an arm stretched toward a target beyond its reach cannot move
    the hand in) and the tangential part minimizing the quadratic model on ``J d = 0`` with the reduced
    Hessian's eigenvalues replaced by their magnitudes, at least :data:`CURVATURE_FLOOR` relative.
    """
    left, singular, right = np.linalg.svd(jacobian, full_matrices=True)
    rank = int(np.sum(singular > RANK_CUTOFF * singular[0])) if singular[0] > 0.0 else 0
    tangent = right[rank:].T
    inverse = right[:rank].T @ (left[:, :rank] / singular[:rank]).T  # (m, 3)
    normal = -inverse @ residual
    values, vectors = np.linalg.eigh(tangent.T @ hessian @ tangent)
    floor = CURVATURE_FLOOR * max(1.0, float(np.max(np.abs(values), initial=0.0)))
    along = vectors.T @ (tangent.T @ (gradient + hessian @ normal))
    move = normal - tangent @ (vectors @ (along / np.maximum(np.abs(values), floor)))
    multipliers = -inverse.T @ (gradient + hessian @ move)
    return move, multipliers, bool(np.any(values < floor))
