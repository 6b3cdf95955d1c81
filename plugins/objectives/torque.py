"""Joint torque objectives: squared torque over strength, and torque change (Uno, Kawato & Suzuki 1989)."""

from __future__ import annotations

import numpy as np
from motionpred.framework.dynamics.inverse import InverseDynamics
from motionpred.framework.dynamics.sampled import sample_dynamics, torque_jacobians
from motionpred.framework.dynamics.segments import CM
from motionpred.framework.errors import UserError
from motionpred.framework.objective import Objective, SampleGradient, SampleHessian, Samples
from motionpred.framework.registry import register

#: Central-difference step of the mass matrix along the torque weights: the largest joint's move, rad (cm).
MASS_STEP = 1e-4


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
    after Chaffin, Andersson & Martin 2006). Lo, Huang & Metaxas (2002, Multibody Syst Dyn 8:433)
    predicted arm motion by minimizing such a function of joint torque.

    The value and gradient come from one sweep of the compiled Newton-Euler and its
    adjoint (:mod:`motionpred.framework.dynamics.dh_rnea`; Pinocchio's derivatives for a URDF
    model). The Hessian in each instant's samples (q, q', q'') is
    ``2 J^T J + 2 sum_i (tau_i / S_i^2) d^2 tau_i``, J = d (tau / S): the first
    part exact (Gauss-Newton, J from Pinocchio's analytical derivatives), the second
    by forward differences of the adjoint's gradient in q (step :attr:`STEP`), its
    q'-q' block from the mass matrix (:func:`_second_order_blocks`; the torques are
    linear in q''). The torques stay large at the optimum (the body's weight), where
    Gauss-Newton alone converges slowly (423 interior-point iterations on the seed's
    21-DOF example against 76); the second part only for the static torques, or only
    its q-q block, converged worse than Gauss-Newton (459, 1549 iterations).
    ``exact_hessian: false`` keeps Gauss-Newton only.

    That Hessian takes about 35 times the gradient's time (n + 1 adjoint sweeps an
    instant, in one compiled call); the problem computes it at every ``hessian_every``-th request of a solve
    only and reuses the last one in between (:attr:`Objective.hessian_every`: Shamanskii's
    lagged Newton method). On the seed's example every 8th iteration took 87 iterations
    against 67 with a fresh Hessian at each, 11 Hessians instead of 67.

    Parameters
    ----------
    weight : float
    exact_hessian : bool
        True (default): the second part too.
    hessian_every : int
        k >= 1: the Hessian afresh at the 1st, (k+1)-th, (2k+1)-th ... request (default 8); 1: at every one.
    """

    needs_dynamics = True
    #: Forward-difference step of the torques' second derivatives, rad and rad per unit normalized time.
    STEP = 1e-6

    def __init__(self, weight: float = 1.0, exact_hessian: bool = True, hessian_every: int = 8) -> None:
        super().__init__(weight)
        if not isinstance(exact_hessian, bool):
            raise UserError(f"objective.torque.exact_hessian must be true or false; got {exact_hessian!r}")
        if isinstance(hessian_every, bool) or not isinstance(hessian_every, int) or hessian_every < 1:
            raise UserError(f"objective.torque.hessian_every must be an integer >= 1; got {hessian_every!r}")
        self.exact_hessian = exact_hessian
        self.hessian_every = hessian_every

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        dynamics = sample_dynamics(samples, self.plugin_name)
        q = samples.q
        tau, gradient = dynamics.weighted_gradient(q[0], q[1], q[2], np.zeros(q[0].shape), 2.0 / dynamics.strength**2)
        grad = np.zeros_like(q)
        grad[:3] = gradient.transpose(1, 0, 2)
        return float(np.sum((tau / dynamics.strength) ** 2)), SampleGradient(q=grad)

    def hessian(self, samples: Samples) -> SampleHessian:
        dynamics, tau, jac = torque_jacobians(samples, self.plugin_name)
        residuals = np.sqrt(2.0) * jac / dynamics.strength[None, :, None, None]
        if not self.exact_hessian:
            return SampleHessian(q=np.zeros_like(samples.q), gauss_newton=residuals)
        blocks = _second_order_blocks(dynamics, samples.q[:3], 2.0 * tau / dynamics.strength**2, self.STEP)
        count, n = tau.shape
        flat = residuals.reshape(count, n, 3 * n)
        blocks += np.matmul(flat.transpose(0, 2, 1), flat).reshape(blocks.shape)  # Gauss-Newton, per instant
        return SampleHessian(q=np.zeros_like(samples.q), blocks=blocks)


def _second_order_blocks(dynamics: InverseDynamics, q: np.ndarray, weights: np.ndarray, step: float) -> np.ndarray:
    """``sum_i w_i d^2 tau_i`` per instant in its samples (q, q', q''), shape (T, 3, n, 3, n).

    ``weights`` (T, n) are the w_i, ``q`` (3, T, n) the samples. The torques are linear in q'' and quadratic in q'; with the mass matrix M (the
    Jacobian in q'', in the samples' units), Christoffel's symbols give the q'-q' block from
    derivatives of M alone::

        d^2 (w.tau) / dq'_j dq'_k = A_jk + A_kj - D_j (d M_jk / d q along w / D),

    ``A_jk = d (M^T w)_j / d q_k`` (the q''-q block) and D the model-to-SI unit of each joint.
    So forward differences of the gradient of w.tau in each joint's position (step ``step``) give the
    q columns (the q-q, q'-q and q''-q blocks), a central difference of M along w / D the rest: n + 1
    gradients (one reverse sweep each, all of an instant in one compiled call,
    :meth:`InverseDynamics.shifted_gradients`) and two mass matrices, where differences of the full
    first derivatives in q and q' would take 2 n Jacobians.
    """
    from motionpred.framework.dynamics.second_order import second_order_blocks  # numba: runs with dynamics only

    count = weights.shape[0]
    gradients = dynamics.shifted_gradients(q[0], q[1], q[2], weights, step)  # (T, n + 1, 3, n)
    unit = np.where(dynamics.model.revolute, 1.0, CM)
    direction = weights / unit  # (T, n): w / D, per unit of the samples
    largest = np.abs(direction).max(axis=1, keepdims=True)
    spacing = np.divide(MASS_STEP, largest, out=np.zeros_like(largest), where=largest > 0.0)  # (T, 1)
    moved_mass = dynamics.mass_matrices(np.concatenate([q[0] + spacing * direction, q[0] - spacing * direction]))
    spacing = np.where(spacing > 0.0, spacing, 1.0)[:, :, None]
    along = (moved_mass[:count] - moved_mass[count:]) / (2.0 * spacing)  # d M / d q along w / D, (T, n, n)
    return second_order_blocks(gradients, float(step), unit, along)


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
