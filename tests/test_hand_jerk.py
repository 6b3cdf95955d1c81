"""The hand_jerk objective (Flash & Hogan 1985) against hand-computed integrals and finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.objective import MotionContext, Samples
from motionpred.framework.registry import REGISTRY
from motionpred.plugins.objectives.hand_jerk import jerk_operator


def hand_samples(times: np.ndarray, hand: np.ndarray) -> Samples:
    """Samples of a 1-joint trajectory whose hand moves along ``hand`` (T, 3) cm at ``times`` (T,)."""
    size = len(times)
    context = MotionContext(
        times=times,
        path=np.zeros((size, 3)),
        q_init=np.zeros(1),
        q_final=np.zeros(1),
        neutral=np.zeros(1),
        lower=-np.ones(1),
        upper=np.ones(1),
        weights=np.ones(1),
        parts=("shoulder",),
    )
    return Samples(q=np.zeros((4, size, 1)), hand=hand, jacobian=np.zeros((size, 3, 1)), context=context)


def term():
    return REGISTRY.create("objective", {"name": "hand_jerk"})


def test_a_cubic_path_on_an_uneven_grid_has_its_exact_jerk_integral() -> None:
    # x(t) = a t^3 + b t^2 + c: jerk 6 a throughout; over [0.1, 0.9] the integral is 36 |a|^2 0.8
    times = np.sort(np.concatenate([[0.1, 0.9], np.random.default_rng(3).uniform(0.1, 0.9, 9)]))
    a, b, c = np.array([2.0, -1.0, 0.5]), np.array([0.0, 3.0, 1.0]), np.array([30.0, -22.0, 0.0])
    hand = np.outer(times**3, a) + np.outer(times**2, b) + c
    value, grad = term().evaluate(hand_samples(times, hand))
    assert value == pytest.approx(36.0 * (a @ a) * 0.8, rel=1e-10)
    np.testing.assert_array_equal(grad.q, 0.0)


def test_a_minimum_jerk_reach_costs_720_times_its_squared_length() -> None:
    # x = x0 + d (10 s^3 - 15 s^4 + 6 s^5): x''' = d (60 - 360 s + 360 s^2), whose square integrates to 720 |d|^2
    times = np.linspace(0.0, 1.0, 43)
    d = np.array([11.0, -33.0, 32.0])
    hand = np.outer(10 * times**3 - 15 * times**4 + 6 * times**5, d)
    value, _ = term().evaluate(hand_samples(times, hand))
    assert value == pytest.approx(720.0 * (d @ d), rel=2e-3)  # 0.11 % above it
    fine = np.linspace(0.0, 1.0, 421)
    finer, _ = term().evaluate(hand_samples(fine, np.outer(10 * fine**3 - 15 * fine**4 + 6 * fine**5, d)))
    assert finer == pytest.approx(720.0 * (d @ d), rel=1e-4)  # 10x finer: 0.005 %


def test_gradient_with_respect_to_the_hand_matches_finite_differences() -> None:
    rng = np.random.default_rng(5)
    times = np.linspace(0.0, 1.0, 12) ** 1.3
    hand = rng.normal(size=(12, 3)) * 10.0
    objective = term()
    _, grad = objective.evaluate(hand_samples(times, hand))
    step = 1e-6
    numeric = np.zeros_like(hand)
    for index in np.ndindex(hand.shape):
        shifted = hand.copy()
        shifted[index] += step
        up = objective.evaluate(hand_samples(times, shifted))[0]
        shifted[index] -= 2 * step
        numeric[index] = (up - objective.evaluate(hand_samples(times, shifted))[0]) / (2 * step)
    np.testing.assert_allclose(grad.hand, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())


def test_the_operator_is_the_central_five_point_difference_inside_an_even_grid() -> None:
    # (-x_{j-2} + 2 x_{j-1} - 2 x_{j+1} + x_{j+2}) / (2 h^3), h = 0.1; one-sided at the ends
    operator = jerk_operator(np.linspace(0.0, 1.0, 11))
    np.testing.assert_allclose(operator[5, 3:8], np.array([-0.5, 1.0, 0.0, -1.0, 0.5]) * 1000.0, atol=1e-8)
    np.testing.assert_allclose(operator[0, :5], np.array([-2.5, 9.0, -12.0, 7.0, -1.5]) * 1000.0, atol=1e-8)
    # exact for a quartic on an uneven grid: x = t^4 has jerk 24 t
    times = np.linspace(0.0, 1.0, 9) ** 1.5
    np.testing.assert_allclose(jerk_operator(times) @ times**4, 24.0 * times, atol=1e-9)


def test_fewer_than_five_instants_is_a_user_error() -> None:
    times = np.linspace(0.0, 1.0, 4)
    with pytest.raises(UserError, match=r"objective\.hand_jerk needs at least 5 instants \(n_time\); got 4"):
        term().evaluate(hand_samples(times, np.zeros((4, 3))))
