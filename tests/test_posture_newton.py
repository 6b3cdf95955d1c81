"""Newton's posture prediction (:mod:`motionpred.framework.numerics.posture_newton`) against independent references.

References: scipy's SLSQP on the same ball-constrained problem (exact gradients,
from the neutral posture, tight tolerances), finite differences of the optimum
in the target for the multipliers, and the joint limits themselves.
"""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.numerics.posture_newton import _kkt_step, newton_posture
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.testing import small_model
from scipy.optimize import minimize

#: Targets in front of and beside the body (cm): the region of the reach studies, and the seed's.
REACH_TARGETS = [
    (41.0, -55.0, 32.0),
    (20.0, -40.0, 0.0),
    (30.0, -60.0, 20.0),
    (50.0, -30.0, 10.0),
    (45.0, -45.0, 5.0),
    (35.0, -65.0, 30.0),
    (28.0, -50.0, 40.0),
    (52.0, -25.0, 35.0),
]
EPS = 1e-4


def scipy_posture(model, target: np.ndarray, eps: float, start: np.ndarray | None = None) -> np.ndarray:
    """SLSQP on ``min w (q - qN)^2  s.t.  ||x - target||^2 <= eps`` within the limits, from ``start`` (default: the
    neutral posture)."""
    w, neutral = model.weights, model.neutral

    def reach(q: np.ndarray) -> float:
        return float(eps - np.sum((model.fk(q) - target) ** 2))

    def reach_jacobian(q: np.ndarray) -> np.ndarray:
        x, jac = model.fk_jacobian(q)
        return -2.0 * (x - target) @ jac

    result = minimize(
        lambda q: (float(np.sum(w * (q - neutral) ** 2)), 2.0 * w * (q - neutral)),
        neutral if start is None else start,
        jac=True,
        method="SLSQP",
        bounds=list(zip(model.lower, model.upper)),
        constraints=[{"type": "ineq", "fun": reach, "jac": reach_jacobian}],
        options={"ftol": 1e-14, "maxiter": 2000},
    )
    return result.x


@pytest.fixture(scope="module", params=["santos21", "santos15"])
def model(request):
    return load_model(request.param)


@pytest.mark.parametrize("target", REACH_TARGETS)
def test_prediction_reaches_the_same_optimum_as_scipy_slsqp(model, target):
    target = np.array(target)
    result = predict_posture(model, target, eps=EPS, aim=1e-2)
    reference = scipy_posture(model, target, 1e-2 * EPS)
    expected = float(np.sum(model.weights * (reference - model.neutral) ** 2))
    assert np.sum((model.fk(reference) - target) ** 2) <= 1e-2 * EPS * (1 + 1e-6)
    assert result.distance**2 <= 1e-2 * EPS
    assert result.objective == pytest.approx(expected, rel=1e-5)
    assert np.all(model.lower <= result.q) and np.all(result.q <= model.upper)


def test_newton_puts_the_hand_on_the_point_within_tolerance(model):
    target = np.array(REACH_TARGETS[0])
    outcome = newton_posture(model, target, model.neutral, model.weights, tol=1e-9)
    assert outcome.converged
    assert np.linalg.norm(model.fk(outcome.q) - target) <= 1e-9
    # first-order optimality on the free joints: 2 W (q - qN) + J^T lambda = 0
    _, jac = model.fk_jacobian(outcome.q)
    stationarity = 2.0 * model.weights * (outcome.q - model.neutral) + jac.T @ outcome.multipliers
    free = (outcome.q > model.lower + 1e-9) & (outcome.q < model.upper - 1e-9)
    assert np.abs(stationarity[free]).max() <= 1e-7


def test_multipliers_are_minus_the_optimum_sensitivity_to_the_target(model):
    target = np.array(REACH_TARGETS[1])
    base = newton_posture(model, target, model.neutral, model.weights, tol=1e-10)
    assert base.converged
    step = 1e-3

    def optimum(shifted: np.ndarray) -> float:
        outcome = newton_posture(model, shifted, base.q, model.weights, tol=1e-10, multipliers=base.multipliers)
        assert outcome.converged
        return float(np.sum(model.weights * (outcome.q - model.neutral) ** 2))

    sensitivity = np.array([(optimum(target + step * e) - optimum(target - step * e)) / (2 * step) for e in np.eye(3)])
    np.testing.assert_allclose(-base.multipliers, sensitivity, rtol=1e-4, atol=1e-7)


def test_joint_limits_hold_where_the_unconstrained_optimum_breaks_them():
    arm = small_model(seed=None)  # neutral 0, weights 1, limits +-170 deg
    arm.upper = np.radians([170.0, 170.0, 20.0])  # the wrist may barely bend: it must rest on its limit
    arm.lower = np.radians([-170.0, -170.0, -20.0])
    target = np.array([10.0, 35.0, 0.0])  # folded back toward the base: needs a strongly bent chain
    outcome = newton_posture(arm, target, arm.neutral, arm.weights, tol=1e-9)
    reference = scipy_posture(arm, target, 1e-12)
    assert outcome.converged
    assert np.linalg.norm(arm.fk(outcome.q) - target) <= 1e-9
    assert np.all(arm.lower - 1e-12 <= outcome.q) and np.all(outcome.q <= arm.upper + 1e-12)
    assert np.isclose(abs(outcome.q[2]), np.radians(20.0))
    assert np.sum(outcome.q**2) == pytest.approx(np.sum(reference**2), rel=1e-5)


def test_an_unreachable_point_does_not_converge():
    arm = small_model(seed=None)
    outcome = newton_posture(arm, np.array([80.0, 0.0, 0.0]), arm.neutral, arm.weights, tol=1e-9)
    assert not outcome.converged
    assert np.all(arm.lower <= outcome.q) and np.all(outcome.q <= arm.upper)


@pytest.mark.parametrize("fixed", [(), (0,), (2, 5)])
def test_kkt_step_solves_the_kkt_system_on_the_free_joints(fixed):
    """The step and multipliers satisfy H d + J^T lambda = -g and J d = -r on the free joints, d = 0 on the fixed
    ones, with every fixed joint's bound multiplier of the sign that keeps it there."""
    rng = np.random.default_rng(len(fixed))
    n = 7
    root = rng.normal(size=(n, n))
    hessian, gradient = root @ root.T + n * np.eye(n), rng.normal(size=n)
    jacobian, residual = rng.normal(size=(3, n)), rng.normal(size=3)
    at_upper, at_lower = np.zeros(n, bool), np.zeros(n, bool)
    at_upper[list(fixed)] = True
    kkt = _kkt_step(hessian, gradient, jacobian, residual, at_upper, at_lower)
    step, multipliers = kkt.step, kkt.multipliers
    assert not kkt.convexified
    free = ~(at_upper | at_lower)
    np.testing.assert_array_equal(step[~free], 0.0)
    np.testing.assert_allclose(jacobian @ step, -residual, atol=1e-10)
    stationarity = hessian @ step + jacobian.T @ multipliers + gradient
    np.testing.assert_allclose(stationarity[free], 0.0, atol=1e-10)
    assert np.all(-stationarity[at_upper] >= 0.0)  # a joint kept at its upper bound pushes against it


#: Targets of the reach envelope's grid (cm; 10 x 10 x 10 over the reach sphere's box) where Newton's method
#: once stopped at a point that is no local minimum: SLSQP from it lowered the displacement 15.00 -> 5.53
#: and 4.71 -> 4.27.
NOT_MINIMA = [(59.90986853, -61.31933622, 55.54767577), (77.06542409, -44.16378067, 21.23656466)]


@pytest.mark.parametrize("target", NOT_MINIMA)
def test_prediction_ends_at_a_local_minimum_that_slsqp_cannot_lower(target):
    santos = load_model("santos21")
    target = np.array(target)
    result = predict_posture(santos, target, eps=EPS)
    assert result.distance**2 <= EPS
    polished = scipy_posture(santos, target, EPS, result.q)
    assert np.sum((santos.fk(polished) - target) ** 2) <= EPS * (1 + 1e-6)
    lowest = float(np.sum(santos.weights * (polished - santos.neutral) ** 2))
    assert result.objective <= lowest * (1 + 1e-4)


def test_kkt_step_convexifies_an_indefinite_reduced_hessian():
    """Where the KKT step has negative curvature (Z^T H Z has a negative eigenvalue and the gradient points
    along it), the step still meets J d = -r, its tangential part is the Newton step of the model whose
    reduced Hessian has the eigenvalues' magnitudes (scipy's null space), and it lowers the model."""
    from scipy.linalg import null_space

    rng = np.random.default_rng(3)
    n = 6
    jacobian, residual = rng.normal(size=(3, n)), 0.1 * rng.normal(size=3)
    basis = null_space(jacobian)
    hessian = 4.0 * np.eye(n) - 9.0 * np.outer(basis[:, 0], basis[:, 0])  # curvature -5 along basis[:, 0]
    gradient = 3.0 * basis[:, 0] + 0.1 * rng.normal(size=n)
    exact = np.linalg.solve(np.block([[hessian, jacobian.T], [jacobian, np.zeros((3, 3))]]), -np.r_[gradient, residual])
    assert exact[:n] @ hessian @ exact[:n] < 0.0  # the KKT step climbs toward the model's saddle
    kkt = _kkt_step(hessian, gradient, jacobian, residual, np.zeros(n, bool), np.zeros(n, bool))
    assert kkt.convexified
    np.testing.assert_allclose(jacobian @ kkt.step, -residual, atol=1e-10)
    values, vectors = np.linalg.eigh(basis.T @ hessian @ basis)
    assert values.min() == pytest.approx(-5.0)
    normal = -np.linalg.pinv(jacobian) @ residual
    convex = vectors @ np.diag(np.abs(values)) @ vectors.T
    tangential = -basis @ np.linalg.solve(convex, basis.T @ (gradient + hessian @ normal))
    np.testing.assert_allclose(kkt.step, normal + tangential, atol=1e-10)
    assert (gradient + hessian @ normal) @ tangential < 0.0


def test_kkt_step_fixes_a_joint_the_step_would_push_through_its_bound():
    """A free joint on its upper bound that the unconstrained step raises is fixed there; the step is then the
    KKT solution with that joint fixed (its multiplier holding it against the bound)."""
    rng = np.random.default_rng(4)
    n = 7
    root = rng.normal(size=(n, n))
    hessian, jacobian, residual = root @ root.T + n * np.eye(n), rng.normal(size=(3, n)), rng.normal(size=3)
    gradient = rng.normal(size=n)
    free_step = _kkt_step(hessian, gradient, jacobian, residual, np.zeros(n, bool), np.zeros(n, bool)).step
    joint = int(np.argmax(free_step))
    assert free_step[joint] > 0.0
    on_upper = np.zeros(n, bool)
    on_upper[joint] = True
    at_upper, at_lower = np.zeros(n, bool), np.zeros(n, bool)
    kkt = _kkt_step(hessian, gradient, jacobian, residual, at_upper, at_lower, on_upper, np.zeros(n, bool))
    assert at_upper[joint] and kkt.step[joint] == 0.0
    keep = np.arange(n) != joint
    size = n - 1
    system = np.block([[hessian[np.ix_(keep, keep)], jacobian[:, keep].T], [jacobian[:, keep], np.zeros((3, 3))]])
    expected = np.linalg.solve(system, np.concatenate([-gradient[keep], -residual]))
    np.testing.assert_allclose(kkt.step[keep], expected[:size], atol=1e-10)
    np.testing.assert_allclose(kkt.multipliers, expected[size:], atol=1e-10)
    assert -(gradient + hessian @ kkt.step + jacobian.T @ kkt.multipliers)[joint] >= 0.0
