"""The literature criteria (results.criteria) on hand-made metric records."""

from __future__ import annotations

import pytest
from motionpred.framework.results.criteria import CRITERIA, criteria_metrics

#: A record that meets every criterion: a minimum-jerk hand on a straight line within arm's length.
HUMAN = {
    "hand_path_straightness": 0.05,
    "hand_speed_peak_ratio": 1.875,
    "hand_speed_peak_fraction": 0.5,
    "peak_time_spread_shoulder_elbow_s": 0.05,
    "joints_multi_peaked": 0,
    "reversals_arm": 0,
    "trunk_range_deg": 2.0,
    "near_limit_seconds": 0.0,
    "reach_ratio": 0.6,
    "duration_s": 1.0,
}


def test_a_human_like_record_meets_all_criteria() -> None:
    found = criteria_metrics(HUMAN)
    assert found["criteria_met"] == found["criteria_checked"] == len(CRITERIA) == 8
    assert all(found[f"criterion_{criterion.name}"] is True for criterion in CRITERIA)


@pytest.mark.parametrize(
    ("field", "value", "failed"),
    [
        ("hand_path_straightness", 0.11, "straightness"),
        ("hand_speed_peak_ratio", 2.2, "speed_ratio"),
        ("hand_speed_peak_fraction", 0.35, "speed_peak_time"),
        ("peak_time_spread_shoulder_elbow_s", 0.12, "shoulder_elbow_sync"),
        ("joints_multi_peaked", 1, "single_peaks"),
        ("reversals_arm", 2, "no_reversals"),
        ("trunk_range_deg", 5.5, "trunk_still"),
        ("near_limit_seconds", 0.01, "off_limits"),
    ],
)
def test_each_criterion_fails_outside_its_tolerance(field: str, value: float, failed: str) -> None:
    found = criteria_metrics({**HUMAN, field: value})
    assert found[f"criterion_{failed}"] is False
    assert found["criteria_met"] == 7 and found["criteria_checked"] == 8


def test_the_spread_is_a_share_of_the_duration() -> None:
    # 0.15 s in a 2 s reach is 0.075 of it: within 0.1
    assert criteria_metrics({**HUMAN, "peak_time_spread_shoulder_elbow_s": 0.15, "duration_s": 2.0})[
        "criterion_shoulder_elbow_sync"
    ]


def test_trunk_and_limit_criteria_do_not_apply_beyond_their_reach_ratio() -> None:
    beyond = criteria_metrics({**HUMAN, "reach_ratio": 1.1, "trunk_range_deg": 20.0, "near_limit_seconds": 0.3})
    assert beyond["criterion_trunk_still"] is None and beyond["criterion_off_limits"] is None
    assert beyond["criteria_checked"] == 6 and beyond["criteria_met"] == 6
    between = criteria_metrics({**HUMAN, "reach_ratio": 0.9, "trunk_range_deg": 20.0})
    assert between["criterion_trunk_still"] is None and between["criterion_off_limits"] is True


def test_a_missing_or_nan_metric_is_not_checked() -> None:
    found = criteria_metrics({key: value for key, value in HUMAN.items() if key != "reversals_arm"})
    assert found["criterion_no_reversals"] is None and found["criteria_checked"] == 7
    assert criteria_metrics({**HUMAN, "hand_speed_peak_ratio": float("nan")})["criterion_speed_ratio"] is None
