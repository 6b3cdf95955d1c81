"""The named initial postures of santos15 and santos21 (conf/model/: postures.rest, postures.hanging)."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.errors import UserError
from motionpred.framework.run.pipeline import initial_posture
from motionpred.plugins.models.dh import DHModel

#: The hand point at rest (cm): santos15's thumb point; santos21's middle fingertip, 19 cm from the wrist.
REST_HAND = {"santos15": [30.0, -22.0, 0.0], "santos21": [42.0, -22.0, 0.0]}


@pytest.fixture(scope="module", params=["santos15", "santos21"])
def model(request):
    return load_model(request.param)


def centre(model, q: np.ndarray, joint: str) -> np.ndarray:
    """The centre of ``joint``: the origin of the frame it turns about (cm)."""
    return model.joint_positions(q)[model.joint_names.index(joint)]


def test_rest_puts_the_hand_and_forearm_on_the_table_with_the_elbow_at_90_degrees(model) -> None:
    q = initial_posture(model, "rest")
    # the values are rounded to 0.01 deg in the YAML: the hand within 0.05 cm of its place
    np.testing.assert_allclose(model.fk(q), REST_HAND[model.label], atol=0.05)
    shoulder, elbow, wrist = (centre(model, q, name) for name in ("shoulder_flexion", "elbow_flexion", "wrist_flexion"))
    assert abs(elbow[2]) < 0.05 and abs(wrist[2]) < 0.05  # the forearm lies on the table top z = 0
    upper_arm, forearm = shoulder - elbow, wrist - elbow
    bend = np.degrees(np.arccos(upper_arm @ forearm / np.linalg.norm(upper_arm) / np.linalg.norm(forearm)))
    assert bend == pytest.approx(90.0, abs=0.1)
    assert wrist[0] - elbow[0] > 20.0  # the forearm points forward, the elbow beside the trunk
    assert elbow[1] <= shoulder[1] + 0.05
    torso = np.array([part == "torso" for part in model.parts])
    np.testing.assert_array_equal(q[torso], 0.0)
    band = 0.05 * (model.upper - model.lower)
    assert np.all((q >= model.lower + band - 1e-4) & (q <= model.upper - band + 1e-4))


def test_hanging_is_the_neutral_posture_and_zeros_stays_zeros(model) -> None:
    np.testing.assert_allclose(initial_posture(model, "hanging"), model.neutral, atol=1e-12)
    np.testing.assert_array_equal(initial_posture(model, "zeros"), np.zeros(model.dof))


def test_an_unknown_name_lists_the_model_postures(model) -> None:
    with pytest.raises(
        UserError, match=rf"not known for {model.label}; accepted: zeros, neutral, predict, rest, hanging"
    ):
        initial_posture(model, "sitting")


@pytest.mark.parametrize(
    ("postures", "message"),
    [
        ({"rest": [0.0]}, r"postures\.rest must list 2 finite joint values"),
        ({"rest": ["a", 0.0]}, r"postures\.rest must be a list of 2 numbers"),
        ({"rest": [0.0, 120.0]}, r"postures\.rest: joint q2 = 120 lies outside its limits"),
    ],
)
def test_a_bad_named_posture_is_a_user_error(postures, message: str) -> None:
    joints = [{"name": f"q{i}", "lower": -90, "upper": 90} for i in (1, 2)]
    with pytest.raises(UserError, match=message):
        DHModel("arm2", joints, tool=[10, 0, 0], postures=postures)
    model = DHModel("arm2", joints, tool=[10, 0, 0], postures={"up": [10.0, -20.0]})
    np.testing.assert_allclose(initial_posture(model, "up"), np.radians([10.0, -20.0]))
