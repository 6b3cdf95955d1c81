"""Joint torque objectives: squared torque over strength, and torque change (Uno, Kawato & Suzuki 1989)."""

from __future__ import annotations

import numpy as np
from motionpred.framework.dynamics.sampled import torque_jacobians
from motionpred.framework.objective import Objective, SampleGradient, SampleHessian, Samples
from motionpred.framework.registry import register


def _sample_gradient(samples: Samples, jac: np.ndarray, weights: np.ndarray) -> SampleGradient:
    """Pull ``weights`` (T, n) = d f / d tau back through ``jac`` (T, n, 3, n) to the samples."""
    grad = np.zeros_like(samples.q)
    grad[:3] = np.einsum("ti,tikl->ktl", weights, jac)
    return SampleGradient(q=grad)


@register("objective", "torque")
class Torque(Objective):
    """f = sum_j sum_i (tau_i(t_j) / S_i)^2: joint torques over joint strength, squared (dimensionless).

    The torques are the inverse dynamics of the subject's body (gravity along -z,
    inertia, velocity terms, the load in the hand) for a movement lasting
    ``duration`` s; S_i the joint's strength (:mod:`motionpred.framework.dynamics.strength`,
    after Chaffin, Andersson & Martin 2006). Lo, Huang & Sherman (2002)
    predicted arm motion by minimizing such a function of joint torque. The
    Hessian is Gauss-Newton: ``2 sum_j (d tau_j / S)^T (d tau_j / S)``, exact
    up to the torques' second derivatives.
    """

    needs_dynamics = True

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        dynamics, tau, jac = torque_jacobians(samples, self.plugin_name)
        ratio = tau / dynamics.strength
        return float(np.sum(ratio**2)), _sample_gradient(samples, jac, 2.0 * ratio / dynamics.strength)

    def hessian(self, samples: Samples) -> SampleHessian:
        dynamics, _, jac = torque_jacobians(samples, self.plugin_name)
        residuals = np.sqrt(2.0) * jac / dynamics.strength[None, :, None, None]
        return SampleHessian(q=np.zeros_like(samples.q), gauss_newton=residuals)


@register("objective", "torque_change")
class TorqueChange(Objective):
    """The minimum torque-change criterion (Uno, Kawato & Suzuki 1989, Biol Cybern 61:89-101).

    f = integral of sum_i (d tau_i / dt / S_i)^2 dt over the movement (1/s), by
    differences between neighbouring instants:

        f = sum_j sum_i ((tau_i(t_j+1) - tau_i(t_j)) / S_i)^2 / (duration (t_j+1 - t_j)).

    Gauss-Newton Hessian of those squared differences.
    """

    needs_dynamics = True

    def _parts(self, samples: Samples) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        dynamics, tau, jac = torque_jacobians(samples, self.plugin_name)
        scale = 1.0 / np.sqrt(np.diff(samples.context.times) * dynamics.duration)  # (T-1,)
        mix = np.zeros((scale.size, scale.size + 1))
        rows = np.arange(scale.size)
        mix[rows, rows], mix[rows, rows + 1] = -scale, scale
        return mix, tau / dynamics.strength, jac / dynamics.strength[None, :, None, None]

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        mix, ratio, jac = self._parts(samples)
        change = mix @ ratio  # (T-1, n)
        return float(np.sum(change**2)), _sample_gradient(samples, jac, 2.0 * mix.T @ change)

    def hessian(self, samples: Samples) -> SampleHessian:
        mix, _, jac = self._parts(samples)
        return SampleHessian(q=np.zeros_like(samples.q), gauss_newton=np.sqrt(2.0) * jac, gauss_newton_mix=mix)
