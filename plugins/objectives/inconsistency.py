"""Inconsistency: joint velocity against the joint's overall direction of motion."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from motionpred.framework.measures import inconsistency, inconsistency_curvature
from motionpred.framework.objective import MotionContext, Objective, SampleGradient, SampleHessian, Samples
from motionpred.framework.part_weights import checked_part_weights, joint_weights
from motionpred.framework.registry import register


@register("objective", "inconsistency")
class Inconsistency(Objective):
    """Penalizes back-and-forth joint motion.

    The seed's equation (Mi 2004) is lost with its figures; this is a
    reconstruction with the same intent. With the overall direction of joint
    i, ``s_i = sign(qF_i - qI_i)``,

        f = sum_j sum_i c_i max(0, -s_i qdot_i(t_j))^2       where s_i != 0,
        f = sum_j sum_i c_i qdot_i(t_j)^2                     where qF_i = qI_i,

    so only velocity that opposes the way the joint must go overall (or any
    velocity of a joint that must end where it started) costs. It is
    continuously differentiable.

    Parameters
    ----------
    weight : float
    part_weights : mapping of body part to weight, or ``"model"``, optional
        ``c_i`` by the joint's body part, ``default`` (1) for parts not named;
        ``"model"``: the model's discomfort weights; all ones when not given.
    """

    def __init__(self, weight: float = 1.0, part_weights: Mapping[str, Any] | str | None = None) -> None:
        super().__init__(weight)
        self.part_weights = checked_part_weights("objective.inconsistency.part_weights", part_weights)
        self._weights: tuple[MotionContext, np.ndarray] | None = None

    def weights_of(self, context: MotionContext) -> np.ndarray:
        """``c``, shape (n,), for the context's joints; kept for the last context (a solve asks at every point)."""
        if self._weights is None or self._weights[0] is not context:
            self._weights = (context, joint_weights(self.part_weights, context))
        return self._weights[1]

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        return inconsistency(samples, self.weights_of(samples.context))

    def hessian(self, samples: Samples) -> SampleHessian:
        return inconsistency_curvature(samples, self.weights_of(samples.context))
