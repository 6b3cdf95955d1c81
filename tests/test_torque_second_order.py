"""The torque objective's second-order term: against central differences of Pinocchio's first derivatives."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.load import Load

pytest.importorskip("pinocchio")

from motionpred.plugins.objectives.torque import _second_order_blocks  # noqa: E402


def _random_state(model, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Samples (3, T, n) within the joint ranges and torque weights (T, n)."""
    rng = np.random.default_rng(seed)
    q = model.lower + rng.uniform(0.1, 0.9, (count, model.dof)) * (model.upper - model.lower)
    samples = np.stack([q, rng.normal(0.0, 2.0, q.shape), rng.normal(0.0, 8.0, q.shape)])
    return samples, rng.normal(0.0, 0.05, q.shape)


def _reference_blocks(dynamics, samples: np.ndarray, weights: np.ndarray, step: float = 1e-5) -> np.ndarray:
    """``sum_i w_i d^2 tau_i`` (T, 3, n, 3, n): central differences of the weighted Jacobian in every q and q'
    (the torques are linear in q'', so its columns follow from symmetry)."""
    count, n = weights.shape
    blocks = np.zeros((count, 3, n, 3, n))
    for order in (0, 1):
        for joint in range(n):
            columns = []
            for sign in (1.0, -1.0):
                shifted = samples.copy()
                shifted[order, :, joint] += sign * step
                jacobian = dynamics.derivatives(*shifted).jacobian
                columns.append(np.einsum("ti,tikl->tkl", weights, jacobian))
            blocks[:, :, :, order, joint] = (columns[0] - columns[1]) / (2 * step)
    blocks[:, :2, :, 2, :] = blocks[:, 2, :, :2, :].transpose(0, 2, 3, 1)
    blocks[:, 2, :, 2, :] = 0.0
    return blocks


@pytest.mark.parametrize(
    "name, load",
    [("santos15", Load()), ("santos21", Load()), ("santos21", Load(5.0, np.array([10.0, -20.0, 30.0])))],
)
def test_second_order_blocks_match_differences(name: str, load: Load) -> None:
    model = load_model(name)
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, load, 0.9)
    samples, weights = _random_state(model, 3, seed=7)
    blocks = _second_order_blocks(dynamics, samples, weights, step=1e-7)
    reference = _reference_blocks(dynamics, samples, weights)
    scale = np.abs(reference).max()
    # the q'-q' block comes from the mass matrix alone (Christoffel's symbols): compare it on its own
    np.testing.assert_allclose(blocks[:, 1, :, 1, :], reference[:, 1, :, 1, :], rtol=1e-5, atol=1e-7 * scale)
    np.testing.assert_allclose(blocks, 0.5 * (reference + reference.transpose(0, 3, 4, 1, 2)), atol=1e-6 * scale)
    assert np.abs(reference[:, 1, :, 1, :]).max() > 1e-3 * scale  # the velocity terms are not negligible
    np.testing.assert_array_equal(blocks, blocks.transpose(0, 3, 4, 1, 2))
