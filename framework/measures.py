"""The measures a run reports whatever objective it minimized, on the sampled trajectory.

The objective plugins ``displacement``, ``inconsistency`` and ``path_penalty``
minimize these same measures; the metrics of result.json evaluate them here,
so that a run reports its displacement and inconsistency whichever plugins are
installed. Each function returns the value and its gradient with respect to
the samples (:class:`~motionpred.framework.objective.SampleGradient`); the
``*_curvature`` functions the second derivatives
(:class:`~motionpred.framework.objective.SampleHessian`).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from motionpred.framework.objective import Objective, SampleGradient, SampleHessian, Samples

#: Marler & Yang's weights gamma by body part (spine 1e4, clavicle 1e8, the arm 1).
DISCOMFORT_GAMMA = {"torso": 1.0e4, "clavicle": 1.0e8, "default": 1.0}
#: Marler & Yang's normalizing constant G.
DISCOMFORT_G = 1.0e6


def displacement(samples: Samples) -> tuple[float, SampleGradient]:
    """f = sum_j sum_i w_i (q_i(t_j) - qN_i)^2, w the model's discomfort weights (rad^2; cm^2 for prismatic joints)."""
    ctx = samples.context
    diff = samples.q[0] - ctx.neutral
    grad = np.zeros_like(samples.q)
    grad[0] = 2.0 * ctx.weights * diff
    return float(np.sum(ctx.weights * diff * diff)), SampleGradient(q=grad)


def displacement_curvature(samples: Samples) -> SampleHessian:
    """The (constant) second derivatives of :func:`displacement`."""
    curvature = np.zeros_like(samples.q)
    curvature[0] = 2.0 * samples.context.weights
    return SampleHessian(q=curvature)


def discomfort(
    samples: Samples, gamma: Mapping[str, float] = DISCOMFORT_GAMMA, G: float = DISCOMFORT_G
) -> tuple[float, SampleGradient]:
    """Marler & Yang's normalized discomfort with joint-limit penalties (dimensionless).

    For each instant j and joint i, with range r_i = qU_i - qL_i,

        f = (1 / G) sum_j sum_i [ gamma_i ((q_ij - qN_i) / r_i)^2 + G (RU_ij + RL_ij) ]

        RU_ij = R((qU_i - q_ij) / r_i),   RL_ij = R((q_ij - qL_i) / r_i),
        R(s) = ((0.1 - s) / 0.1)^3 for s < 0.1, else 0,

    ``gamma_i`` by the joint's body part (``gamma["default"]`` for the others).
    """
    ctx = samples.context
    weights = _part_weights(ctx.parts, gamma)
    span = ctx.upper - ctx.lower
    q = samples.q[0]
    normalized = (q - ctx.neutral) / span
    upper_value, upper_slope = _limit_penalty((ctx.upper - q) / span)
    lower_value, lower_slope = _limit_penalty((q - ctx.lower) / span)
    value = np.sum(weights * normalized**2) / G + np.sum(upper_value + lower_value)
    grad = np.zeros_like(samples.q)
    grad[0] = 2.0 * weights * normalized / span / G + (lower_slope - upper_slope) / span
    return float(value), SampleGradient(q=grad)


def discomfort_curvature(
    samples: Samples, gamma: Mapping[str, float] = DISCOMFORT_GAMMA, G: float = DISCOMFORT_G
) -> SampleHessian:
    """The second derivatives of :func:`discomfort`."""
    ctx = samples.context
    weights = _part_weights(ctx.parts, gamma)
    span = ctx.upper - ctx.lower
    q = samples.q[0]
    upper_curve = _limit_curvature((ctx.upper - q) / span)
    lower_curve = _limit_curvature((q - ctx.lower) / span)
    curvature = np.zeros_like(samples.q)
    curvature[0] = 2.0 * weights / span**2 / G + (upper_curve + lower_curve) / span**2
    return SampleHessian(q=curvature)


def _part_weights(parts: Sequence[str], gamma: Mapping[str, float]) -> np.ndarray:
    default = gamma.get("default", 1.0)
    return np.array([gamma.get(part, default) for part in parts])


def _limit_penalty(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """R(s) and dR/ds for the normalized distance s to a limit."""
    inside = np.clip((0.1 - s) / 0.1, 0.0, None)
    return inside**3, -30.0 * inside**2


def _limit_curvature(s: np.ndarray) -> np.ndarray:
    """d^2R/ds^2 for the normalized distance s to a limit."""
    return 600.0 * np.clip((0.1 - s) / 0.1, 0.0, None)


def inconsistency(samples: Samples, joint_weights: np.ndarray | None = None) -> tuple[float, SampleGradient]:
    """Joint velocity against the joint's overall direction of motion (rad^2 per unit normalized time^2).

    With ``s_i = sign(qF_i - qI_i)``: ``f = sum_j sum_i c_i max(0, -s_i qdot_i(t_j))^2``
    where ``s_i != 0`` and ``f = sum_j sum_i c_i qdot_i(t_j)^2`` where ``qF_i = qI_i``;
    ``c``, shape (n,), the ``joint_weights`` (all ones by default).
    """
    scale = 1.0 if joint_weights is None else joint_weights
    direction = np.sign(samples.context.q_final - samples.context.q_init)
    velocity = samples.q[1]
    # the velocity against the direction (0 where along it), all of it where the direction is 0
    opposed = velocity - direction * np.maximum(0.0, direction * velocity)
    weighted = scale * opposed
    grad = np.zeros_like(samples.q)
    np.multiply(weighted, 2.0, out=grad[1])
    return float(np.vdot(weighted, opposed)), SampleGradient(q=grad)


def inconsistency_curvature(samples: Samples, joint_weights: np.ndarray | None = None) -> SampleHessian:
    """The second derivatives of :func:`inconsistency` (piecewise constant)."""
    scale = 1.0 if joint_weights is None else joint_weights
    direction = np.sign(samples.context.q_final - samples.context.q_init)
    curvature = np.zeros_like(samples.q)
    curvature[1] = 2.0 * scale * ((direction * samples.q[1] < 0.0) | (direction == 0.0))
    return SampleHessian(q=curvature)


def path_distance(samples: Samples) -> tuple[float, SampleGradient]:
    """f = sum_j ||x(q(t_j)) - p_j||^2, the summed squared hand-to-path distance (cm^2), over the constrained
    instants (``context.constrained``)."""
    gap = samples.hand - samples.context.path
    if samples.context.constrained is not None:
        gap = np.where(samples.context.constrained[:, None], gap, 0.0)
    return float(np.sum(gap * gap)), SampleGradient(q=np.zeros_like(samples.q), hand=2.0 * gap)


def path_distance_curvature(samples: Samples) -> SampleHessian:
    """The Gauss-Newton second derivatives of :func:`path_distance` (2 per constrained instant on the hand)."""
    constrained = samples.context.constrained
    hand = np.full(samples.hand.shape[0], 2.0) if constrained is None else 2.0 * constrained
    return SampleHessian(q=np.zeros_like(samples.q), hand=hand)


class SquaredPathDistance(Objective):
    """:func:`path_distance` as an objective term: what a solver minimizes to fit the hand to the path."""

    plugin_name = "path_distance"

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        return path_distance(samples)

    def hessian(self, samples: Samples) -> SampleHessian:
        return path_distance_curvature(samples)
