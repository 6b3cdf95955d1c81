"""Joint displacement from the neutral posture (Mi 2004; the seed's discomfort)."""

from __future__ import annotations

import numpy as np

from framework.objective import Objective, SampleGradient, SampleHessian, Samples
from framework.registry import register


@register("objective", "displacement")
class Displacement(Objective):
    """f = sum_j sum_i w_i (q_i(t_j) - qN_i)^2, w the model's discomfort weights (rad^2)."""

    constant_hessian = True

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        ctx = samples.context
        diff = samples.q[0] - ctx.neutral
        grad = np.zeros_like(samples.q)
        grad[0] = 2.0 * ctx.weights * diff
        return float(np.sum(ctx.weights * diff * diff)), SampleGradient(q=grad)

    def hessian(self, samples: Samples) -> SampleHessian:
        curvature = np.zeros_like(samples.q)
        curvature[0] = 2.0 * samples.context.weights
        return SampleHessian(q=curvature)
