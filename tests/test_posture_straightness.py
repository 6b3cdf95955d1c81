"""The end posture for a straight joint-space line: the term's value, derivatives, a known optimum, the config."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.config.settings import Settings
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre
from motionpred.framework.kinematics.dh import DHTable, NumpyKinematics
from motionpred.framework.kinematics.hand_orientation import HandOrientation, hand_axis
from motionpred.framework.model import KinematicModel
from motionpred.framework.numerics.posture_newton import newton_posture
from motionpred.framework.results.realism import path_straightness
from motionpred.framework.run.line_straightness import LINE_FRACTIONS, LineStraightness
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.run.posture import (
    FREE_TRUNK_REACH_RATIO,
    LINE_CONTINUATION,
    LINE_HELD_PARTS,
    LINE_LIMIT_MARGIN,
    LINE_STAGE_TOLERANCE,
    TRUNK_ANCHOR_POWER,
    TRUNK_ANCHOR_SCALE,
    _Anchored,
    _line_bounded,
    _Summed,
    predict_posture,
    straightened_posture,
    trunk_anchor_weight,
)
from motionpred.framework.testing import composed_config, small_model

#: Link length of the equal-link planar arm, cm.
LINK = 20.0


def equal_link_arm(weights: tuple[float, float, float]) -> KinematicModel:
    """The small planar arm with three links of :data:`LINK` cm, neutral (-20, 30, 10) deg, the given weights."""
    arm = small_model(seed=None)
    arm.weights = np.asarray(weights, dtype=float)
    arm.neutral = np.radians([-20.0, 30.0, 10.0])  # bent: the straight arm is singular for targets along it
    arm.table = DHTable(
        theta=np.zeros(3),
        d=np.zeros(3),
        a=np.full(3, LINK),
        alpha=np.zeros(3),
        prismatic=np.zeros(3, dtype=bool),
        tool=np.zeros(3),
        base=np.eye(4),
    )
    arm.kinematics = NumpyKinematics(arm.table)
    return arm


@pytest.fixture(scope="module")
def santos21() -> KinematicModel:
    return load_model("santos21")


def random_terms(model: KinematicModel, seed: int, progress: float = 0.0) -> list[tuple[LineStraightness, np.ndarray]]:
    """Three (term, end posture) pairs: random initial and end postures inside the limits, a target 40 cm off, the
    lag along the line weighed by ``progress``."""
    rng = np.random.default_rng(seed)
    span = model.upper - model.lower
    pairs = []
    for _ in range(3):
        q_init, q_end = (model.lower + rng.uniform(0.2, 0.8, (2, model.dof)) * span)[[0, 1]]
        target = model.fk(q_init) + rng.normal(0.0, 1.0, 3) * 40.0 / np.sqrt(3.0)
        pairs.append((LineStraightness(model, q_init, target, 7.0, progress), q_end))
    return pairs


def test_the_value_is_the_sagitta_of_an_arc_over_its_chord():
    """Turning only the last link by phi moves the hand on a circle of radius LINK about the second joint: the
    perpendicular distance of the point at s phi from the chord is LINK (cos(s phi - phi/2) - cos(phi/2))."""
    arm, phi, weight = equal_link_arm((1.0, 1.0, 1.0)), np.radians(80.0), 3.0
    q_end = np.array([0.0, 0.0, phi])
    term = LineStraightness(arm, np.zeros(3), arm.fk(q_end), weight)
    sagitta = LINK * (np.cos(LINE_FRACTIONS * phi - phi / 2) - np.cos(phi / 2))
    chord = 2.0 * LINK * np.sin(phi / 2)
    expected = weight * np.sum(sagitta**2) / (LINE_FRACTIONS.size * chord**2)
    assert term.value(q_end) == pytest.approx(expected, rel=1e-12)
    assert term.value_gradient(q_end)[0] == pytest.approx(expected, rel=1e-12)
    assert term.newton_terms(q_end, True)[0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("progress", [0.25, 1.0])
def test_the_lag_along_the_chord_of_an_arc_adds_its_share(progress: float):
    """The last link turned by phi: the hand at s phi is (2 LINK + LINK cos(s phi), LINK sin(s phi)); the point of
    the straight path at s is p0 + s (g - p0). The term adds ``progress`` times the squared lag along the chord to
    the squared distance across it."""
    arm, phi, weight = equal_link_arm((1.0, 1.0, 1.0)), np.radians(80.0), 3.0
    q_end = np.array([0.0, 0.0, phi])
    start = np.array([3.0 * LINK, 0.0])
    goal = np.array([2.0 * LINK + LINK * np.cos(phi), LINK * np.sin(phi)])
    chord = goal - start
    axis = chord / np.linalg.norm(chord)
    hands = np.stack([2.0 * LINK + LINK * np.cos(LINE_FRACTIONS * phi), LINK * np.sin(LINE_FRACTIONS * phi)], axis=1)
    lag = (hands - start) @ axis - LINE_FRACTIONS * np.linalg.norm(chord)
    across = (hands - start) @ np.array([-axis[1], axis[0]])
    expected = weight * np.sum(across**2 + progress * lag**2) / (LINE_FRACTIONS.size * (chord @ chord))
    term = LineStraightness(arm, np.zeros(3), arm.fk(q_end), weight, progress)
    assert term.value(q_end) == pytest.approx(expected, rel=1e-12)
    assert term.value_gradient(q_end)[0] == pytest.approx(expected, rel=1e-12)
    assert term.newton_terms(q_end, True)[0] == pytest.approx(expected, rel=1e-12)
    if progress == 1.0:
        on_path = arm.fk(np.zeros(3)) + LINE_FRACTIONS[:, None] * (arm.fk(q_end) - arm.fk(np.zeros(3)))
        distances = np.sum((arm.fk(LINE_FRACTIONS[:, None] * q_end) - on_path) ** 2)
        assert term.value(q_end) == pytest.approx(weight * distances / (LINE_FRACTIONS.size * (chord @ chord)))


@pytest.mark.parametrize("progress", [0.0, 0.6])
@pytest.mark.parametrize("name", ["santos21", "small"])
def test_the_gradient_equals_central_differences(name: str, progress: float, santos21: KinematicModel):
    model, step = (santos21 if name == "santos21" else small_model(seed=1)), 1e-6
    for term, q in random_terms(model, 0, progress):
        value, gradient = term.value_gradient(q)
        assert value == pytest.approx(term.value(q), rel=1e-13)
        differences = np.array(
            [(term.value(q + step * e) - term.value(q - step * e)) / (2 * step) for e in np.eye(q.size)]
        )
        np.testing.assert_allclose(gradient, differences, rtol=1e-6, atol=1e-8 * np.abs(differences).max())
        assert np.allclose(term.newton_terms(q, False)[1], gradient, rtol=1e-13, atol=0.0)


@pytest.mark.parametrize("progress", [0.0, 0.6])
@pytest.mark.parametrize("name", ["santos21", "small"])
def test_the_newton_hessian_equals_differences_of_the_gradient(name: str, progress: float, santos21: KinematicModel):
    model, step = (santos21 if name == "santos21" else small_model(seed=2)), 1e-5
    for term, q in random_terms(model, 1, progress):
        value, gradient, hessian = term.newton_terms(q, True)
        assert value == pytest.approx(term.value(q), rel=1e-13)
        np.testing.assert_allclose(gradient, term.value_gradient(q)[1], rtol=1e-13, atol=1e-15)
        differences = np.array(
            [
                (term.value_gradient(q + step * e)[1] - term.value_gradient(q - step * e)[1]) / (2 * step)
                for e in np.eye(q.size)
            ]
        )
        scale = np.abs(differences).max()
        np.testing.assert_allclose(hessian, differences, rtol=1e-5, atol=1e-6 * scale)
        convex = term.newton_terms(q, False)[2]
        assert np.linalg.eigvalsh(convex).min() >= -1e-10 * scale
        assert not np.allclose(convex, hessian, atol=1e-3 * scale)


def test_summed_terms_equal_one_term_of_the_summed_weight(santos21: KinematicModel):
    (term, q), *_ = random_terms(santos21, 3)
    parts = [LineStraightness(santos21, term.q_init, term.target, weight) for weight in (2.0, 5.0)]
    together = LineStraightness(santos21, term.q_init, term.target, 7.0)
    summed = _Summed(tuple(parts))
    assert summed.value(q) == pytest.approx(together.value(q), rel=1e-13)
    for exact in (True, False):
        for got, expected in zip(summed.newton_terms(q, exact), together.newton_terms(q, exact)):
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-14)


def test_a_straight_line_posture_that_misses_the_orientation_is_not_taken():
    """With the palm held within 1 deg of where the least-displacement posture has it, the straight-line posture
    (which turns the hand) is refused and the least-displacement posture kept."""
    arm, a = equal_link_arm((1.0, 3.0, 1.0)), np.radians(50.0)
    target = np.array([LINK * (1 + 2 * np.cos(a)), 0.0, 0.0])
    plain = predict_posture(arm, target, 1e-8, weights=arm.weights).q
    line = LineStraightness(arm, np.zeros(3), target, 1e6)
    kept = HandOrientation(axis="fingers", direction=hand_axis(arm, plain, "fingers"), tolerance_deg=1.0)
    assert np.array_equal(straightened_posture(arm, target, 1e-8, plain, arm.weights, line, orientation=kept).q, plain)
    free = straightened_posture(arm, target, 1e-8, plain, arm.weights, line).q
    assert np.abs(free - plain).max() > np.radians(2.0)


def test_a_strong_line_weight_finds_the_posture_whose_joint_line_is_straight():
    """From the arm straight along x to (LINK (1 + 2 cos a), 0, 0): at q = (-a, a, a) the links' absolute angles
    are s (-a, 0, a) along the joint line, so the hand stays on the x axis (no bow); the least weighted
    displacement (weights 1, 3, 1) bends the arm otherwise and bows the hand's line."""
    arm, a = equal_link_arm((1.0, 3.0, 1.0)), np.radians(50.0)
    target = np.array([LINK * (1 + 2 * np.cos(a)), 0.0, 0.0])
    straight = np.array([-a, a, a])
    assert np.allclose(arm.fk(straight), target, atol=1e-12)
    start, points = np.zeros(3), np.linspace(0.0, 1.0, 101)[:, None]
    line = LineStraightness(arm, start, target, 1e6)
    assert line.value(straight) == pytest.approx(0.0, abs=1e-20)
    plain = predict_posture(arm, target, 1e-8, weights=arm.weights).q
    bowed = path_straightness(arm.fk(start + points * (plain - start)), arm.fk(start), target)
    assert bowed > 0.02
    result = straightened_posture(arm, target, 1e-8, plain, arm.weights, line)
    found = result.q
    assert result.objective == pytest.approx(np.sum(arm.weights * (found - arm.neutral) ** 2) + line.value(found))
    mirrored = -straight  # the same shape folded the other way
    assert min(np.abs(found - straight).max(), np.abs(found - mirrored).max()) < 1e-3
    assert path_straightness(arm.fk(start + points * (found - start)), arm.fk(start), target) < 1e-4
    assert np.linalg.norm(arm.fk(found) - target) <= 1e-4


def test_the_predictive_end_posture_bows_the_hand_less_with_the_trunk_held():
    """santos21 from rest to the seed target: the straight-line option bows the joint-space line's hand path less
    than the least-displacement posture (0.14), keeps the trunk where that posture has it and the forearm's rotation
    within its freedom."""
    postures = {}
    for weight in (0, 10000):
        config = composed_config(["+experiment=predictive", f"posture_straightness={weight}", "plots=false"])
        problem, target, _ = build_problem(config, build_plugins(config))
        postures[weight] = problem.context.q_final
    model, q_init = problem.model, problem.context.q_init
    start, points = model.fk(q_init), np.linspace(0.0, 1.0, 201)[:, None]

    def bow(q_end: np.ndarray) -> float:
        return path_straightness(model.fk(q_init + points * (q_end - q_init)), start, target)

    assert bow(postures[0]) > 0.13
    assert bow(postures[10000]) < 0.10
    assert np.linalg.norm(model.fk(postures[10000]) - target) ** 2 <= 1e-4
    parts = np.array(model.parts)
    moved = postures[10000] - postures[0]
    assert np.abs(moved[parts == "torso"]).max() < 1e-12
    assert np.abs(moved[parts == "forearm"]).max() <= LINE_HELD_PARTS["forearm"] + 1e-12


def test_beyond_reach_the_trunk_is_freed_and_the_hand_path_straightened():
    """santos21 from rest to (78,-30,50), 1.08 arm lengths from the shoulder: held, the trunk blocks the line (bow
    0.32); freed and anchored (trunk_anchor_weight), the trunk moves and the joint line's hand path bows below 0.10
    with the hand's progress along it near the straight path's (its speed peak mid-movement)."""
    postures = {}
    for weight in (0, 10000):
        config = composed_config(
            ["+experiment=predictive", "target=[78,-30,50]", f"posture_straightness={weight}", "plots=false"]
        )
        problem, target, _ = build_problem(config, build_plugins(config))
        postures[weight] = problem.context.q_final
    model, q_init = problem.model, problem.context.q_init
    assert np.linalg.norm(target - shoulder_centre(model, q_init)) / arm_length(model) > FREE_TRUNK_REACH_RATIO
    start, points = model.fk(q_init), np.linspace(0.0, 1.0, 201)[:, None]
    hands = model.fk(q_init + points * (postures[10000] - q_init))
    assert path_straightness(model.fk(q_init + points * (postures[0] - q_init)), start, target) > 0.3
    assert path_straightness(hands, start, target) < 0.10
    along = (hands - start) @ (target - start) / np.sum((target - start) ** 2)
    assert np.abs(along - points[:, 0]).max() < 0.1
    torso = np.array(model.parts) == "torso"
    assert np.abs(postures[10000] - postures[0])[torso].max() > np.radians(2.0)
    assert np.linalg.norm(model.fk(postures[10000]) - target) ** 2 <= 1e-4


def test_the_trunk_is_held_unless_freed():
    model = load_model("santos21")
    q = 0.5 * (model.lower + model.upper)
    torso = np.array(model.parts) == "torso"
    span = model.upper - model.lower
    held, free = _line_bounded(model, q), _line_bounded(model, q, free_trunk=True)
    assert np.array_equal(held.lower[torso], q[torso]) and np.array_equal(held.upper[torso], q[torso])
    np.testing.assert_allclose(free.lower[torso], (model.lower + LINE_LIMIT_MARGIN * span)[torso])
    np.testing.assert_allclose(free.upper[torso], (model.upper - LINE_LIMIT_MARGIN * span)[torso])


@pytest.mark.parametrize("value", [-1.0, "high", True, float("nan")])
def test_a_bad_weight_is_one_line_naming_the_field(value):
    with pytest.raises(UserError) as raised:
        Settings.parse({"posture_straightness": value})
    assert str(raised.value) == (
        "posture_straightness must be a number >= 0 (the weight of the hand line's bow in the end posture; "
        f"0: none); got {value!r}"
    )


def test_the_default_weight_is_zero_and_accepts_integers():
    assert Settings.parse({}).posture_straightness == 0.0
    assert Settings.parse({"posture_straightness": 10000}).posture_straightness == 10000.0


def test_the_trunk_anchor_is_infinite_within_reach_and_falls_beyond():
    """A / (r - 1)^p with A = 30, p = 1.5: 30 / 0.04^1.5 = 3750 at 1.04, 30 / 0.16^1.5 = 468.75 at 1.16; held (inf)
    up to arm's length; strictly falling beyond, so the trunk's allowance grows with the distance."""
    assert (TRUNK_ANCHOR_SCALE, TRUNK_ANCHOR_POWER, FREE_TRUNK_REACH_RATIO) == (30.0, 1.5, 1.0)
    assert trunk_anchor_weight(0.8) == np.inf and trunk_anchor_weight(1.0) == np.inf
    assert trunk_anchor_weight(1.04) == pytest.approx(3750.0, rel=1e-12)
    assert trunk_anchor_weight(1.16) == pytest.approx(468.75, rel=1e-12)
    falling = [trunk_anchor_weight(r) for r in np.linspace(1.001, 1.5, 50)]
    assert np.all(np.diff(falling) < 0.0)


def test_the_anchor_terms_equal_differences_and_scale():
    rng = np.random.default_rng(3)
    anchor, weights, q = rng.normal(size=4), rng.uniform(0.0, 5.0, 4), rng.normal(size=4)
    term = _Anchored(anchor, weights)
    value, gradient, hessian = term.newton_terms(q, exact=True)
    assert value == pytest.approx(float(np.sum(weights * (q - anchor) ** 2)), rel=1e-14)
    step = 1e-6 * np.eye(4)
    differences = [(term.value(q + h) - term.value(q - h)) / 2e-6 for h in step]
    np.testing.assert_allclose(gradient, differences, rtol=1e-7)
    np.testing.assert_allclose(hessian, np.diag(2.0 * weights), rtol=0.0)
    assert term.scaled(0.5).value(q) == pytest.approx(0.5 * value, rel=1e-14)


def test_within_reach_the_posture_is_the_held_continuation_bit_for_bit(santos21: KinematicModel):
    """0.7 arm lengths toward (78,-30,50) from rest: the straight-line end posture is the held trunk's continuation
    of :data:`LINE_CONTINUATION` (written out here), to the bit."""
    config = composed_config(["+experiment=predictive", "posture_straightness=0", "plots=false"])
    q_init = build_problem(config, build_plugins(config))[0].context.q_init
    shoulder = shoulder_centre(santos21, q_init)
    axis = (np.array([78.0, -30.0, 50.0]) - shoulder) / np.linalg.norm(np.array([78.0, -30.0, 50.0]) - shoulder)
    target = shoulder + 0.7 * arm_length(santos21) * axis
    eps, weights = 1e-4, santos21.weights
    start = predict_posture(santos21, target, eps, weights=weights).q
    line = LineStraightness(santos21, q_init, target, 1e4)
    found = straightened_posture(santos21, target, eps, start, weights, line).q
    bounded, expected = _line_bounded(santos21, start), start
    for stage, (fraction, progress) in enumerate(LINE_CONTINUATION, 1):
        term = LineStraightness(santos21, q_init, target, fraction * 1e4, progress)
        tolerance = 1e-6 * np.sqrt(eps) if stage == len(LINE_CONTINUATION) else LINE_STAGE_TOLERANCE
        point = newton_posture(bounded, target, expected, weights, tolerance, reference=santos21.neutral, term=term)
        expected = point.q if point.converged else expected
    assert np.array_equal(found, expected)
    torso = np.array(santos21.parts) == "torso"
    assert np.array_equal(found[torso], start[torso])
