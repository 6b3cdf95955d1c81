"""The hand's end orientation: the named axes, their exact derivatives, the posture constraint and the metric."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.hand_orientation import (
    HAND_AXES,
    hand_axis,
    hand_axis_jacobian,
    orientation_constraint,
    orientation_error_deg,
    parse_orientation,
)
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.testing import composed_config

AHEAD = np.array([52.2, -17.2, 31.3])  # cm: ahead at shoulder height, 70 % of arm length from the shoulder at rest
PALM_DOWN = {"axis": "palm", "direction": [0, 0, -2], "tolerance_deg": 10}


def model(name: str = "santos21"):
    return REGISTRY.create("model", composed_config([f"model={name}"])["model"])


def test_axes_at_the_zero_posture_are_the_documented_ones() -> None:
    # santos21's zero posture (conf/model/santos21.yaml): arm out to the side along -y, thumb up, palm
    # forward and turned 35 deg toward the floor.
    c, s = np.cos(np.radians(35.0)), np.sin(np.radians(35.0))
    santos21 = model()
    zero = np.zeros(santos21.dof)
    np.testing.assert_allclose(hand_axis(santos21, zero, "fingers"), [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(hand_axis(santos21, zero, "palm"), [c, 0, -s], atol=1e-3)
    np.testing.assert_allclose(hand_axis(santos21, zero, "grasp"), [s, 0, c], atol=1e-3)
    palm = parse_orientation({"axis": "palm", "direction": [1, 0, 0], "tolerance_deg": 5})
    assert orientation_error_deg(santos21, zero, palm) == pytest.approx(35.0, abs=0.1)


@pytest.mark.parametrize("name", ["santos21", "santos15"])
@pytest.mark.parametrize("axis", list(HAND_AXES))
def test_axis_jacobian_matches_finite_differences(name: str, axis: str) -> None:
    chain = model(name)
    q = np.random.default_rng(3).uniform(chain.lower, chain.upper)
    direction, jacobian = hand_axis_jacobian(chain, q, axis)
    step = 1e-6
    columns = [
        (hand_axis(chain, q + step * unit, axis) - hand_axis(chain, q - step * unit, axis)) / (2 * step)
        for unit in np.eye(chain.dof)
    ]
    np.testing.assert_allclose(jacobian, np.array(columns).T, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(direction), 1.0)
    orientation = parse_orientation({"axis": axis, "direction": [1, 2, -1], "tolerance_deg": 30})
    value, gradient = orientation_constraint(chain, q, orientation)
    assert value[0] == pytest.approx(np.cos(np.radians(30)) - direction @ np.array([1, 2, -1]) / np.sqrt(6))
    differences = [
        (
            orientation_constraint(chain, q + step * unit, orientation)[0][0]
            - orientation_constraint(chain, q - step * unit, orientation)[0][0]
        )
        / (2 * step)
        for unit in np.eye(chain.dof)
    ]
    np.testing.assert_allclose(gradient[0], differences, atol=1e-8)


@pytest.mark.parametrize(
    "node, field",
    [
        ({"axis": "hand", "direction": [0, 0, 1], "tolerance_deg": 10}, "path.orientation.axis"),
        ({"axis": "palm", "direction": [0, 0, 0], "tolerance_deg": 10}, "path.orientation.direction"),
        ({"axis": "palm", "direction": [0, 1], "tolerance_deg": 10}, "path.orientation.direction"),
        ({"axis": "palm", "direction": [0, 0, 1], "tolerance_deg": 0}, "path.orientation.tolerance_deg"),
        ({"axis": "palm", "direction": [0, 0, 1], "tolerance_deg": True}, "path.orientation.tolerance_deg"),
        ({"axis": "palm", "direction": [0, 0, 1]}, "path.orientation must be"),
    ],
)
def test_bad_orientation_is_one_line_naming_the_field(node: dict, field: str) -> None:
    with pytest.raises(UserError, match=field.replace(".", r"\.")):
        parse_orientation(node)


def test_posture_prediction_holds_the_palm_within_its_tolerance() -> None:
    chain = model()
    palm_down = parse_orientation(PALM_DOWN)
    free = predict_posture(chain, AHEAD)
    held = predict_posture(chain, AHEAD, orientation=palm_down)
    assert orientation_error_deg(chain, free.q, palm_down) > 60.0  # without it the palm faces inward
    assert orientation_error_deg(chain, held.q, palm_down) <= 10.0 + 1e-6
    assert held.distance**2 <= 1e-4
    assert held.objective > free.objective  # the constraint is active: it costs displacement


def test_an_orientation_no_posture_reaches_is_a_user_error() -> None:
    fingers_back = parse_orientation({"axis": "fingers", "direction": [-1, 0, 0], "tolerance_deg": 20})
    with pytest.raises(UserError, match=r"path\.orientation: no posture .* fingers axis within 20 deg"):
        predict_posture(model(), np.array([75.3, -17.2, 31.3]), orientation=fingers_back)


def test_free_path_run_ends_oriented_and_reports_the_error() -> None:
    overrides = ["path=free", "trajectory=poly6", "solver=levenberg_marquardt", "objective=[jerk]"]
    overrides += ["initial_posture=rest", "target=[52.2,-17.2,31.3]", "plots=false"]
    oriented = run(composed_config([*overrides, "path.orientation={axis:palm,direction:[0,0,-2],tolerance_deg:10}"]))
    metrics = compute_metrics(oriented, dense_trajectory(oriented))
    assert metrics["end_orientation_tolerance_deg"] == 10.0
    assert metrics["end_orientation_error_deg"] <= 10.0 + 1e-6
    final = oriented.problem.context.q_final
    assert metrics["end_orientation_error_deg"] == pytest.approx(
        np.degrees(np.arccos(-hand_axis(oriented.problem.model, final, "palm")[2]))
    )
    plain = run(composed_config(overrides))
    assert "end_orientation_error_deg" not in compute_metrics(plain, dense_trajectory(plain))
