"""The free path: constraints at the constrained instants only (the ends), the objectives choose the way."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.measures import path_distance
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.files import write_run
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import (
    check_constraint_jacobian,
    composed_config,
    random_design,
    small_problem,
)

FREE_REST = [
    "path=free",
    "initial_posture=rest",
    "solver=levenberg_marquardt",
    "objective=[jerk]",
    "objective.jerk.part_weights={torso:200,clavicle:5}",
    "posture_weights={torso:200,clavicle:5}",
    "trajectory.n_coeffs=12",
    "n_time=21",
    "plots=false",
]


def masked_problem(mask: np.ndarray):
    problem = small_problem()
    problem.context = dataclasses.replace(problem.context, constrained=mask)
    return problem


def test_the_free_path_constrains_its_ends_and_its_points_are_the_minimum_jerk_line() -> None:
    path = REGISTRY.create("path", {"name": "free"})
    times = np.linspace(0.0, 1.0, 5)
    np.testing.assert_array_equal(path.constrained(times), [True, False, False, False, True])
    start, target = np.array([30.0, -22.0, 0.0]), np.array([41.0, -55.0, 32.0])
    s = 10 * times**3 - 15 * times**4 + 6 * times**5
    np.testing.assert_allclose(path.points(start, target, times), start + s[:, None] * (target - start))
    assert REGISTRY.create("path", {"name": "linear"}).constrained(times).all()


def test_constraints_and_their_jacobian_at_the_constrained_instants_only() -> None:
    mask = np.zeros(11, dtype=bool)
    mask[[0, 5, 10]] = True  # the ends and a via instant: the middle row has a non-zero Jacobian
    problem = masked_problem(mask)
    z = random_design(problem, seed=3, scale=0.5)
    check_constraint_jacobian(problem, z)
    values, jac = problem.distance_constraints(z)
    full = small_problem()
    full_values, full_jac = full.distance_constraints(z)
    np.testing.assert_allclose(values, full_values[[0, 5, 10]], rtol=1e-12)
    np.testing.assert_allclose(jac, full_jac[[0, 5, 10]], rtol=1e-12, atol=1e-12)
    assert np.abs(jac[1]).max() > 0
    assert problem.max_distance(z) == pytest.approx(np.sqrt(max(full_values[[0, 5, 10]]) + problem.eps))


def test_the_path_distance_term_counts_the_constrained_instants_only() -> None:
    mask = np.zeros(11, dtype=bool)
    mask[[0, 10]] = True
    problem = masked_problem(mask)
    samples = problem.samples(random_design(problem, seed=4, scale=0.5))
    value, grad = path_distance(samples)
    gap = samples.hand - samples.context.path
    assert value == pytest.approx(float(np.sum(gap[[0, 10]] ** 2)), rel=1e-12)
    np.testing.assert_array_equal(grad.hand[1:10], 0.0)


def test_a_free_reach_from_rest_ends_at_rest_on_the_target_off_the_line(tmp_path) -> None:
    config = composed_config(FREE_REST)
    solved = run(config)
    problem, z = solved.problem, solved.result.z
    samples = problem.samples(z)
    assert solved.result.success
    assert np.sum((samples.hand[-1] - solved.target) ** 2) <= problem.eps
    np.testing.assert_allclose(samples.q[1][[0, -1]], 0.0, atol=1e-12)  # the joints, so the hand, at rest
    off_line = np.linalg.norm(samples.hand - problem.context.path, axis=1)
    assert off_line.max() > 1.0  # the hand leaves the straight line: no constraint holds it there
    metrics = compute_metrics(solved, dense_trajectory(solved))
    assert metrics["max_distance_cm"] <= np.sqrt(problem.eps) * 1.01 and metrics["eps_met_dense_10x"]
    write_run(tmp_path, solved, metrics, config)
    assert json.loads((tmp_path / "problem.json").read_text())["constrained_instants"] == [0, 20]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["solver=interior_point"], r"solver interior_point holds the hand to the path at every instant"),
        (["trajectory.zero_end_velocity=false"], r"a free path needs a trajectory that holds the joints still"),
    ],
)
def test_what_a_free_path_cannot_use_is_a_user_error(overrides: list[str], message: str) -> None:
    with pytest.raises(UserError, match=message):
        run(composed_config([*FREE_REST, *overrides]))


def test_a_via_point_is_constrained_at_its_instant_and_the_reference_passes_through_it() -> None:
    path = REGISTRY.create("path", {"name": "free", "via": [{"t": 0.5, "point": [30.0, -45.0, 30.0]}]})
    times = np.linspace(0.0, 1.0, 5)
    np.testing.assert_array_equal(path.constrained(times), [True, False, True, False, True])
    start, target = np.array([30.0, -22.0, 0.0]), np.array([41.0, -55.0, 32.0])
    points = path.points(start, target, times)
    np.testing.assert_allclose(points[[0, 2, 4]], [start, [30.0, -45.0, 30.0], target])
    # at t = 1/4, s = 10/64 - 15/256 + 6/1024 = 0.103515625 of the way; the via point sits at s = 1/2
    np.testing.assert_allclose(points[1], start + 0.103515625 / 0.5 * (np.array([30.0, -45.0, 30.0]) - start))


def test_a_reach_through_a_via_point_passes_it_within_eps() -> None:
    via = "path.via=[{t: 0.5, point: [30, -45, 30]}]"
    solved = run(composed_config(["+experiment=predictive", "plots=false", via, "solver=scipy_slsqp"]))
    samples = solved.problem.samples(solved.result.z)
    assert solved.result.success
    assert np.sum((samples.hand[21] - [30.0, -45.0, 30.0]) ** 2) <= solved.problem.eps * 1.01
    assert np.sum((samples.hand[-1] - solved.target) ** 2) <= solved.problem.eps * 1.01


@pytest.mark.parametrize(
    ("via", "message"),
    [
        ({"t": 0.5, "point": [1, 2, 3]}, r"path\.via must be a list"),
        ([{"t": 0.5}], r"path\.via\[0\] must be a mapping with fields t and point"),
        ([{"t": 1.0, "point": [1, 2, 3]}], r"path\.via\[0\]\.t must lie in \(0, 1\)"),
        (
            [{"t": 0.6, "point": [1, 2, 3]}, {"t": 0.4, "point": [1, 2, 3]}],
            r"path\.via\[1\]\.t must lie in \(0, 1\), after",
        ),
        ([{"t": 0.5, "point": [1, 2]}], r"path\.via\[0\]\.point must be 3 finite numbers"),
    ],
)
def test_bad_via_points_are_user_errors(via, message: str) -> None:
    with pytest.raises(UserError, match=message):
        REGISTRY.create("path", {"name": "free", "via": via})


def test_a_via_time_off_the_instants_is_a_user_error() -> None:
    path = REGISTRY.create("path", {"name": "free", "via": [{"t": 0.3, "point": [1, 2, 3]}]})
    with pytest.raises(UserError, match=r"path\.via\[0\]\.t = 0\.3 is not one of the 5 instants \(k / 4\)"):
        path.constrained(np.linspace(0.0, 1.0, 5))
