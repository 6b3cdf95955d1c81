"""A reduced reach-distance study: the trunk stays still within arm's length and moves beyond it."""

from __future__ import annotations

import pytest
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config


@pytest.fixture(scope="module")
def reaches() -> dict[str, dict]:
    found = {}
    for reach in ("ahead_050", "ahead_090", "ahead_120", "ahead_130"):
        solved = run(composed_config(["+experiment=reach_distance", f"reach={reach}"]))
        found[reach] = compute_metrics(solved, dense_trajectory(solved))
    return found


@pytest.mark.slow
def test_targets_lie_at_their_named_reach_ratio(reaches) -> None:
    for reach, metrics in reaches.items():
        assert metrics["reach_ratio"] == pytest.approx(int(reach[-3:]) / 100, abs=0.005), reach
        assert metrics["target_azimuth_deg"] == pytest.approx(0.0, abs=0.5)
        assert metrics["eps_met_at_instants"]


@pytest.mark.slow
def test_trunk_range_is_small_within_reach_and_grows_beyond(reaches) -> None:
    within = [reaches[name]["trunk_range_deg"] for name in ("ahead_050", "ahead_090")]
    beyond = [reaches[name]["trunk_range_deg"] for name in ("ahead_120", "ahead_130")]
    assert max(within) < 3.0
    assert 10.0 < beyond[0] < beyond[1]
    assert reaches["ahead_130"]["trunk_net_deg"] > 10.0
    assert reaches["ahead_130"]["trunk_leans"] == "toward"
