"""The arm's clearances as inequality constraints (objective.clearance.as_constraint): the rows by hand, their
derivatives by finite differences, a motion that the penalty lets into an obstacle kept clear by the constraints,
and the one-line refusals."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.clear_posture import CLEARANCE_AIM, CLEARANCE_SHARPNESS
from motionpred.framework.run.pipeline import build_plugins, build_problem, run
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.scene.clearance_constraints import REACH, clearance_rows
from motionpred.framework.testing import SmallSpline, composed_config, random_design, small_problem

#: A ball beside the small arm's way: the least displacement motion (32.55) passes 1.31 cm into it.
BALL = {"spheres": [{"center": [33.0, 40.0, 0.0], "radius": 4.0}]}


def ball_problem(clearance: dict) -> MotionProblem:
    """The small problem with :data:`BALL` as its scene and the terms displacement and ``clearance``."""
    base = small_problem()
    context = replace(base.context, clearance=ClearanceGeometry.of_model(base.model, BALL))
    terms = [REGISTRY.create("objective", {"name": "displacement"}), REGISTRY.create("objective", clearance)]
    return MotionProblem(model=base.model, maps=base.maps, context=context, objectives=terms, eps=base.eps)


def dense_clearance(problem: MotionProblem, z: np.ndarray) -> float:
    """The smallest clearance to the scene on the 10x grid of the problem's instants, cm."""
    times = np.linspace(0.0, 1.0, 10 * (problem.n_time - 1) + 1)
    context = problem.context
    maps = SmallSpline().maps(context.q_init, context.q_final, times, context.lower, context.upper)
    assert context.clearance is not None
    return context.clearance.smallest(maps.sample(z, 0))["clearance_scene_cm"]


def test_the_rows_by_hand() -> None:
    """Each aggregate is g_0 + log(1 + sum exp(rho (g_i - g_0))) / rho over every pair (all distances computed), and
    each pair of its own the same of its g alone: m - d where near the bound."""
    problem = small_problem(objectives=[{"name": "clearance", "as_constraint": True}])
    term = problem.objectives[0]
    z = random_design(problem, seed=4, scale=0.6)
    samples = problem.samples(z)
    geometry = samples.context.clearance
    margins = term._margins(samples)
    single = margins < term.margin
    assert single.any() and (~single).any()
    rho = 7.0
    rows = clearance_rows(geometry, samples.q[0, 1:-1], margins, rho, single)
    distance = geometry.contacts(samples.q[0, 1:-1]).distance  # (T', S, K), every pair
    intrusion = margins[None] - distance
    floor = -REACH / rho
    spread = np.where(single[None], -np.inf, rho * (intrusion - floor))
    expected = floor + np.log1p(np.exp(spread).sum(axis=1)) / rho  # (T', K)
    solids = margins.shape[1]
    np.testing.assert_allclose(rows.values[:, :solids], expected, atol=1e-12)
    sphere, solid = np.nonzero(single)
    own = intrusion[:, sphere, solid]
    np.testing.assert_allclose(rows.values[:, solids:], floor + np.log1p(np.exp(rho * (own - floor))) / rho, atol=1e-12)
    near = own > floor / 2  # m - d itself where near the bound
    np.testing.assert_allclose(rows.values[:, solids:][near], own[near], atol=1e-5)


@pytest.mark.parametrize("body", [True, False])
def test_the_jacobian_in_z_matches_finite_differences(body: bool) -> None:
    problem = small_problem(objectives=["displacement", {"name": "clearance", "as_constraint": True, "body": body}])
    z = random_design(problem, seed=4, scale=0.6)
    values, jacobian = problem.term_constraints(z)
    geometry = problem.context.clearance
    solids = geometry.n_obstacles + (len(geometry.body.body) if body else 0)
    assert values.size >= (problem.n_time - 2) * solids and np.count_nonzero(jacobian.any(axis=1)) > 20
    numeric = np.empty_like(jacobian)
    for index in range(problem.n_design):
        shift = np.zeros(problem.n_design)
        shift[index] = 1e-6
        numeric[:, index] = (problem.term_constraints(z + shift)[0] - problem.term_constraints(z - shift)[0]) / 2e-6
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6 * np.abs(jacobian).max())


def test_the_curvature_is_the_aggregates_own() -> None:
    """d^2 KS / dq^2 by differences of its gradient = the curvature given + sum_i w_i d^2 g_i / dq^2 (the pairs'
    own second derivatives, also by differences)."""
    problem = small_problem(objectives=[{"name": "clearance", "as_constraint": True}])
    term = problem.objectives[0]
    samples = problem.samples(random_design(problem, seed=4, scale=0.6))
    geometry, margins = samples.context.clearance, term._margins(samples)
    single = np.zeros_like(margins, dtype=bool)
    rho, solid = 2.0, 0  # the ball: several spheres within reach of it
    q = samples.q[0, 1:-1]
    rows = clearance_rows(geometry, q, margins, rho, single, curvature=True)
    instant = int(np.argmax(rows.values[:, solid]))
    at = q[instant]
    dof, step = at.size, 1e-5

    def pair_gradients(posture: np.ndarray) -> np.ndarray:  # d g_i / dq of every sphere, (S, n)
        everything = np.full(margins.shape, np.inf)
        found = geometry.contacts(posture[None], everything)
        picked = found.solid == solid
        return -found.gradient[picked]

    weight = np.exp(
        rho * (margins[:, solid] - geometry.contacts(at[None]).distance[0, :, solid] - rows.values[instant, solid])
    )
    assert weight.sum() > 0.5  # the pairs, not the floor, carry the row
    total, pairs = np.zeros((dof, dof)), np.zeros((dof, dof))
    for joint in range(dof):
        shift = np.zeros(dof)
        shift[joint] = step
        up = clearance_rows(geometry, (at + shift)[None], margins, rho, single).gradient[0, solid]
        down = clearance_rows(geometry, (at - shift)[None], margins, rho, single).gradient[0, solid]
        total[:, joint] = (up - down) / (2 * step)
        pairs[:, joint] = weight @ ((pair_gradients(at + shift) - pair_gradients(at - shift)) / (2 * step))
    given = rows.curvature[instant, solid]
    assert np.all(np.linalg.eigvalsh(given) >= -1e-9)
    np.testing.assert_allclose(given + pairs, total, atol=1e-5 * np.abs(total).max())


@pytest.mark.parametrize("solver", ["scipy_slsqp", "nlopt_slsqp", "ipopt"])
def test_the_constraints_keep_clear_what_the_penalty_lets_in(solver: str) -> None:
    """At weight 0.01 the penalty lets the arm 0.83 cm into the ball (SLSQP); as constraints every instant keeps the
    1 cm margin, and the 10x grid stays clear."""
    method = REGISTRY.create("solver", {"name": solver})
    constrained = ball_problem({"name": "clearance", "as_constraint": True, "body": False})
    kept = method.solve(constrained)
    assert kept.success and np.max(constrained.term_constraints(kept.z)[0]) <= 1e-6
    geometry = constrained.context.clearance
    assert geometry.smallest(kept.q)["clearance_scene_cm"] >= 1.0 - 1e-5
    assert dense_clearance(constrained, kept.z) >= 0.0
    if solver != "ipopt":  # IPOPT reaches another local minimum, away from the ball, with and without it
        penalty = ball_problem({"name": "clearance", "weight": 0.01, "body": False})
        let_in = method.solve(penalty)
        assert let_in.success and geometry.smallest(let_in.q)["clearance_scene_cm"] == pytest.approx(-0.834, abs=0.01)
        assert kept.objective == pytest.approx(33.2934, abs=1e-3)


@pytest.mark.parametrize("solver", ["levenberg_marquardt", "interior_point", "gauss_newton_sqp"])
def test_a_solver_that_imposes_no_term_constraints_is_refused(solver: str) -> None:
    config = composed_config(["scene=table", "objective=[displacement,clearance]", f"solver={solver}"])
    config["objective"]["clearance"]["as_constraint"] = True
    message = (
        "objective.clearance.as_constraint=true needs a solver that imposes it: ipopt, nlopt_slsqp, scipy_slsqp; "
        f"solver={solver} takes it only as a penalty (as_constraint=false)"
    )
    with pytest.raises(UserError, match=re.escape(message)):
        build_plugins(config)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("as_constraint", "yes", "objective.clearance.as_constraint must be true or false; got 'yes'"),
        ("sharpness", 0.0, "objective.clearance.sharpness"),
    ],
)
def test_a_bad_constraint_setting_is_one_line(field: str, value, message: str) -> None:
    with pytest.raises(UserError, match=re.escape(message)) as caught:
        REGISTRY.create("objective", {"name": "clearance", field: value})
    assert "\n" not in str(caught.value)


@pytest.mark.slow
def test_over_the_table_the_constraints_keep_clear_what_a_light_penalty_lets_in() -> None:
    """From rest to (60, -40, 0) over scene=table: the penalty at weight 0.3 takes the hand 1.08 cm into the table;
    scipy_slsqp with the clearances as constraints stays clear on the 10x grid (its nearest, 0.001 cm, the forearm
    lying on the table at the start) and reaches the target within eps (the end posture of least displacement)."""
    base = ["+experiment=predictive", "posture_straightness=0", "scene=table", "target=[60,-40,0]", "plots=false"]
    light = run(composed_config([*base, "objective.clearance.weight=0.3"]))
    light_metrics = compute_metrics(light, dense_trajectory(light))
    assert light_metrics["clearance_scene_cm"] == pytest.approx(-1.084, abs=0.01)
    assert light_metrics["collision_free"] is False
    kept = run(composed_config([*base, "solver=scipy_slsqp", "objective.clearance.as_constraint=true"]))
    metrics = compute_metrics(kept, dense_trajectory(kept))
    assert kept.result.success and metrics["eps_met_dense_10x"] and metrics["collision_free"]
    assert metrics["clearance_scene_cm"] == pytest.approx(0.0013, abs=1e-4)
    assert metrics["clearance_scene_at"] == "forearm - boxes[0]" and metrics["clearance_body_cm"] > 2.0


def test_as_constraints_the_end_posture_is_moved_clear_whatever_the_weight() -> None:
    """Above scene=shelf at (45, -30, 40) the predicted end posture takes the hand 3.7 cm through the board; imposed as
    constraints with weight 0 (a weight that plays no part then), the end posture is still moved clear: 0.103 cm, at
    least the aim (0.1 cm) and above it by less than the aggregate's bound log(1 + A) / rho for the A spheres of the
    arm (rho = 50 / cm)."""
    overrides = ["+experiment=predictive", "scene=shelf", "target=[45,-30,40]", "solver=scipy_slsqp"]
    config = composed_config([*overrides, "objective.clearance.as_constraint=true", "objective.clearance.weight=0"])
    plugins = build_plugins(config)
    problem, _, _ = build_problem(config, plugins)
    geometry = problem.context.clearance
    clearance = geometry.smallest(problem.context.q_final[None])["clearance_scene_cm"]
    assert CLEARANCE_AIM - 1e-6 <= clearance <= CLEARANCE_AIM + np.log(1 + len(geometry.segment)) / CLEARANCE_SHARPNESS
    assert clearance == pytest.approx(0.1026, abs=1e-3)
