"""Velocity profiles of a motion in seconds: the hand's speed and each joint's velocity, with their peaks.

The trajectories are sampled in normalized time t in [0, 1]; a movement of
``duration`` seconds has time ``duration * t`` s and velocities
``(dq/dt) / duration``. The hand's velocity is the chain's Jacobian times the
joint velocities, exact at each sample (no finite differences).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.model import KinematicModel


@dataclass(frozen=True)
class Peak:
    """The largest absolute value of a profile: its time (s) and value (profile units)."""

    time: float
    value: float


def hand_speed(model: KinematicModel, q: np.ndarray, dq: np.ndarray, duration: float = 1.0) -> np.ndarray:
    """Speed of the hand point, cm/s, shape (D,).

    Parameters
    ----------
    model : KinematicModel
    q, dq : ndarray, shape (D, n)
        Joint positions (rad; cm for prismatic joints) and their derivatives per unit normalized time.
    duration : float
        The movement's duration, s.
    """
    _, jacobian = model.fk_jacobian(np.atleast_2d(q))
    velocity = np.einsum("tan,tn->ta", jacobian, np.atleast_2d(dq)) / duration
    return np.linalg.norm(velocity, axis=1)


def joint_velocities(model: KinematicModel, dq: np.ndarray, duration: float = 1.0) -> np.ndarray:
    """Joint velocities in display units: deg/s for revolute joints, cm/s for prismatic ones, shape (D, n)."""
    rate = np.atleast_2d(dq) / duration
    return np.where(model.revolute, np.degrees(rate), rate)


def peak(seconds: np.ndarray, profile: np.ndarray) -> Peak:
    """The sample of largest absolute value of ``profile`` (shape (D,)) at ``seconds`` (D,), refined by a parabola.

    The parabola through the largest sample and its two neighbours places the peak
    between samples (exact for a profile that is quadratic near its peak).
    """
    values = np.abs(np.asarray(profile, dtype=float))
    k = int(np.argmax(values))
    if 0 < k < len(values) - 1:
        left, mid, right = values[k - 1], values[k], values[k + 1]
        curvature = left - 2.0 * mid + right
        if curvature < 0.0:
            shift = 0.5 * (left - right) / curvature
            step = 0.5 * (seconds[k + 1] - seconds[k - 1])
            return Peak(time=float(seconds[k] + shift * step), value=float(mid - 0.25 * (left - right) * shift))
    return Peak(time=float(seconds[k]), value=float(values[k]))
