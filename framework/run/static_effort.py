"""The static effort of holding a posture: the body's gravity torques (with its load) over joint strength.

Added to the end-posture prediction's displacement (:func:`motionpred.framework.run.posture.predict_posture`),
``w * sum_i (tau_i(q) / S_i)^2`` makes the predicted posture depend on the body's mass and on what the
hand carries: ``tau(q)`` are the joint torques that hold posture ``q`` at rest (gravity, the load's weight
and any external force on the hand; :meth:`InverseDynamics.derivatives` at zero velocity and
acceleration), ``S`` the joint strengths (:attr:`InverseDynamics.strength`), so the ratios are shares of
strength, as in the ``torque`` objective.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.dynamics.inverse import InverseDynamics

#: Forward-difference step of the Hessian's torque curvature, rad (cm for prismatic joints).
HESSIAN_STEP = 1e-6


@dataclass(frozen=True)
class StaticEffort:
    """The weighted static effort of a posture and its gradient.

    Attributes
    ----------
    dynamics : InverseDynamics
        The body with its load.
    weight : float
        w > 0: the effort's weight against the displacement ``sum_i w_i (q_i - qR_i)^2`` (rad^2).
    """

    dynamics: InverseDynamics
    weight: float

    def value(self, q: np.ndarray) -> float:
        """``w sum_i (tau_i(q) / S_i)^2`` (dimensionless) at posture ``q`` (n,), rad (cm for prismatic joints)."""
        still = np.zeros((1, q.size))
        ratio = self.dynamics.torques(q[None, :], still, still)[0] / self.dynamics.strength
        return self.weight * float(ratio @ ratio)

    def value_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        """The value (:meth:`value`) and its gradient (n,) in the model's units (per rad; per cm).

        Parameters
        ----------
        q : ndarray, shape (n,)
            Posture, rad (cm for prismatic joints).
        """
        still = np.zeros((1, q.size))
        derivatives = self.dynamics.derivatives(q[None, :], still, still)
        strength = self.dynamics.strength
        ratio = derivatives.tau[0] / strength
        return self.weight * float(ratio @ ratio), 2.0 * self.weight * (ratio / strength) @ derivatives.d_q[0]

    def newton_terms(self, q: np.ndarray, exact: bool) -> tuple[float, np.ndarray, np.ndarray]:
        """The value, its gradient (n,) and its Hessian (n, n) at ``q`` (n,) (Newton's posture prediction,
        :class:`motionpred.framework.numerics.posture_newton.PostureTerm`).

        The Hessian is ``2 w (D^T S^-2 D + sum_i tau_i / S_i^2 d^2 tau_i / dq^2)``, ``D = d tau / d q``: the
        second part by forward differences (step :data:`HESSIAN_STEP`) of the analytical ``D^T r`` with
        ``r = tau / S^2`` held, one call of the dynamics at the n + 1 postures; with ``exact`` false the
        first (Gauss-Newton) part alone.
        """
        n = q.size
        strength = self.dynamics.strength
        postures = q[None, :] + (np.vstack([np.zeros(n), HESSIAN_STEP * np.eye(n)]) if exact else np.zeros((1, n)))
        still = np.zeros_like(postures)
        derivatives = self.dynamics.derivatives(postures, still, still)
        ratio = derivatives.tau[0] / strength
        pulled = (ratio / strength) @ derivatives.d_q[0]  # D^T r
        scaled = derivatives.d_q[0] / strength[:, None]
        hessian = 2.0 * self.weight * scaled.T @ scaled
        if exact:
            moved = np.einsum("i,kij->kj", ratio / strength, derivatives.d_q[1:])  # row k: D(q + h e_k)^T r
            curvature = (moved - pulled[None, :]) / HESSIAN_STEP
            hessian += self.weight * (curvature + curvature.T)
        return self.weight * float(ratio @ ratio), 2.0 * self.weight * pulled, hessian
