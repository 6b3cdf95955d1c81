"""Compiled (numba) assembly of the torques' second derivatives from forward differences of their weighted gradient.

The torque objective's Hessian (``motionpred.plugins.objectives.torque``) takes, at each instant, the
gradient of ``w . tau`` in the samples (q, q', q'') at the instant's positions and with each joint's
position moved by a step (:meth:`motionpred.framework.dynamics.inverse.InverseDynamics.shifted_gradients`).
This kernel turns them into the per-instant blocks of ``sum_i w_i d^2 tau_i`` in one pass, where the
array operations it replaces took four passes over the (T, 3, n, 3, n) blocks and their temporaries; each
entry is computed with the same floating-point operations as those did, so the blocks are the same bit for
bit. Imported where the torque term's Hessian is first computed (runs with dynamics only); compiled on
first use and cached on disk (:mod:`motionpred.framework.numerics.numba_cache`).
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.numerics import numba_cache  # noqa: F401  (sets the cache folder before numba compiles)
from numba import njit


@njit(cache=True)
def second_order_blocks(gradients, step, unit, along):  # pragma: no cover - compiled
    """``sum_i w_i d^2 tau_i`` per instant in its samples (q, q', q''), shape (T, 3, n, 3, n).

    Parameters
    ----------
    gradients : ndarray, shape (T, n + 1, 3, n)
        The gradient of ``w . tau`` in each instant's samples (model units), ``[:, 0]`` at the samples and
        ``[:, j + 1]`` with joint j's position moved by ``step``.
    step : float
        The forward-difference step, rad (cm).
    unit : ndarray, shape (n,)
        The model-to-SI unit D of each joint (1 for revolute joints, 0.01 m per cm for prismatic ones).
    along : ndarray, shape (T, n, n)
        ``d M / d q`` along ``w / D``, M the mass matrix in the samples' units.

    The q columns (q-q, q'-q and q''-q blocks) are the differences, the q-q block symmetrized and the q
    rows mirrored from the columns; the q'-q' block is Christoffel's, ``A_jk + A_kj - D_j along_jk``
    with A the q''-q block, symmetrized; the q'-q'', q''-q' and q''-q'' blocks are zero.
    """
    count, variants, orders, n = gradients.shape
    blocks = np.zeros((count, orders, n, orders, n))
    for t in range(count):
        for k in range(orders):
            for i in range(n):
                for j in range(n):
                    blocks[t, k, i, 0, j] = (gradients[t, j + 1, k, i] - gradients[t, 0, k, i]) / step
        for i in range(n):
            for j in range(i + 1, n):
                mean = 0.5 * (blocks[t, 0, i, 0, j] + blocks[t, 0, j, 0, i])
                blocks[t, 0, i, 0, j] = mean
                blocks[t, 0, j, 0, i] = mean
            blocks[t, 0, i, 0, i] = 0.5 * (blocks[t, 0, i, 0, i] + blocks[t, 0, i, 0, i])
        for k in range(1, orders):
            for i in range(n):
                for j in range(n):
                    blocks[t, 0, i, k, j] = blocks[t, k, j, 0, i]
        for i in range(n):
            for j in range(i, n):
                upper = blocks[t, 2, i, 0, j] + blocks[t, 2, j, 0, i] - unit[i] * along[t, i, j]
                lower = blocks[t, 2, j, 0, i] + blocks[t, 2, i, 0, j] - unit[j] * along[t, j, i]
                blocks[t, 1, i, 1, j] = 0.5 * (upper + lower)
                blocks[t, 1, j, 1, i] = 0.5 * (lower + upper)
    return blocks
