"""Compiled (numba) kernels of the lifted interior point's Newton step: per-instant products and the chain rule.

Shapes: T instants, n joints, m free coefficients per joint, N = n m design
variables (joint-major: ``z[i m + k]`` is coefficient k of joint i); ``basis``
(T, m) maps a joint's coefficients to its position at the instants.

The Newton step's kernels take and return named tuples (numba compiles them as typed
tuples, so the fields cost what separate arguments cost): :class:`LiftedState`,
:class:`BoundGaps`, :class:`Linearization`, :class:`ReducedSystem`, :class:`Direction`
and :class:`OptimalityParts`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np  # noqa: E402
from motionpred.framework.numerics.banded import band_cholesky_solve
from motionpred.framework.numerics.numba_cache import inner_kernel, kernel  # (sets the cache folder)


class LiftedState(NamedTuple):
    """The lifted variables besides z and their multipliers (the interior point's iterate, less z and nu)."""

    #: Hand offsets, shape (T, 3), cm.
    sigma: np.ndarray
    #: Ball slacks ``w_j`` (T,), cm^2.
    w: np.ndarray
    #: Multipliers of the hand equalities (T, 3).
    y: np.ndarray
    #: Multipliers of the ball equalities (T,).
    eta: np.ndarray
    #: Multipliers of the bounds ``w_j <= b`` (T,).
    v: np.ndarray
    #: Multipliers of the lower and upper bounds on z, each (N,) (0 where the bound is infinite).
    z_lower: np.ndarray
    z_upper: np.ndarray


class BoundGaps(NamedTuple):
    """The bounds at a point z: ``z - lower`` and ``upper - z`` (N,) (1 where the bound is infinite), which
    bounds are finite (N,) bool, and the balls' bound ``b`` on w (cm^2)."""

    lower_gap: np.ndarray
    upper_gap: np.ndarray
    has_lower: np.ndarray
    has_upper: np.ndarray
    bound: float


class Linearization(NamedTuple):
    """The first derivatives at a point: the objective's gradient (N,), the hand Jacobians in q (T, 3, n) and the
    basis (T, m) that carries them to z."""

    gradient: np.ndarray
    jacobian: np.ndarray
    basis: np.ndarray


class ReducedSystem(NamedTuple):
    """The factored reduced matrix K of the Newton step and the per-instant terms eliminated into it.

    ``factor`` is the dense lower Cholesky factor (N, N) of K where ``order`` is None, else the lower band
    factor (width, N) of K permuted by ``order`` (N,) (:mod:`motionpred.framework.numerics.banded`);
    ``delta`` the inertia correction; ``S_j = s_scalar_j I + s_outer_j sigma_j sigma_j^T`` (each (T,)) and
    ``sigma_w = v / (b - w)`` (T,).
    """

    factor: np.ndarray
    order: np.ndarray | None
    delta: float
    s_scalar: np.ndarray
    s_outer: np.ndarray
    sigma_w: np.ndarray


class Direction(NamedTuple):
    """A Newton direction: dz (N,), d sigma (T, 3), dw (T,), dy (T, 3), d eta (T,), dv (T,), dz_L, dz_U (N,)."""

    dz: np.ndarray
    d_sigma: np.ndarray
    dw: np.ndarray
    dy: np.ndarray
    d_eta: np.ndarray
    dv: np.ndarray
    dz_lower: np.ndarray
    dz_upper: np.ndarray


class OptimalityParts(NamedTuple):
    """The parts of IPOPT's optimality error (:func:`optimality_parts`)."""

    #: The largest dual residual (z, sigma and w rows) and the largest constraint residual.
    dual: float
    primal: float
    #: The sum and count of the multipliers (y, eta and the bound multipliers).
    multipliers: float
    multiplier_count: int
    #: The sum and count of the bound multipliers.
    bound_sum: float
    bound_count: int
    #: The complementarity products v (b - w), z_L gap_L and z_U gap_U at the finite bounds.
    products: np.ndarray


@kernel
def joint_matrices(curvature, prismatic, axes, weights, jacobian, sigma, scalar, outer):  # pragma: no cover - compiled
    """Per instant ``C_j + scalar_j J_j^T J_j + outer_j u_j u_j^T`` with ``u_j = J_j^T sigma_j``, shape (T, n, n),
    in one pass.

    ``C_j`` is ``curvature`` where given (then overwritten and returned), else the DH chain's hand Hessian
    contracted with ``weights`` from its joint axes, as
    :func:`motionpred.framework.numerics.dh_numba.contracted_hessians` computes it: ``(w_j x z_i) . J_j[:, k]``
    for i <= k, zero for a prismatic joint i. numba compiles a kernel for each type of ``curvature`` and prunes
    the other branch.

    Parameters
    ----------
    curvature : ndarray, shape (T, n, n), or None
        Symmetric; overwritten.
    prismatic : ndarray, shape (n,), bool
    axes : ndarray, shape (T, n, 3)
        The joint axes of :func:`motionpred.framework.numerics.dh_numba.hand_jacobians` (unread where
        ``curvature`` is given).
    weights : ndarray, shape (T, 3)
        The multipliers the hand Hessian is contracted with (unread where ``curvature`` is given).
    jacobian : ndarray, shape (T, 3, n)
    sigma : ndarray, shape (T, 3)
    scalar, outer : ndarray, shape (T,)
    """
    count, _, n = jacobian.shape
    if curvature is None:
        out = np.empty((count, n, n))
    else:
        out = curvature
    u = np.zeros(n)
    for t in range(count):
        for i in range(n):
            u[i] = jacobian[t, 0, i] * sigma[t, 0] + jacobian[t, 1, i] * sigma[t, 1] + jacobian[t, 2, i] * sigma[t, 2]
        for i in range(n):
            c0 = c1 = c2 = 0.0  # w_j x z_i
            if curvature is None and not prismatic[i]:
                c0 = weights[t, 1] * axes[t, i, 2] - weights[t, 2] * axes[t, i, 1]
                c1 = weights[t, 2] * axes[t, i, 0] - weights[t, 0] * axes[t, i, 2]
                c2 = weights[t, 0] * axes[t, i, 1] - weights[t, 1] * axes[t, i, 0]
            for j in range(i, n):
                product = (
                    jacobian[t, 0, i] * jacobian[t, 0, j]
                    + jacobian[t, 1, i] * jacobian[t, 1, j]
                    + jacobian[t, 2, i] * jacobian[t, 2, j]
                )
                if curvature is None:
                    base = c0 * jacobian[t, 0, j] + c1 * jacobian[t, 1, j] + c2 * jacobian[t, 2, j]
                else:
                    base = curvature[t, i, j]
                value = base + scalar[t] * product + outer[t] * u[i] * u[j]
                out[t, i, j] = value
                out[t, j, i] = value
    return out


@inner_kernel
def _jacobian_transpose(jacobian, values, basis):  # pragma: no cover - compiled
    """``sum_j (J_j Phi_j)^T v_j``, shape (N,), for Jacobians (T, 3, n), v (T, 3) and basis (T, m)."""
    count, _, n = jacobian.shape
    m = basis.shape[1]
    out = np.zeros(n * m)
    for t in range(count):
        for i in range(n):
            joint = (
                jacobian[t, 0, i] * values[t, 0] + jacobian[t, 1, i] * values[t, 1] + jacobian[t, 2, i] * values[t, 2]
            )
            for k in range(m):
                out[i * m + k] += joint * basis[t, k]
    return out


@kernel
def jacobian_transpose(jacobian, values, basis):  # pragma: no cover - compiled
    """:func:`_jacobian_transpose`, callable from Python (the kernels call that one, which has no Python wrapper)."""
    return _jacobian_transpose(jacobian, values, basis)


@inner_kernel
def _jacobian_times(jacobian, step, basis):  # pragma: no cover - compiled
    """``J_j Phi_j dz`` at every instant, shape (T, 3), for Jacobians (T, 3, n), dz (N,) and basis (T, m)."""
    count, _, n = jacobian.shape
    m = basis.shape[1]
    out = np.zeros((count, 3))
    for t in range(count):
        for i in range(n):
            joint = 0.0
            for k in range(m):
                joint += basis[t, k] * step[i * m + k]
            for a in range(3):
                out[t, a] += jacobian[t, a, i] * joint
    return out


@kernel
def jacobian_times(jacobian, step, basis):  # pragma: no cover - compiled
    """:func:`_jacobian_times`, callable from Python (the kernels call that one, which has no Python wrapper)."""
    return _jacobian_times(jacobian, step, basis)


@kernel
def postures(offset, basis, z):  # pragma: no cover - compiled
    """``q[t, i] = offset[t, i] + sum_k basis[t, k] z[i m + k]``, shape (T, n)."""
    count, n = offset.shape
    m = basis.shape[1]
    out = np.zeros((count, n))
    for t in range(count):
        for i in range(n):
            value = offset[t, i]
            for k in range(m):
                value += basis[t, k] * z[i * m + k]
            out[t, i] = value
    return out


@inner_kernel
def _cholesky_solve(factor, rhs):  # pragma: no cover - compiled
    """Solve ``L L^T x = rhs`` with the lower triangle L of ``factor`` (N, N) (LAPACK dpotrf's, upper ignored)."""
    n = rhs.shape[0]
    x = rhs.copy()
    for i in range(n):
        value = x[i]
        for k in range(i):
            value -= factor[i, k] * x[k]
        x[i] = value / factor[i, i]
    for i in range(n - 1, -1, -1):
        value = x[i]
        for k in range(i + 1, n):
            value -= factor[k, i] * x[k]
        x[i] = value / factor[i, i]
    return x


@kernel
def cholesky_solve(factor, rhs):  # pragma: no cover - compiled
    """:func:`_cholesky_solve`, callable from Python (the kernels call that one, which has no Python wrapper)."""
    return _cholesky_solve(factor, rhs)


@inner_kernel
def factored_solve(factor, order, rhs):  # pragma: no cover - compiled
    """Solve ``K x = rhs`` (N,) with the factor of :class:`ReducedSystem`: dense where ``order`` is None, else
    banded. numba compiles a kernel for each type of ``order`` and prunes the other branch, so that a dense
    problem compiles no banded solve."""
    if order is None:
        return _cholesky_solve(factor, rhs)
    return band_cholesky_solve(factor, order, rhs)


@kernel
def newton_direction(
    system, state, gaps, linearization, extra_rhs, mu, hand_residual, ball_residual
):  # pragma: no cover - compiled
    """The interior point's Newton direction from the factored reduced matrix (see
    :mod:`motionpred.framework.numerics.interior_point` for the equations).

    With ``S_j = s_scalar_j I + s_outer_j sigma_j sigma_j^T`` and
    ``k_j = 2 sigma_j ((sigma_w_j + delta) c_ball_j + mu / (b - w_j))``:
    ``rhs = -g - sum_j (J_j Phi_j)^T (S_j c_hand_j + k_j) + mu / gap_L - mu / gap_U + extra_rhs``,
    ``dz = K^{-1} rhs``, ``d sigma = J Phi dz + c_hand``, ``y + dy = S d sigma + k``,
    ``dw = 2 sigma . d sigma + c_ball``, ``eta + d eta = (sigma_w + delta) dw + mu / (b - w)``,
    ``v + dv = mu / (b - w) + sigma_w dw``, bound duals ``z + dz_B = mu / gap -+ z dz / gap``.

    Parameters
    ----------
    system : ReducedSystem
    state : LiftedState
    gaps : BoundGaps
    linearization : Linearization
    extra_rhs : ndarray, shape (N,)
        Added to the right-hand side (the sampled limits' barrier gradient).
    mu : float
        Barrier parameter.
    hand_residual : ndarray, shape (T, 3)
    ball_residual : ndarray, shape (T,)
        The constraint residuals c_hand (cm) and c_ball (cm^2): the current ones or a second-order correction's.

    Returns
    -------
    Direction
    """
    factor, order, delta, s_scalar, s_outer, sigma_w = system
    sigma, w, y, eta, v, z_lower, z_upper = state
    lower_gap, upper_gap, has_lower, has_upper, bound = gaps
    gradient, jacobian, basis = linearization
    count = sigma.shape[0]
    weights = np.zeros((count, 3))
    k = np.zeros((count, 3))
    for t in range(count):
        gap = bound - w[t]
        central = (sigma_w[t] + delta) * ball_residual[t] + mu / gap
        along = (
            sigma[t, 0] * hand_residual[t, 0] + sigma[t, 1] * hand_residual[t, 1] + sigma[t, 2] * hand_residual[t, 2]
        )
        for a in range(3):
            k[t, a] = 2.0 * sigma[t, a] * central
            weights[t, a] = s_scalar[t] * hand_residual[t, a] + s_outer[t] * sigma[t, a] * along + k[t, a]
    rhs = extra_rhs - gradient - _jacobian_transpose(jacobian, weights, basis)
    n = rhs.shape[0]
    for i in range(n):
        if has_lower[i]:
            rhs[i] += mu / lower_gap[i]
        if has_upper[i]:
            rhs[i] -= mu / upper_gap[i]
    dz = factored_solve(factor, order, rhs)
    d_sigma = _jacobian_times(jacobian, dz, basis)
    dy = np.zeros((count, 3))
    dw = np.zeros(count)
    d_eta = np.zeros(count)
    dv = np.zeros(count)
    for t in range(count):
        for a in range(3):
            d_sigma[t, a] += hand_residual[t, a]
        along = sigma[t, 0] * d_sigma[t, 0] + sigma[t, 1] * d_sigma[t, 1] + sigma[t, 2] * d_sigma[t, 2]
        for a in range(3):
            dy[t, a] = s_scalar[t] * d_sigma[t, a] + s_outer[t] * sigma[t, a] * along + k[t, a] - y[t, a]
        gap = bound - w[t]
        dw[t] = 2.0 * along + ball_residual[t]
        d_eta[t] = (sigma_w[t] + delta) * dw[t] + mu / gap - eta[t]
        dv[t] = mu / gap - v[t] + sigma_w[t] * dw[t]
    dz_lower = np.zeros(n)
    dz_upper = np.zeros(n)
    for i in range(n):
        if has_lower[i]:
            dz_lower[i] = mu / lower_gap[i] - z_lower[i] - z_lower[i] / lower_gap[i] * dz[i]
        if has_upper[i]:
            dz_upper[i] = mu / upper_gap[i] - z_upper[i] + z_upper[i] / upper_gap[i] * dz[i]
    return Direction(dz, d_sigma, dw, dy, d_eta, dv, dz_lower, dz_upper)


@kernel
def violation(hand, path, sigma, w):  # pragma: no cover - compiled
    """``sum_j ||x_j - p_j - s_j||_1 + sum_j | ||s_j||^2 - w_j |``: the lifted constraints' l1 violation."""
    total = 0.0
    for t in range(hand.shape[0]):
        square = 0.0
        for a in range(3):
            total += abs(hand[t, a] - path[t, a] - sigma[t, a])
            square += sigma[t, a] * sigma[t, a]
        total += abs(square - w[t])
    return total


@inner_kernel
def _fraction(alpha, value, step, tau):  # pragma: no cover - compiled
    if step < 0.0:
        limit = -tau * value / step
        if limit < alpha:
            return limit
    return alpha


@kernel
def primal_fraction(ball_gap, dw, lower_gap, upper_gap, dz, has_lower, has_upper, tau):  # pragma: no cover
    """The largest alpha in (0, 1] keeping ``b - w``, ``z - lower`` and ``upper - z`` above (1 - tau) times
    their values (the fraction-to-the-boundary rule)."""
    alpha = 1.0
    for t in range(ball_gap.shape[0]):
        alpha = _fraction(alpha, ball_gap[t], -dw[t], tau)
    for i in range(dz.shape[0]):
        if has_lower[i]:
            alpha = _fraction(alpha, lower_gap[i], dz[i], tau)
        if has_upper[i]:
            alpha = _fraction(alpha, upper_gap[i], -dz[i], tau)
    return alpha


@kernel
def dual_fraction(v, dv, z_lower, dz_lower, z_upper, dz_upper, has_lower, has_upper, tau):  # pragma: no cover
    """As :func:`primal_fraction` for the bound multipliers v, z_L and z_U."""
    alpha = 1.0
    for t in range(v.shape[0]):
        alpha = _fraction(alpha, v[t], dv[t], tau)
    for i in range(z_lower.shape[0]):
        if has_lower[i]:
            alpha = _fraction(alpha, z_lower[i], dz_lower[i], tau)
        if has_upper[i]:
            alpha = _fraction(alpha, z_upper[i], dz_upper[i], tau)
    return alpha


@kernel
def barrier_logs(ball_gap, lower_gap, upper_gap, has_lower, has_upper):  # pragma: no cover - compiled
    """``sum log(b - w) + sum log(z - lower) + sum log(upper - z)`` over the finite bounds; -inf where a gap
    is not positive (the barrier function is then +inf)."""
    total = 0.0
    for t in range(ball_gap.shape[0]):
        if ball_gap[t] <= 0.0:
            return -np.inf
        total += math.log(ball_gap[t])
    for i in range(lower_gap.shape[0]):
        if has_lower[i]:
            if lower_gap[i] <= 0.0:
                return -np.inf
            total += math.log(lower_gap[i])
        if has_upper[i]:
            if upper_gap[i] <= 0.0:
                return -np.inf
            total += math.log(upper_gap[i])
    return total


@kernel
def optimality_parts(linearization, extra_dual, hand, path, state, gaps):  # pragma: no cover - compiled
    """The parts of IPOPT's optimality error at a point with hand positions ``hand`` (T, 3) cm on a path
    ``path`` (T, 3) cm, for the multipliers in ``state`` (:class:`LiftedState`) and the bounds in ``gaps``
    (:class:`BoundGaps`); unused entries at the end of the products are cut off.

    ``extra_dual`` (N,) is added to the z rows (the sampled limits' ``A^T nu``).

    Returns
    -------
    OptimalityParts
    """
    gradient, jacobian, basis = linearization
    sigma, w, y, eta, v, z_lower, z_upper = state
    lower_gap, upper_gap, has_lower, has_upper, bound = gaps
    dual_z = gradient + extra_dual + _jacobian_transpose(jacobian, y, basis)
    n = dual_z.shape[0]
    count = sigma.shape[0]
    products = np.zeros(count + 2 * n)
    used = 0
    multipliers = 0.0
    bound_sum = 0.0
    bound_count = 0
    dual = 0.0
    for i in range(n):
        value = dual_z[i]
        if has_lower[i]:
            value -= z_lower[i]
            products[used] = z_lower[i] * lower_gap[i]
            used += 1
            bound_sum += z_lower[i]
            bound_count += 1
        if has_upper[i]:
            value += z_upper[i]
            products[used] = z_upper[i] * upper_gap[i]
            used += 1
            bound_sum += z_upper[i]
            bound_count += 1
        value = abs(value)
        if value > dual:  # max(dual, value) as numba computes it (its builtin max is a compile of its own)
            dual = value
    primal = 0.0
    for t in range(count):
        square = 0.0
        for a in range(3):
            stationarity = abs(-y[t, a] + 2.0 * eta[t] * sigma[t, a])
            if stationarity > dual:
                dual = stationarity
            offset = abs(hand[t, a] - path[t, a] - sigma[t, a])
            if offset > primal:
                primal = offset
            square += sigma[t, a] * sigma[t, a]
            multipliers += abs(y[t, a])
        ball = abs(square - w[t])
        if ball > primal:
            primal = ball
        slack = abs(-eta[t] + v[t])
        if slack > dual:
            dual = slack
        multipliers += abs(eta[t])
        products[used] = v[t] * (bound - w[t])
        used += 1
        bound_sum += v[t]
        bound_count += 1
    multipliers += bound_sum
    return OptimalityParts(dual, primal, multipliers, 4 * count + bound_count, bound_sum, bound_count, products[:used])


@kernel
def bound_gaps(z, lower, upper, has_lower, has_upper):  # pragma: no cover - compiled
    """``z - lower`` and ``upper - z``, each (N,), 1 where the bound is infinite."""
    n = z.shape[0]
    lower_gap = np.zeros(n)
    upper_gap = np.zeros(n)
    for i in range(n):
        lower_gap[i] = z[i] - lower[i] if has_lower[i] else 1.0
        upper_gap[i] = upper[i] - z[i] if has_upper[i] else 1.0
    return lower_gap, upper_gap


@kernel
def bound_barrier_diagonal(z_lower, z_upper, lower_gap, upper_gap, has_lower, has_upper):  # pragma: no cover
    """The primal-dual barrier Hessian of the bounds on z, ``z_L / gap_L + z_U / gap_U`` (N,) (0 where none)."""
    n = z_lower.shape[0]
    out = np.zeros(n)
    for i in range(n):
        if has_lower[i]:
            out[i] += z_lower[i] / lower_gap[i]
        if has_upper[i]:
            out[i] += z_upper[i] / upper_gap[i]
    return out


@kernel
def barrier_slope(gradient, dz, dw, lower_gap, upper_gap, ball_gap, has_lower, has_upper, mu):  # pragma: no cover
    """The directional derivative of the barrier function (bounds on z and the balls' slacks) along (dz, dw):
    ``g . dz - mu (sum dz / gap_L - sum dz / gap_U - sum dw / (b - w))``."""
    slope = 0.0
    barrier = 0.0
    for i in range(dz.shape[0]):
        slope += gradient[i] * dz[i]
        if has_lower[i]:
            barrier += dz[i] / lower_gap[i]
        if has_upper[i]:
            barrier -= dz[i] / upper_gap[i]
    for t in range(dw.shape[0]):
        barrier -= dw[t] / ball_gap[t]
    return slope - mu * barrier


@inner_kernel
def _clipped(value, low, high):  # pragma: no cover - compiled
    """``min(max(value, low), high)``, as numba's min and max compare (without typing a tuple of two for each)."""
    if low > value:
        value = low
    if high < value:
        value = high
    return value


@kernel
def safeguard(v, ball_gap, z_lower, lower_gap, z_upper, upper_gap, has_lower, has_upper, mu, kappa):  # pragma: no cover
    """Each bound multiplier clipped into ``[mu / (kappa gap), kappa mu / gap]`` (IPOPT's safeguard); the
    multipliers of infinite bounds are 0. Returns new v (T,), z_L (N,), z_U (N,)."""
    v_out = np.zeros(v.shape[0])
    for t in range(v.shape[0]):
        v_out[t] = _clipped(v[t], mu / (kappa * ball_gap[t]), kappa * mu / ball_gap[t])
    n = z_lower.shape[0]
    lower_out = np.zeros(n)
    upper_out = np.zeros(n)
    for i in range(n):
        if has_lower[i]:
            lower_out[i] = _clipped(z_lower[i], mu / (kappa * lower_gap[i]), kappa * mu / lower_gap[i])
        if has_upper[i]:
            upper_out[i] = _clipped(z_upper[i], mu / (kappa * upper_gap[i]), kappa * mu / upper_gap[i])
    return v_out, lower_out, upper_out
