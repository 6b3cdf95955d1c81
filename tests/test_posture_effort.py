"""The static effort in the end-posture prediction: derivatives, weight 0, the 10 kg case, config checks."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.config.settings import Settings
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.load import Load
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.run.pipeline import END_POSTURE_TIGHTENING, build_plugins, build_problem
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.testing import composed_config

pytest.importorskip("pinocchio")

SEED_TARGET = np.array([41.0, -55.0, 32.0])


@pytest.fixture(scope="module")
def model() -> KinematicModel:
    return load_model("santos21")


@pytest.fixture(scope="module", params=["santos21", "santos15"])
def loaded(request: pytest.FixtureRequest) -> StaticEffort:
    """santos21 or santos15 (prismatic girdle joints; the default subject) holding 10 kg and pushed by a force,
    the effort weighed 3."""
    arm = load_model(request.param)
    return StaticEffort(body_dynamics(arm, load=Load(mass_kg=10.0, force_n=np.array([5.0, -3.0, 8.0]))), 3.0)


def random_postures(model: KinematicModel, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return model.lower + rng.uniform(0.2, 0.8, (count, model.dof)) * (model.upper - model.lower)


def test_the_effort_gradient_equals_central_differences(loaded: StaticEffort) -> None:
    model, step = loaded.dynamics.model, 1e-6
    for q in random_postures(model, 3, 0):
        value, gradient = loaded.value_gradient(q)
        assert value == pytest.approx(loaded.value(q), rel=1e-14)
        differences = np.array(
            [(loaded.value(q + step * e) - loaded.value(q - step * e)) / (2 * step) for e in np.eye(model.dof)]
        )
        assert np.allclose(gradient, differences, rtol=1e-6, atol=1e-8 * np.abs(differences).max())


def test_the_newton_hessian_equals_differences_of_the_gradient(loaded: StaticEffort) -> None:
    model, step = loaded.dynamics.model, 1e-5
    for q in random_postures(model, 2, 1):
        value, gradient, hessian = loaded.newton_terms(q, True)
        assert value == pytest.approx(loaded.value(q), rel=1e-14)
        assert np.allclose(gradient, loaded.value_gradient(q)[1], rtol=1e-12, atol=1e-12)
        differences = np.array(
            [
                (loaded.value_gradient(q + step * e)[1] - loaded.value_gradient(q - step * e)[1]) / (2 * step)
                for e in np.eye(model.dof)
            ]
        )
        assert np.allclose(hessian, hessian.T)
        assert np.abs(hessian - differences).max() <= 1e-4 * np.abs(differences).max()
        convex = loaded.newton_terms(q, False)[2]
        assert np.linalg.eigvalsh(convex).min() >= -1e-10 * np.abs(convex).max()


def static_shoulder_torque(effort: StaticEffort, model: KinematicModel, q: np.ndarray) -> float:
    """The norm of the shoulder joints' static torques at ``q``, N m."""
    still = np.zeros((1, model.dof))
    tau = effort.dynamics.torques(q[None, :], still, still)[0]
    return float(np.linalg.norm(tau[[part == "shoulder" for part in model.parts]]))


def test_at_10_kg_the_effort_lowers_the_static_shoulder_torque(model: KinematicModel) -> None:
    effort = StaticEffort(body_dynamics(model, load=Load(mass_kg=10.0)), 3.0)
    eps = 1e-4
    plain = predict_posture(model, SEED_TARGET, eps, aim=END_POSTURE_TIGHTENING)
    held = predict_posture(model, SEED_TARGET, eps, aim=END_POSTURE_TIGHTENING, effort=effort)
    assert held.distance**2 <= eps
    assert np.all(held.q >= model.lower) and np.all(held.q <= model.upper)
    before, after = static_shoulder_torque(effort, model, plain.q), static_shoulder_torque(effort, model, held.q)
    # The load's weight alone at the seed target: 98.1 N at the hand's horizontal distance from the shoulder.
    assert 45.0 < before < 60.0
    assert after < 0.85 * before
    assert held.objective < float(np.sum(model.weights * (plain.q - model.neutral) ** 2)) + effort.value(plain.q)
    # A stationary point: on the joints off their limits the objective's gradient lies in the span of the hand
    # Jacobian's rows (the ball constraint's gradient, 2 (x - target)^T J, is one of them).
    free = (held.q > model.lower + 1e-9) & (held.q < model.upper - 1e-9)
    gradient = 2.0 * model.weights * (held.q - model.neutral) + effort.value_gradient(held.q)[1]
    jacobian = model.fk_jacobian(held.q)[1][:, free]
    multipliers = np.linalg.lstsq(jacobian.T, gradient[free], rcond=None)[0]
    assert np.abs(gradient[free] - jacobian.T @ multipliers).max() <= 1e-6 * np.abs(gradient[free]).max()


def test_weight_zero_predicts_today_s_posture_bit_for_bit(model: KinematicModel) -> None:
    config = composed_config(["+experiment=load_effect", "load.mass_kg=10", "posture_effort=0", "n_time=5"])
    plugins = build_plugins(config)
    problem, target, _ = build_problem(config, plugins)
    assert problem.context.dynamics is not None
    today = predict_posture(plugins.model, target, 1e-4, weights=plugins.model.weights, aim=END_POSTURE_TIGHTENING)
    assert np.array_equal(problem.context.q_final, today.q)
    weighed = composed_config(["+experiment=load_effect", "load.mass_kg=10", "n_time=5"])
    assert not np.array_equal(build_problem(weighed, build_plugins(weighed))[0].context.q_final, today.q)


def test_the_seed_run_builds_no_dynamics_and_keeps_its_posture(model: KinematicModel) -> None:
    config = composed_config(["n_time=5"])
    plugins = build_plugins(config)
    problem, target, _ = build_problem(config, plugins)
    assert Settings.parse(config).posture_effort is None and problem.context.dynamics is None
    today = predict_posture(plugins.model, target, 1e-4, aim=END_POSTURE_TIGHTENING)
    assert np.array_equal(problem.context.q_final, today.q)


@pytest.mark.parametrize("value", [-1.0, "heavy", True, float("nan")])
def test_a_bad_weight_names_the_field(value: object) -> None:
    with pytest.raises(UserError) as error:
        Settings.parse({"posture_effort": value})
    assert str(error.value) == (
        f"posture_effort must be a number >= 0 (the static effort's weight in the end posture) or null; got {value!r}"
    )


def test_a_weight_without_dynamics_is_refused_in_one_line() -> None:
    config = composed_config(["posture_effort=2", "n_time=5"])
    with pytest.raises(UserError) as error:
        build_problem(config, build_plugins(config))
    assert str(error.value) == (
        "posture_effort=2 needs the body's dynamics, which this run does not carry: choose a subject "
        "(subject=male_p50), a load (load.mass_kg) or a torque objective, or leave posture_effort null"
    )
