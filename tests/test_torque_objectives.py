"""The torque objectives: values from the inverse dynamics, Gauss-Newton Hessians, the load study's trend."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY
from motionpred.framework.testing import composed_config, random_design, small_problem

pytest.importorskip("pinocchio")


def _torque_ratios(problem, z: np.ndarray) -> np.ndarray:
    """tau / S at the instants (T, n), from the dynamics directly."""
    samples = problem.samples(z)
    dynamics = problem.context.dynamics
    return dynamics.torques(samples.q[0], samples.q[1], samples.q[2]) / dynamics.strength


def _jacobian(fun, z: np.ndarray, step: float = 1e-6) -> np.ndarray:
    return np.array([(fun(z + step * e) - fun(z - step * e)) / (2 * step) for e in np.eye(z.size)]).T


def test_torque_value_and_gauss_newton_hessian() -> None:
    term = REGISTRY.create("objective", {"name": "torque", "weight": 2.0, "exact_hessian": False})
    problem = small_problem(objectives=[term])
    z = random_design(problem, seed=5, scale=0.6)
    ratio = _torque_ratios(problem, z)
    assert problem.objective(z)[0] == pytest.approx(2.0 * np.sum(ratio**2), rel=1e-12)
    jac = _jacobian(lambda x: _torque_ratios(problem, x).ravel(), z)
    np.testing.assert_allclose(problem.objective_hessian(z), 2.0 * 2.0 * jac.T @ jac, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("trajectory", [None, "poly6"])
def test_torque_hessian_is_exact(trajectory) -> None:
    """Gauss-Newton plus the torques' second derivatives: the Hessian, against differences of the gradient in z."""
    term = REGISTRY.create("objective", {"name": "torque", "weight": 1.5})
    problem = small_problem(trajectory=trajectory, objectives=[term])
    z = random_design(problem, seed=4, scale=0.6 if trajectory is None else 1.5)
    reference = _jacobian(lambda x: problem.objective(x)[1], z)
    hessian = problem.objective_hessian(z)
    np.testing.assert_allclose(hessian, 0.5 * (reference + reference.T), rtol=1e-4, atol=1e-5 * np.abs(reference).max())
    gauss_newton = REGISTRY.create("objective", {"name": "torque", "weight": 1.5, "exact_hessian": False})
    assert np.abs(problem.objective_hessian(z, [gauss_newton]) - hessian).max() > 1e-3 * np.abs(hessian).max()


def test_torque_hessian_every_reuses_the_last_exact_hessian() -> None:
    """hessian_every=3: the exact Hessian at the 1st and 4th request, the 1st one's at the 2nd and 3rd."""
    lagged = REGISTRY.create("objective", {"name": "torque", "weight": 1.5, "hessian_every": 3})
    exact = REGISTRY.create("objective", {"name": "torque", "weight": 1.5, "hessian_every": 1})
    problem = small_problem(objectives=[lagged])
    first, second, third = (random_design(problem, seed=seed, scale=0.6) for seed in (4, 7, 9))
    at_first = problem.objective_hessian(first)
    np.testing.assert_allclose(at_first, problem.objective_hessian(first, [exact]), rtol=1e-12, atol=0.0)
    np.testing.assert_array_equal(problem.objective_hessian(second), at_first)
    np.testing.assert_array_equal(problem.objective_hessian(third), at_first)
    at_second = problem.objective_hessian(second, [exact])
    assert np.abs(at_second - at_first).max() > 1e-2 * np.abs(at_first).max()
    np.testing.assert_allclose(problem.objective_hessian(second), at_second, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("value", [0, -2, 2.5, True, "6"])
def test_torque_hessian_every_must_be_a_positive_integer(value) -> None:
    with pytest.raises(UserError, match=r"^objective\.torque\.hessian_every must be an integer"):
        REGISTRY.create("objective", {"name": "torque", "hessian_every": value})


def test_torque_change_value_and_gauss_newton_hessian() -> None:
    term = REGISTRY.create("objective", {"name": "torque_change"})
    problem = small_problem(objectives=[term])
    z = random_design(problem, seed=6, scale=0.6)
    steps = np.diff(problem.context.times) * problem.context.dynamics.duration

    def residuals(x: np.ndarray) -> np.ndarray:
        return (np.diff(_torque_ratios(problem, x), axis=0) / np.sqrt(steps)[:, None]).ravel()

    assert problem.objective(z)[0] == pytest.approx(np.sum(residuals(z) ** 2), rel=1e-12)
    jac = _jacobian(residuals, z)
    np.testing.assert_allclose(problem.objective_hessian(z), 2.0 * jac.T @ jac, rtol=1e-6, atol=1e-8)


def test_effort_is_the_absolute_work() -> None:
    term = REGISTRY.create("objective", {"name": "effort", "smoothing": 1e-9})
    problem = small_problem(objectives=[term])
    z = random_design(problem, seed=8, scale=0.6)
    samples = problem.samples(z)
    dynamics = problem.context.dynamics
    tau = dynamics.torques(samples.q[0], samples.q[1], samples.q[2])
    power = np.abs(tau * samples.q[1] / dynamics.duration)  # revolute joints: rad/s
    work = np.trapezoid(power.sum(axis=1), problem.context.times * dynamics.duration)
    assert work > 0.1
    assert problem.objective(z)[0] == pytest.approx(work, rel=1e-6)


def test_effort_hessian_is_its_convex_gauss_newton_part() -> None:
    """sum_j w_j phi''(P) grad P grad P^T, with grad P by finite differences."""
    smoothing = 0.5
    term = REGISTRY.create("objective", {"name": "effort", "smoothing": smoothing})
    problem = small_problem(objectives=[term])
    z = random_design(problem, seed=9, scale=0.6)
    dynamics = problem.context.dynamics

    def power(x: np.ndarray) -> np.ndarray:
        samples = problem.samples(x)
        return (dynamics.torques(samples.q[0], samples.q[1], samples.q[2]) * samples.q[1] / dynamics.duration).ravel()

    gaps = np.diff(problem.context.times) * dynamics.duration
    weights = np.zeros(problem.n_time)
    weights[:-1] += gaps / 2
    weights[1:] += gaps / 2
    p = power(z)
    curvature = np.repeat(weights, problem.model.dof) * smoothing**2 / (p**2 + smoothing**2) ** 1.5
    jac = _jacobian(power, z)
    np.testing.assert_allclose(problem.objective_hessian(z), jac.T @ (curvature[:, None] * jac), rtol=1e-6, atol=1e-9)


@pytest.mark.slow
def test_peak_shoulder_torque_grows_with_the_load_and_is_reproducible() -> None:
    """The load study in small: santos21, the torque objective, 15 instants, two targets (within and beyond reach)."""
    from motionpred.framework.results.dynamics_outputs import dynamics_metrics
    from motionpred.framework.run.pipeline import run

    for reach in ("seed_066", "ahead_110"):
        peaks = []
        for load in (0, 5, 10):
            config = composed_config(["+experiment=load_effect", f"reach={reach}", f"load.mass_kg={load}", "n_time=15"])
            solved = run(config)
            assert solved.result.success, solved.result.message
            peaks.append(
                dynamics_metrics(solved.problem, solved.problem.samples(solved.result.z))["peak_torque_shoulder_Nm"]
            )
        assert peaks[0] < peaks[1] < peaks[2], (reach, peaks)
    again = run(composed_config(["+experiment=load_effect", "reach=ahead_110", "load.mass_kg=10", "n_time=15"]))
    np.testing.assert_array_equal(again.result.z, solved.result.z)
