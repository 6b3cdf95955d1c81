"""The scene: the body's collision shapes, the arm's clearances and their joint gradients, the clearance term,
scene=table on a predictive reach, and one-line errors for a bad scene entry."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from motionpred.framework.config.loading import CONF_DIR, load_model
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.clear_posture import CLEARANCE_AIM, cleared_posture
from motionpred.framework.run.pipeline import build_plugins, run
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.scene import obstacles as scene
from motionpred.framework.scene.clearance import ClearanceGeometry, _midpoint_bound
from motionpred.framework.scene.collision_body import collision_body
from motionpred.framework.scene.segment_bounds import segment_segment_distance
from motionpred.framework.testing import composed_config, random_design, small_model, small_problem

TABLE = yaml.safe_load((CONF_DIR / "scene" / "table.yaml").read_text())
EVERY_KIND = {
    "spheres": [{"center": [10.0, -26.0, 10.0], "radius": 3.0}],
    "capsules": [{"a": [30.0, -30.0, -10.0], "b": [30.0, -30.0, 40.0], "radius": 3.0}],
    "boxes": [
        {"center": [40.0, -20.0, 10.0], "size": [10.0, 20.0, 4.0], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
    ],
    "half_spaces": [{"normal": [0.0, 0.0, 1.0], "offset": -3.5}],
}


@pytest.fixture(scope="module")
def santos21():
    return load_model("santos21")


@pytest.mark.parametrize("label", ["santos15", "santos21"])
def test_the_points_jacobians_are_the_models(label: str) -> None:
    model = load_model(label)
    body = collision_body(model)
    q = np.random.default_rng(0).uniform(model.lower, model.upper, (4, model.dof))
    hand, jacobian = model.fk_jacobian(q)
    position, jac = body.points(q, [body.arm[2].end, body.arm[0].start])
    np.testing.assert_allclose(position[:, 0], hand, atol=1e-9)
    np.testing.assert_allclose(jac[:, 0], jacobian, atol=1e-9)
    np.testing.assert_allclose(position[:, 1], model.joint_positions(q)[:, 14 if label == "santos21" else 8], atol=1e-9)
    points = [point for capsule in (*body.arm, *body.body) for point in (capsule.start, capsule.end)]
    _, jac = body.points(q, points)
    for joint in range(model.dof):
        shift = np.zeros(model.dof)
        shift[joint] = 1e-6
        numeric = (body.points(q + shift, points)[0] - body.points(q - shift, points)[0]) / 2e-6
        np.testing.assert_allclose(jac[..., joint], numeric, atol=1e-6)


def test_santos21_capsules(santos21) -> None:
    body = collision_body(santos21)
    # radii 0.055, 0.045 and 0.035 of the 77.2 cm arm; the spine between its 5 distinct frame origins
    assert [(c.name, round(c.radius, 3)) for c in body.arm] == [
        ("upper arm", 4.246),
        ("forearm", 3.474),
        ("hand", 2.702),
    ]
    assert [c.name for c in body.body] == [
        *(f"spine {k}" for k in range(1, 5)),
        "chest",
        "pelvis",
        "right thigh",
        "left thigh",
    ]
    zero = np.zeros((1, santos21.dof))
    ends, _ = body.points(zero, [body.body[6].start, body.body[6].end])
    # the right thigh hangs 0.55 L = 42.46 cm from the hip at y = -0.08 L = -6.18 cm, z = -0.036 L
    np.testing.assert_allclose(ends[0], [[0.0, -6.176, -2.7792], [0.0, -6.176, -45.2392]], atol=1e-9)


def test_the_sphere_chain_covers_the_capsule_by_at_most_its_bound(santos21) -> None:
    """Over a plane below the forearm each sphere's clearance is its centre's height minus sqrt(r^2 + (h/2)^2)."""
    geometry = ClearanceGeometry.of_model(santos21, {"half_spaces": [{"normal": [0, 0, 1], "offset": -10.0}]})
    rest = np.array(santos21.postures["rest"])[None]
    forearm = geometry.segment == 1
    body = geometry.body
    ends, _ = body.points(rest, [body.arm[1].start, body.arm[1].end])
    elbow, wrist = ends[0]
    count = np.count_nonzero(forearm) - 1
    radius = 0.045 * 77.2
    spacing = np.linalg.norm(wrist - elbow) / count
    assert count == int(np.ceil(np.linalg.norm(wrist - elbow) / (0.25 * radius))) == 30
    heights = elbow[2] + geometry.fraction[forearm] * (wrist[2] - elbow[2])
    clearance = geometry.contacts(rest).distance[0, forearm, 0]
    np.testing.assert_allclose(clearance, heights + 10.0 - np.hypot(radius, spacing / 2), atol=1e-9)
    # the capsule's own clearance there is heights + 10 - r: the chain's is at most 0.78 % of r smaller
    assert np.all((heights + 10.0 - radius) - clearance <= 0.0078 * radius)


@pytest.mark.parametrize("label", ["santos15", "santos21"])
def test_the_smallest_clearances_are_those_of_every_pair(label: str) -> None:
    model = load_model(label)
    geometry = ClearanceGeometry(collision_body(model), scene.checked_obstacles(EVERY_KIND))
    for seed in range(4):
        q = np.random.default_rng(seed).uniform(model.lower, model.upper, (60, model.dof))
        every = geometry.contacts(q).distance  # (T, S, K), every pair
        found = geometry.smallest(q)
        obstacles = geometry.n_obstacles
        # the capsules' ends from one pass of the chain (frame_points) against its 4x4 poses: equal to rounding
        assert found["clearance_scene_cm"] == pytest.approx(every[:, :, :obstacles].min(), rel=0, abs=1e-12)
        assert found["clearance_body_cm"] == pytest.approx(every[:, :, obstacles:].min(), rel=0, abs=1e-12)
        _, sphere, solid = np.unravel_index(np.argmin(every[:, :, obstacles:]), every[:, :, obstacles:].shape)
        arm = geometry.body.arm[geometry.segment[sphere]].name
        assert found["clearance_body_at"] == f"{arm} - {geometry.body.body[solid].name}"


def test_the_midpoint_bound_is_below_the_segments_distance_and_exact_for_points() -> None:
    rng = np.random.default_rng(11)
    first, second = rng.uniform(-30.0, 30.0, (50, 3, 2, 3)), rng.uniform(-30.0, 30.0, (50, 4, 2, 3))
    exact = segment_segment_distance(
        first[:, :, None, 0], first[:, :, None, 1], second[:, None, :, 0], second[:, None, :, 1]
    )
    assert np.all(_midpoint_bound(first, second) <= exact + 1e-12)
    points = np.repeat(first[:, :, :1], 2, axis=2), np.repeat(second[:, :, :1], 2, axis=2)  # segments of length 0
    distance = np.linalg.norm(points[0][:, :, None, 0] - points[1][:, None, :, 0], axis=-1)
    np.testing.assert_allclose(_midpoint_bound(*points), distance, rtol=0, atol=1e-12)


@pytest.mark.parametrize("label", ["santos15", "santos21"])
def test_the_natural_starts_are_clear(label: str) -> None:
    model = load_model(label)
    geometry = ClearanceGeometry.of_model(model, TABLE)
    rest = geometry.smallest(np.array(model.postures["rest"])[None])
    hanging = geometry.smallest(np.array(model.postures["hanging"])[None])
    assert 0.0 <= rest["clearance_scene_cm"] <= 0.5 and rest["clearance_scene_at"] == "forearm - boxes[0]"
    assert rest["clearance_body_cm"] > 1.0 and hanging["clearance_body_cm"] > 0.5


def test_clearance_gradients_match_finite_differences(santos21) -> None:
    geometry = ClearanceGeometry.of_model(santos21, EVERY_KIND)
    rng = np.random.default_rng(2)
    q = np.array(santos21.postures["rest"]) + rng.normal(0.0, 0.3, (6, santos21.dof))
    contacts = geometry.contacts(q, margin=8.0)
    kinds = set(contacts.solid.tolist())
    assert set(range(4)) <= kinds and any(k >= 4 for k in kinds)  # every obstacle kind and the body
    for joint in range(santos21.dof):
        shift = np.zeros(santos21.dof)
        shift[joint] = 1e-6
        numeric = (geometry.contacts(q + shift).distance - geometry.contacts(q - shift).distance) / 2e-6
        picked = numeric[contacts.instant, contacts.sphere, contacts.solid]
        np.testing.assert_allclose(contacts.gradient[:, joint], picked, atol=2e-5)


def test_the_term_by_hand() -> None:
    """One sphere of the small arm's chain 0.4 cm into a 1 cm margin of a half-space: (1 - 0.6)^2 at that instant."""
    problem = small_problem()
    term = REGISTRY.create("objective", {"name": "clearance", "margin": 1.0, "body": False})
    samples = problem.samples(problem.maps.z0)
    geometry = samples.context.clearance
    contacts = geometry.contacts(samples.q[0], 1.0, body=False)
    margins = np.clip(geometry.contacts(samples.q[0][[0, -1]]).distance.min(axis=0), 0.0, 1.0)
    intrusion = (
        margins[contacts.sphere, contacts.solid] - contacts.distance[contacts.instant, contacts.sphere, contacts.solid]
    )
    assert contacts.instant.size > 0
    assert term.evaluate(samples)[0] == pytest.approx(float(np.sum(np.maximum(intrusion, 0.0) ** 2)))
    assert np.all(contacts.solid < geometry.n_obstacles)


def test_the_terms_curvature_is_gauss_newton() -> None:
    """The pulled-back curvature is 2 J^T J of the residuals m - d of the intruding pairs (J by differences)."""
    problem = small_problem(objectives=[{"name": "clearance"}])
    term = problem.objectives[0]
    z = random_design(problem, seed=4, scale=0.6)
    samples = problem.samples(z)
    geometry = samples.context.clearance
    margins = term._margins(samples)
    active = geometry.contacts(samples.q[0], margins)
    picked = (active.instant, active.sphere, active.solid)
    assert active.instant.size > 0

    def residuals(x: np.ndarray) -> np.ndarray:
        distance = geometry.contacts(problem.maps.sample_all(x)[0]).distance
        return margins[active.sphere, active.solid] - distance[picked]

    columns = []
    for index in range(problem.n_design):
        shift = np.zeros(problem.n_design)
        shift[index] = 1e-6
        columns.append((residuals(z + shift) - residuals(z - shift)) / 2e-6)
    jac = np.array(columns).T
    hessian = problem.objective_hessian(z) / term.weight
    np.testing.assert_allclose(hessian, 2.0 * jac.T @ jac, rtol=1e-5, atol=1e-5 * np.abs(hessian).max())


def test_a_scene_turns_the_term_on() -> None:
    names = lambda overrides: [term.plugin_name for term in build_plugins(composed_config(overrides)).objectives]  # noqa: E731
    assert names([]) == ["displacement"]
    assert names(["scene=table"]) == ["displacement", "clearance"]
    assert (
        names(["+experiment=predictive"]) == names(["+experiment=predictive", "scene=shelf"]) == ["jerk", "clearance"]
    )
    assert composed_config(["scene=table"])["obstacles"] == {
        "boxes": [{"center": [50.0, -20.0, -5.0], "size": [80.0, 120.0, 3.0]}]
    }


def test_a_collided_end_posture_is_moved_clear(santos21) -> None:
    """Reaching across the chest to (55, -10, 20): the predicted posture (the model's weights) puts the upper arm 1.2 cm into the chest."""
    geometry = ClearanceGeometry.of_model(santos21, None)
    target = np.array([55.0, -10.0, 20.0])
    predicted = predict_posture(santos21, target, 1e-6).q
    assert geometry.smallest(predicted[None])["clearance_body_cm"] < -0.5
    moved = cleared_posture(santos21, geometry, predicted, target, 1e-6, santos21.weights, santos21.neutral)
    assert geometry.smallest(moved[None])["clearance_body_cm"] >= CLEARANCE_AIM - 1e-5
    assert np.sum((santos21.fk(moved) - target) ** 2) <= 1e-6
    assert cleared_posture(santos21, geometry, moved, target, 1e-6, santos21.weights, santos21.neutral) is moved


def test_predictive_reach_over_the_table() -> None:
    """From rest to (60, -40, 0) on the table, the end posture of least displacement (``posture_straightness=0``):
    without the table the hand dips 1.47 cm into it, with it none."""
    results = {}
    for overrides in ([], ["scene=table"]):
        base = ["+experiment=predictive", "posture_straightness=0", "target=[60,-40,0]", "plots=false"]
        config = composed_config([*base, *overrides])
        solved = run(config)
        dense = dense_trajectory(solved)
        results[bool(overrides)] = (solved, dense, compute_metrics(solved, dense))
    table = ClearanceGeometry.of_model(results[False][0].problem.model, TABLE)
    ignored = table.smallest(results[False][1].q[0])
    assert (
        ignored["clearance_scene_cm"] == pytest.approx(-1.467, abs=0.01)
        and ignored["clearance_scene_at"] == "hand - boxes[0]"
    )
    assert np.isnan(results[False][2]["clearance_scene_cm"]) and results[False][2]["collision_free"]
    solved, dense, metrics = results[True]
    assert solved.result.success and metrics["eps_met_dense_10x"]
    assert metrics["collision_free"] and metrics["clearance_scene_cm"] >= -0.01
    assert metrics["clearance_body_cm"] > 0.0
    # the start lies on the table: its clearance there is the smallest
    assert metrics["clearance_scene_cm"] == pytest.approx(table.smallest(dense.q[0][:1])["clearance_scene_cm"])


@pytest.mark.parametrize(
    "obstacles, message",
    [
        (
            {"spheres": [{"center": [0, 0, 0], "radius": -1}]},
            "obstacles.spheres[0].radius must be a number > 0 (cm); got -1.0",
        ),
        (
            {"boxes": [{"center": [0, 0, 0], "size": [1, 0, 1]}]},
            "obstacles.boxes[0].size must be 3 numbers > 0 (cm); got [1.0, 0.0, 1.0]",
        ),
        (
            {"half_spaces": [{"normal": [0, 0, 0], "offset": 1}]},
            "obstacles.half_spaces[0].normal must not be zero; got [0.0, 0.0, 0.0]",
        ),
        (
            {"boxes": [{"center": [0, 0, 0], "size": [1, 1, 1], "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}]},
            "obstacles.boxes[0].rotation must have orthonormal columns (the box's axes)",
        ),
        ({"capsules": [{"a": [0, 0, 0], "b": [1, 1]}]}, "obstacles.capsules[0].b must be 3 finite numbers; got [1, 1]"),
    ],
)
def test_a_bad_scene_entry_is_one_line(obstacles, message: str) -> None:
    with pytest.raises(UserError, match=re.escape(message)) as caught:
        scene.checked_obstacles(obstacles)
    assert "\n" not in str(caught.value)


def test_a_model_without_an_arm_gives_no_scene() -> None:
    with pytest.raises(
        UserError, match=re.escape("scene: collision avoidance needs a DH model with shoulder, elbow and wrist joints")
    ):
        collision_body(small_model(parts=("torso", "torso", "shoulder")))


@pytest.mark.slow
def test_motionpred_with_a_table(tmp_path, capsys) -> None:
    """The command line: result.json and summary line carry the clearances; the plots draw the table."""
    import json

    from app_runner import run_app

    status, out, _ = run_app(["+experiment=predictive", "scene=table", "target=[60,-40,0]"], tmp_path, capsys)
    assert status == 0
    metrics = json.loads((tmp_path / "result.json").read_text())["metrics"]
    assert metrics["collision_free"] is True and metrics["clearance_scene_cm"] >= -0.01
    assert metrics["clearance_scene_at"] == "forearm - boxes[0]"
    assert "  clearance on the 10x grid: scene 0.001 cm (forearm - boxes[0]), body 2.438 cm" in out
    assert (tmp_path / "motion.gif").exists()


@pytest.mark.parametrize(
    "override, line",
    [
        ("scene=round_table", "motionpred: error: scene: unknown option 'round_table'; known: shelf, table"),
        (
            "+obstacles={spheres:[{center:[0,0,0],radius:-1}]}",
            "motionpred: error: obstacles.spheres[0].radius must be a number > 0 (cm); got -1.0",
        ),
    ],
)
def test_a_bad_scene_on_the_command_line_is_one_line(override: str, line: str, tmp_path, capsys) -> None:
    from app_runner import run_app

    status, _, err = run_app(["+experiment=predictive", override], tmp_path, capsys)
    assert status == 2
    assert err.strip().splitlines()[-1] == line


def test_a_weight_of_zero_draws_the_table_without_avoiding_it() -> None:
    """The same reach as without the table (the end posture of least displacement), its clearance to the table
    measured: -1.47 cm, a collision."""
    overrides = ["+experiment=predictive", "posture_straightness=0", "target=[60,-40,0]", "plots=false", "scene=table"]
    solved = run(composed_config([*overrides, "objective.clearance.weight=0"]))
    metrics = compute_metrics(solved, dense_trajectory(solved))
    assert metrics["clearance_scene_cm"] == pytest.approx(-1.467, abs=0.01)
    assert metrics["clearance_scene_at"] == "hand - boxes[0]" and metrics["collision_free"] is False
