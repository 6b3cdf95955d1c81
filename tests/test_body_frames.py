"""Body landmarks (kinematics.body_frames) and the realism metrics of a run (results.metrics)."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.settings import Settings
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre, trunk_motion
from motionpred.framework.model import KinematicModel
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
from scipy.spatial.transform import Rotation


@pytest.fixture(scope="module")
def santos21():
    return REGISTRY.create("model", composed_config([])["model"])


def test_arm_lengths_are_the_link_lengths() -> None:
    santos15 = REGISTRY.create("model", composed_config(["model=santos15"])["model"])
    assert arm_length(santos15) == pytest.approx(32.6 + 25.6 + np.hypot(9.5, 3.5))


def test_santos21_landmarks(santos21) -> None:
    zero = np.zeros(santos21.dof)
    assert arm_length(santos21) == pytest.approx(32.6 + 25.6 + 19.0)
    np.testing.assert_allclose(shoulder_centre(santos21, zero), [4.0, -20.0, 24.0], atol=1e-9)
    np.testing.assert_allclose(trunk_motion(santos21, zero[None, :])[1][0], [4.0, -3.0, 24.0], atol=1e-9)
    # the trunk top is the origin of the frame after the last spine joint
    np.testing.assert_allclose(santos21.joint_positions(zero)[12], [4.0, -3.0, 24.0], atol=1e-9)


def test_trunk_angle_adds_flexion_along_the_spine_and_ignores_the_arm(santos21) -> None:
    names = santos21.joint_names
    postures = np.zeros((4, santos21.dof))
    postures[1, names.index("lumbar_flexion")] = np.radians(10.0)
    postures[1, names.index("thoracolumbar_flexion")] = np.radians(5.0)
    postures[2, names.index("midthoracic_lateral_bending")] = np.radians(8.0)
    postures[3, names.index("shoulder_flexion")] = np.radians(60.0)
    angles, top = trunk_motion(santos21, postures)
    np.testing.assert_allclose(np.degrees(angles), [0.0, 15.0, 8.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(top, santos21.joint_positions(postures)[:, 12], atol=1e-9)


def test_seed_run_metrics(santos21) -> None:
    config = composed_config(["n_time=15"])
    solved = run(config)
    metrics = compute_metrics(solved, dense_trajectory(solved), realism_settings(Settings.parse({"duration": 2.0})))
    # shoulder (4, -20, 24) to the target (41, -55, 32): sqrt(37^2 + 35^2 + 8^2) cm over 77.2 cm
    assert metrics["reach_ratio"] == pytest.approx(np.sqrt(37**2 + 35**2 + 8**2) / 77.2, rel=1e-6)
    assert metrics["target_azimuth_deg"] == pytest.approx(np.degrees(np.arctan2(-35, 37)), rel=1e-6)
    assert metrics["reversals"] == sum(
        metrics[f"reversals_{part}"] for part in ("torso", "clavicle", "shoulder", "elbow", "forearm", "wrist")
    )
    assert metrics["wasted_motion_deg"] == pytest.approx(metrics["wasted_motion_fraction"] * metrics["travel_deg"])
    # speeds per second at a 2 s duration are half those at 1 s
    one_second = compute_metrics(solved, dense_trajectory(solved))
    assert metrics["peak_speed_deg_s"] == pytest.approx(one_second["peak_speed_deg_s"] / 2)
    assert metrics["peak_time_spread_s"] == pytest.approx(2 * one_second["peak_time_spread_s"])
    assert metrics["trunk_leans"] in ("toward", "away", "none")
    assert 0 <= metrics["trunk_net_deg"] <= metrics["trunk_range_deg"]
    # the hand follows the minimum-jerk straight path within 0.1 mm: straight, peak/mean 15/8 at mid-movement
    assert metrics["hand_path_straightness"] < 1e-3
    assert metrics["hand_speed_peak_ratio"] == pytest.approx(1.875, rel=5e-3)
    assert metrics["hand_speed_peak_fraction"] == pytest.approx(0.5, abs=0.02)
    passed = [metrics[key] for key in metrics if key.startswith("criterion_")]
    assert metrics["criteria_met"] == passed.count(True) and metrics["criteria_checked"] == 8
    assert metrics["criterion_straightness"] and metrics["criterion_speed_peak_time"]
    assert metrics["joints_multi_peaked"] <= metrics["joints_moving_10deg"]


def test_forward_trunk_flexion_leans_toward_a_target_ahead(santos21) -> None:
    from motionpred.framework.results.realism import trunk_lean

    postures = np.zeros((2, santos21.dof))
    postures[1, santos21.joint_names.index("lumbar_flexion")] = np.radians(10.0)
    lean = trunk_lean(trunk_motion(santos21, postures)[1], np.array([80.0, -3.0, 24.0]))
    # the trunk top 24.3 cm above the lumbar joint turns 10 deg forward: it moves about 24.3 sin 10 forward
    assert lean == pytest.approx(np.hypot(24.0, 4.0) * np.sin(np.radians(10.0) + np.arctan2(4.0, 24.0)) - 4.0, rel=1e-6)


@pytest.mark.parametrize(
    "config, message",
    [
        ({"duration": 0}, "duration must be"),
        ({"reversal_threshold": -1}, "reversal_threshold must be"),
        ({"limit_margin": 0.7}, "limit_margin must be a share"),
    ],
)
def test_bad_realism_settings_are_user_errors(config, message: str) -> None:
    with pytest.raises(UserError, match=message):
        Settings.parse(config)


class WithoutTable(KinematicModel):
    """santos21 seen through the model interface only (no DH table): the trunk line's fallback."""

    def __init__(self, model: KinematicModel) -> None:
        self.inner = model
        for name in ("label", "joint_names", "joint_types", "parts", "lower", "upper", "neutral", "weights", "tool"):
            setattr(self, name, getattr(model, name))

    @property
    def dh(self):
        return self.inner.dh

    def _hand_positions(self, q):
        return self.inner.fk(q)

    def _hand_jacobians(self, q):
        return self.inner.fk_jacobian(q)

    def _frame_origins(self, q):
        return self.inner.joint_positions(q)


def test_trunk_angle_of_a_model_without_a_dh_table_is_the_trunk_lines_tilt(santos21) -> None:
    postures = np.zeros((2, santos21.dof))
    postures[1, santos21.joint_names.index("lumbar_flexion")] = np.radians(15.0)
    angles, top = trunk_motion(WithoutTable(santos21), postures)
    line = np.array([4.0, -3.0, 24.0])  # base origin to the trunk top; flexion turns it about +y through the origin
    turned = Rotation.from_rotvec([0.0, np.radians(15.0), 0.0]).apply(line)
    expected = np.arccos(line @ turned / (line @ line))
    np.testing.assert_allclose(angles, [0.0, expected], atol=1e-9)
    np.testing.assert_allclose(top[1], turned, atol=1e-9)
    assert np.degrees(expected) < 15.0
