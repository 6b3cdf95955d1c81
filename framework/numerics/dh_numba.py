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
def _chain(
    theta, d, a, cos_alpha, sin_alpha, prismatic, tool, base, q, axes, origins, hand, rotation, turned
):  # pragma: no cover - compiled
    """Joint axes and origins (n, 3) and the hand (3,) of one posture ``q`` (n,), into ``axes``, ``origins`` and
    ``hand``; ``rotation`` and ``turned`` (3, 3) are work buffers."""
    n = q.shape[0]
    for r in range(3):
        for c in range(3):
            rotation[r, c] = base[r, c]
        hand[r] = base[r, 3]  # the origin, until the tool is added
    for k in range(n):
        for r in range(3):
            axes[k, r] = rotation[r, 2]
            origins[k, r] = hand[r]
        angle = theta[k]
        offset = d[k]
        if prismatic[k]:
            offset += q[k]
        else:
            angle += q[k]
        ct, st = math.cos(angle), math.sin(angle)
        ca, sa = cos_alpha[k], sin_alpha[k]
        # local translation (a ct, a st, offset) and rotation Rot_z(angle) Rot_x(alpha)
        for r in range(3):
            c0, c1, c2 = rotation[r, 0], rotation[r, 1], rotation[r, 2]
            hand[r] += c0 * a[k] * ct + c1 * a[k] * st + c2 * offset
            turned[r, 0] = c0 * ct + c1 * st
            turned[r, 1] = (-c0 * st + c1 * ct) * ca + c2 * sa
            turned[r, 2] = -(-c0 * st + c1 * ct) * sa + c2 * ca
        for r in range(3):
            for c in range(3):
                rotation[r, c] = turned[r, c]
    for r in range(3):
        hand[r] += rotation[r, 0] * tool[0] + rotation[r, 1] * tool[1] + rotation[r, 2] * tool[2]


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
    rotation = np.zeros((3, 3))
    turned = np.zeros((3, 3))
    for t in range(count):
        _chain(
            theta, d, a, cos_alpha, sin_alpha, prismatic, tool, base, q[t], axes[t], origins, hand[t], rotation, turned
        )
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
