"""Joint torques at the samples of a trajectory, for the objective terms of the torques."""

from __future__ import annotations

import numpy as np
from motionpred.framework.dynamics.inverse import InverseDynamics
from motionpred.framework.errors import UserError
from motionpred.framework.objective import Samples


def sample_dynamics(samples: Samples, term: str) -> InverseDynamics:
    """The body dynamics the samples' context carries; a UserError naming ``term`` where it carries none."""
    dynamics = samples.context.dynamics
    if dynamics is None:
        raise UserError(f"objective.{term}: the problem carries no body dynamics (build it with a subject)")
    return dynamics


def torque_jacobians(samples: Samples, term: str) -> tuple[InverseDynamics, np.ndarray, np.ndarray]:
    """The dynamics, the torques (T, n) and their Jacobians with respect to the samples (T, n, 3, n).

    ``jac[j, i, k, l] = d tau_i(t_j) / d q^(k)_l(t_j)`` for the orders k = 0 (position), 1, 2 in normalized time.
    The last result is kept on the dynamics: the terms of one problem ask for it at the same samples in turn.
    """
    dynamics = sample_dynamics(samples, term)
    q = samples.q
    cached = getattr(dynamics, "_sampled", None)
    if cached is not None and cached[0].shape == q[:3].shape and np.array_equal(cached[0], q[:3]):
        return dynamics, cached[1], cached[2]
    result = dynamics.derivatives(q[0], q[1], q[2])
    dynamics._sampled = (q[:3].copy(), result.tau, result.jacobian)
    return dynamics, result.tau, result.jacobian


def time_weights(times: np.ndarray, duration: float) -> np.ndarray:
    """Trapezoid weights (T,) of the instants, s: ``sum_j w_j f(t_j)`` approximates the integral of f over the motion."""
    gaps = np.diff(times) * duration
    weights = np.zeros_like(times, dtype=float)
    weights[:-1] += gaps / 2
    weights[1:] += gaps / 2
    return weights
