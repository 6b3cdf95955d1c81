"""Hand-space minimum jerk as a cost: the integrated squared jerk of the hand (Flash & Hogan 1985)."""

from __future__ import annotations

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.objective import Objective, SampleGradient, Samples
from motionpred.framework.registry import register

#: Instants of each local interpolant: degree 4, so its third derivative is second-order accurate.
STENCIL = 5


def jerk_operator(times: np.ndarray) -> np.ndarray:
    """Third-derivative finite differences at every instant of a grid, shape (T, T).

    Row j is the third derivative at ``t_j`` of the degree-4 polynomial through ``STENCIL``
    consecutive instants, centred on ``t_j`` where the grid allows it and shifted inward at
    its ends: exact for a polynomial of degree 4 on any grid, second-order accurate in the
    spacing for a smooth function.

    Parameters
    ----------
    times : ndarray, shape (T,)
        Increasing instants, T >= 5.

    Returns
    -------
    ndarray, shape (T, T)
        ``jerk(t_j) = sum_k D[j, k] x(t_k)`` (per unit time^3).
    """
    times = np.asarray(times, dtype=float)
    size = len(times)
    operator = np.zeros((size, size))
    powers = np.arange(STENCIL)
    for row in range(size):
        first = min(max(row - STENCIL // 2, 0), size - STENCIL)
        nodes = times[first : first + STENCIL] - times[row]
        scale = (nodes[-1] - nodes[0]) / (STENCIL - 1)
        inverse = np.linalg.inv((nodes[:, None] / scale) ** powers)
        operator[row, first : first + STENCIL] = 6.0 * inverse[3] / scale**3
    return operator


@register("objective", "hand_jerk")
class HandJerk(Objective):
    """f = integral of ``|d^3 x / dt^3|^2`` over the movement, x the hand position (cm^2 per normalized time^5).

    Flash & Hogan's (1985) minimum-jerk model of reaching, as a cost on the hand rather than
    a path the hand must follow: alone, with the end points fixed, it gives a straight hand
    path with the speed profile ``30 s^2 (1 - s)^2``; beside a joint-space term it trades a
    straight hand against smooth joints. The jerk is that of the hand positions at the
    instants by local polynomial differences (:func:`jerk_operator`), its square integrated by
    the trapezoidal rule; the gradient is exact for that sum (with respect to the hand
    positions, which the problem pulls back through the hand Jacobians). It converges to the
    integral as the instants get denser: for a minimum-jerk motion 0.11 % above it at the
    seed's 43 instants, 0.005 % at 421.

    Parameters
    ----------
    weight : float
    """

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        hand = samples.hand
        if hand.shape[0] < STENCIL:
            raise UserError(f"objective.hand_jerk needs at least {STENCIL} instants (n_time); got {hand.shape[0]}")
        times = samples.context.times
        operator = jerk_operator(times)
        jerk = operator @ hand
        spans = np.zeros(len(times))
        steps = np.diff(times)
        spans[:-1] += steps / 2
        spans[1:] += steps / 2
        grad_hand = operator.T @ (2.0 * spans[:, None] * jerk)
        return float(np.sum(spans * np.sum(jerk**2, axis=1))), SampleGradient(
            q=np.zeros_like(samples.q), hand=grad_hand
        )
