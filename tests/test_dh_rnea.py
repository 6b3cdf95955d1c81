"""The compiled Newton-Euler of DH chains: torques and weighted gradients against Pinocchio's RNEA and derivatives."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.load import Load

pytest.importorskip("pinocchio")

LOADS = {"empty": Load(), "5 kg": Load(5.0), "5 kg and a push": Load(5.0, np.array([10.0, -20.0, 30.0]))}


def _random_samples(model, count: int, seed: int) -> tuple[np.ndarray, ...]:
    """Positions within the joint ranges, velocities, accelerations (normalized time) and weights, each (T, n)."""
    rng = np.random.default_rng(seed)
    q = model.lower + rng.uniform(0.1, 0.9, (count, model.dof)) * (model.upper - model.lower)
    return q, rng.normal(0.0, 2.0, q.shape), rng.normal(0.0, 8.0, q.shape), rng.normal(0.0, 1.0, q.shape)


@pytest.mark.parametrize("load", sorted(LOADS))
@pytest.mark.parametrize("name", ["santos15", "santos21"])
def test_compiled_torques_and_gradients_equal_pinocchio(name: str, load: str) -> None:
    model = load_model(name)
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS[load], 1.1)
    assert dynamics.compiled is not None
    q, velocity, acceleration, weights = _random_samples(model, 6, seed=21)
    tau, gradient = dynamics.weighted_gradient(q, velocity, acceleration, weights)
    reference = dynamics.pinocchio_torques(q, velocity, acceleration)
    np.testing.assert_allclose(tau, reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())
    np.testing.assert_allclose(dynamics.torques(q, velocity, acceleration), tau, rtol=0, atol=0)
    jacobian = dynamics.derivatives(q, velocity, acceleration).jacobian  # Pinocchio's analytical derivatives
    expected = np.einsum("ti,tikl->tkl", weights, jacobian)
    for order in range(3):
        np.testing.assert_allclose(
            gradient[:, order], expected[:, order], rtol=1e-9, atol=1e-9 * np.abs(expected[:, order]).max()
        )


def test_tau_scale_gives_the_gradient_of_the_squared_torques() -> None:
    model = load_model("santos15")
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS["5 kg"], 0.7)
    q, velocity, acceleration, _ = _random_samples(model, 4, seed=2)
    scale = 2.0 / dynamics.strength**2
    tau, gradient = dynamics.weighted_gradient(q, velocity, acceleration, np.zeros(q.shape), scale)
    jacobian = dynamics.derivatives(q, velocity, acceleration).jacobian
    expected = np.einsum("ti,tikl->tkl", scale * tau, jacobian)
    np.testing.assert_allclose(gradient, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_urdf_model_gradient_by_finite_differences() -> None:
    """A URDF model has no compiled kernel: Pinocchio's derivatives give its gradient, checked by differences."""
    model = load_model("urdf_example")
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS["5 kg and a push"], 0.9)
    assert dynamics.compiled is None
    q, velocity, acceleration, weights = _random_samples(model, 3, seed=4)
    _, gradient = dynamics.weighted_gradient(q, velocity, acceleration, weights)
    step = 1e-6
    for order in range(3):
        for joint in range(model.dof):
            shifted = [q.copy(), velocity.copy(), acceleration.copy()]
            shifted[order][:, joint] += step
            up = np.sum(weights * dynamics.torques(*shifted), axis=1)
            shifted[order][:, joint] -= 2 * step
            down = np.sum(weights * dynamics.torques(*shifted), axis=1)
            np.testing.assert_allclose(gradient[:, order, joint], (up - down) / (2 * step), rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("name", ["santos15", "santos21", "urdf_example"])
def test_shifted_gradients_equal_the_gradients_at_the_moved_positions(name: str) -> None:
    """The n + 1 gradients an instant of one call (the compiled kernel keeps the frames before each moved joint
    from the variant before it) equal, bit for bit, the gradients computed afresh with each joint moved."""
    model = load_model(name)
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS["5 kg and a push"], 1.3)
    q, velocity, acceleration, weights = _random_samples(model, 5, seed=8)
    step = 1e-3
    shifted = dynamics.shifted_gradients(q, velocity, acceleration, weights, step)
    assert shifted.shape == (5, model.dof + 1, 3, model.dof)
    np.testing.assert_array_equal(shifted[:, 0], dynamics.weighted_gradient(q, velocity, acceleration, weights)[1])
    for joint in range(model.dof):
        moved = q.copy()
        moved[:, joint] += step
        _, expected = dynamics.weighted_gradient(moved, velocity, acceleration, weights)
        np.testing.assert_array_equal(shifted[:, joint + 1], expected)
        assert not np.allclose(shifted[:, joint + 1, 0], shifted[:, 0, 0], rtol=1e-9, atol=0)
