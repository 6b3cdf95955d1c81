"""Effort: the absolute mechanical work of the joints over the movement."""

from __future__ import annotations

import numpy as np
from motionpred.framework.dynamics.sampled import time_weights, torque_jacobians
from motionpred.framework.errors import UserError
from motionpred.framework.objective import Objective, SampleGradient, SampleHessian, Samples
from motionpred.framework.registry import register

#: Smoothing of |P| (W): sqrt(P^2 + delta^2) - delta differs from |P| by less than delta.
EFFORT_SMOOTHING_W = 0.1


@register("objective", "effort")
class Effort(Objective):
    """Absolute mechanical work, J: f = sum_j w_j sum_i (sqrt(P_ij^2 + delta^2) - delta).

    ``P_ij = tau_i(t_j) qdot_i(t_j)`` is joint i's mechanical power (W) at instant
    j, ``w_j`` the trapezoid weights of the instants in seconds, ``delta`` the
    smoothing (0.1 W by default) that makes |P| twice differentiable. Positive
    and negative work both cost, as in the absolute-work criteria of Berret et
    al. (2008, PLoS Comput Biol 4:e1000194); it is a mechanical, not a metabolic, measure.
    The Hessian is of Gauss-Newton type, ``sum w_j phi''(P) grad P grad P^T`` with
    ``phi(P) = sqrt(P^2 + delta^2)``, which drops ``phi'(P) d^2 P`` and stays positive semi-definite.

    Parameters
    ----------
    weight : float
    smoothing : float
        delta, W (> 0).
    """

    needs_dynamics = True

    def __init__(self, weight: float = 1.0, smoothing: float = EFFORT_SMOOTHING_W) -> None:
        super().__init__(weight)
        if isinstance(smoothing, bool) or not isinstance(smoothing, (int, float)) or not smoothing > 0:
            raise UserError(f"objective.effort.smoothing must be a number > 0 (W); got {smoothing!r}")
        self.smoothing = float(smoothing)

    def _power(self, samples: Samples) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Weights w (T,) s, power P (T, n) W and dP/d samples (T, n, 3, n)."""
        dynamics, tau, jac = torque_jacobians(samples, self.plugin_name)
        _, speed, _ = dynamics.physical(samples.q[0], samples.q[1], samples.q[2])
        power = tau * speed
        d_power = speed[:, :, None, None] * jac
        joints = np.arange(tau.shape[1])
        d_power[:, joints, 1, joints] += tau * dynamics.velocity_scale
        return time_weights(samples.context.times, dynamics.duration), power, d_power

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        weights, power, d_power = self._power(samples)
        root = np.sqrt(power**2 + self.smoothing**2)
        value = float(np.sum(weights[:, None] * (root - self.smoothing)))
        grad = np.zeros_like(samples.q)
        grad[:3] = np.einsum("ti,tikl->ktl", weights[:, None] * power / root, d_power)
        return value, SampleGradient(q=grad)

    def hessian(self, samples: Samples) -> SampleHessian:
        weights, power, d_power = self._power(samples)
        curvature = weights[:, None] * self.smoothing**2 / (power**2 + self.smoothing**2) ** 1.5
        return SampleHessian(q=np.zeros_like(samples.q), gauss_newton=np.sqrt(curvature)[:, :, None, None] * d_power)
