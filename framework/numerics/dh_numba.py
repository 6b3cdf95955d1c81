"""Compiled (numba) DH kinematics: hand positions, Jacobians and the contracted hand Hessian of a batch.

The same quantities as :mod:`motionpred.framework.kinematics.dh` (standard DH,
``A_i = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)``, any alpha),
as plain loops over the postures and joints: per posture the chain of
rotations and origins, the Jacobian columns ``J_k = z_{k-1} x (x - o_{k-1})``
(``z_{k-1}`` for a prismatic joint), and, contracted with weights ``w`` (T, 3),
the Hessian ``sum_a w_a d2 x_a / dq_i dq_j = (w x z_{i-1}) . J_j`` for i <= j
(zero for a prismatic joint i), mirrored. Lengths in cm, angles in rad. The
kernels are compiled on first use and cached on disk
(:mod:`motionpred.framework.numerics.numba_cache`).
"""

from __future__ import annotations

import math

import numpy as np  # noqa: E402
from motionpred.framework.kinematics.dh import DHTable  # noqa: E402
from motionpred.framework.numerics.numba_cache import inner_kernel, kernel  # (sets the cache folder)


@inner_kernel
def _chain(theta, d, a, cos_alpha, sin_alpha, prismatic, tool, base, q, axes, origins, hand):  # pragma: no cover
    """Joint axes and origins (n, 3) and the hand (3,) of one posture ``q`` (n,), into ``axes``, ``origins`` and
    ``hand``. The rotation is kept as nine scalars (row r, column c: ``r{r}{c}``), each joint's
    ``Rot_z(angle) Rot_x(alpha)`` applied to them in place."""
    r00, r01, r02 = base[0, 0], base[0, 1], base[0, 2]
    r10, r11, r12 = base[1, 0], base[1, 1], base[1, 2]
    r20, r21, r22 = base[2, 0], base[2, 1], base[2, 2]
    x0, x1, x2 = base[0, 3], base[1, 3], base[2, 3]  # the origin, until the tool is added
    for k in range(q.shape[0]):
        axes[k, 0], axes[k, 1], axes[k, 2] = r02, r12, r22
        origins[k, 0], origins[k, 1], origins[k, 2] = x0, x1, x2
        angle = theta[k]
        offset = d[k]
        if prismatic[k]:
            offset += q[k]
        else:
            angle += q[k]
        ct, st = math.cos(angle), math.sin(angle)
        ca, sa, length = cos_alpha[k], sin_alpha[k], a[k]
        # local translation (a ct, a st, offset) and rotation Rot_z(angle) Rot_x(alpha), row by row
        x0 += r00 * length * ct + r01 * length * st + r02 * offset
        x1 += r10 * length * ct + r11 * length * st + r12 * offset
        x2 += r20 * length * ct + r21 * length * st + r22 * offset
        s0, s1, s2 = -r00 * st + r01 * ct, -r10 * st + r11 * ct, -r20 * st + r21 * ct
        r00, r10, r20 = r00 * ct + r01 * st, r10 * ct + r11 * st, r20 * ct + r21 * st
        r01, r11, r21 = s0 * ca + r02 * sa, s1 * ca + r12 * sa, s2 * ca + r22 * sa
        r02, r12, r22 = -s0 * sa + r02 * ca, -s1 * sa + r12 * ca, -s2 * sa + r22 * ca
    hand[0] = x0 + (r00 * tool[0] + r01 * tool[1] + r02 * tool[2])
    hand[1] = x1 + (r10 * tool[0] + r11 * tool[1] + r12 * tool[2])
    hand[2] = x2 + (r20 * tool[0] + r21 * tool[1] + r22 * tool[2])


@inner_kernel
def _columns(prismatic, hand, axes, origins, jacobian):  # pragma: no cover - compiled
    """The Jacobian (3, n) of one posture from its axes and origins, into ``jacobian``."""
    for k in range(axes.shape[0]):
        if prismatic[k]:
            for r in range(3):
                jacobian[r, k] = axes[k, r]
        else:
            e0, e1, e2 = hand[0] - origins[k, 0], hand[1] - origins[k, 1], hand[2] - origins[k, 2]
            jacobian[0, k] = axes[k, 1] * e2 - axes[k, 2] * e1
            jacobian[1, k] = axes[k, 2] * e0 - axes[k, 0] * e2
            jacobian[2, k] = axes[k, 0] * e1 - axes[k, 1] * e0


@kernel
def hand_jacobians(theta, d, a, cos_alpha, sin_alpha, prismatic, tool, base, q):  # pragma: no cover - compiled
    """Hand positions (T, 3), Jacobians (T, 3, n) and joint axes (T, n, 3) for postures ``q`` (T, n)."""
    count, n = q.shape
    hand = np.zeros((count, 3))
    jacobian = np.zeros((count, 3, n))
    axes = np.zeros((count, n, 3))
    origins = np.zeros((n, 3))
    for t in range(count):
        _chain(theta, d, a, cos_alpha, sin_alpha, prismatic, tool, base, q[t], axes[t], origins, hand[t])
        _columns(prismatic, hand[t], axes[t], origins, jacobian[t])
    return hand, jacobian, axes


@kernel
def contracted_hessians(prismatic, axes, jacobian, weights):  # pragma: no cover - compiled
    """``sum_a w_ta d2 x_a / dq_i dq_j``, shape (T, n, n), from the joint axes (T, n, 3) and Jacobians (T, 3, n)
    of :func:`hand_jacobians` and weights (T, 3)."""
    count, _, n = jacobian.shape
    out = np.zeros((count, n, n))
    for t in range(count):
        w0, w1, w2 = weights[t, 0], weights[t, 1], weights[t, 2]
        for i in range(n):
            if prismatic[i]:
                continue
            # w x z_i
            u0 = w1 * axes[t, i, 2] - w2 * axes[t, i, 1]
            u1 = w2 * axes[t, i, 0] - w0 * axes[t, i, 2]
            u2 = w0 * axes[t, i, 1] - w1 * axes[t, i, 0]
            for j in range(i, n):
                value = u0 * jacobian[t, 0, j] + u1 * jacobian[t, 1, j] + u2 * jacobian[t, 2, j]
                out[t, i, j] = value
                out[t, j, i] = value
    return out


class CompiledDHKinematics:
    """The compiled kernels bound to one DH table (its arrays copied once, contiguous, with cos and sin of alpha)."""

    def __init__(self, table: DHTable) -> None:
        self._arrays = (
            np.ascontiguousarray(table.theta, dtype=np.float64),
            np.ascontiguousarray(table.d, dtype=np.float64),
            np.ascontiguousarray(table.a, dtype=np.float64),
            np.cos(np.asarray(table.alpha, dtype=np.float64)),
            np.sin(np.asarray(table.alpha, dtype=np.float64)),
            np.ascontiguousarray(table.prismatic, dtype=np.bool_),
            np.ascontiguousarray(table.tool, dtype=np.float64),
            np.ascontiguousarray(table.base, dtype=np.float64),
        )

    def hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, n) -> hand (T, 3) cm, Jacobian (T, 3, n), joint axes (T, n, 3) (what the Hessian needs)."""
        return hand_jacobians(*self._arrays, np.ascontiguousarray(q, dtype=np.float64))

    def contracted_hessians(self, axes: np.ndarray, jacobian: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """The hand Hessian contracted with ``weights`` (T, 3), shape (T, n, n), from the joint axes (T, n, 3)
        and Jacobians (T, 3, n) of :meth:`hand_jacobians` at the same postures."""
        return contracted_hessians(self._arrays[5], axes, jacobian, np.ascontiguousarray(weights, dtype=np.float64))
