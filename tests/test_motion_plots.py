"""The figures of one run (motionpred.framework.report.motion_plots): joints with limits, velocity profiles, colours."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.motion_plots import TIME_LABEL, joint_colors, joint_figure, velocity_figure
from motionpred.framework.testing import composed_config
from motionpred.plugins.models.dh import DHModel

ARM = [
    {"name": "shoulder", "type": "revolute", "a": 30.0, "lower": -120.0, "upper": 150.0, "part": "shoulder"},
    {"name": "elbow", "type": "revolute", "a": 25.0, "lower": 0.0, "upper": 150.0, "part": "elbow"},
]
DURATION = 2.0


@pytest.fixture
def arm() -> DHModel:
    return DHModel(label="arm2", joints=ARM, tool=[10.0, 0.0, 0.0])


def swing(count: int = 101):
    """The straight arm (65 cm) swung 90 deg about the shoulder, minimum jerk, in DURATION s: seconds, q, dq/ds."""
    tau = np.linspace(0.0, 1.0, count)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = 30 * tau**2 - 60 * tau**3 + 30 * tau**4
    q = np.column_stack([0.5 * np.pi * s, np.zeros(count)])
    dq = np.column_stack([0.5 * np.pi * ds, np.zeros(count)]) / DURATION
    return DURATION * tau, q, dq


def lines(fig, gid: str) -> list:
    return [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == gid]


def test_joint_colors_are_distinct() -> None:
    for count in (12, 21, 45, 60):
        colours = joint_colors(count)
        assert len(colours) == count and len(set(colours)) == count


def test_joint_figure_has_one_line_per_joint_in_distinct_colours_against_seconds() -> None:
    santos21 = REGISTRY.create("model", composed_config([])["model"])
    seconds = np.linspace(0.0, 1.5, 31)
    q = np.outer(seconds / 1.5, 0.5 * (santos21.lower + santos21.upper))
    fig = joint_figure(santos21, seconds, q)
    curves = lines(fig, "joint")
    assert sorted(line.get_label() for line in curves) == sorted(santos21.joint_names)
    assert len({to_rgba(line.get_color()) for line in curves}) == santos21.dof
    for line in curves:
        index = santos21.joint_names.index(line.get_label())
        np.testing.assert_allclose(line.get_xdata(), seconds)
        np.testing.assert_allclose(line.get_ydata(), np.degrees(q[:, index]))
    assert {ax.get_xlabel() for ax in fig.axes if ax.get_visible() and ax.get_xlabel()} == {TIME_LABEL}


def test_joint_figure_shades_beyond_each_limit(arm) -> None:
    seconds, q, _ = swing()
    fig = joint_figure(arm, seconds, q)
    for ax, (lower, upper) in zip(fig.axes, [(-120.0, 150.0), (0.0, 150.0)]):
        bands = [patch for patch in ax.patches if patch.get_gid() == "limit"]
        edges = [round(y, 9) for band in bands for y in (band.get_y(), band.get_y() + band.get_height())]
        low, high = ax.get_ylim()
        # one band from the upper limit to the top of the panel, one from the bottom to the lower limit
        assert len(bands) == 2
        assert set(edges) == {round(low, 9), round(lower, 9), round(upper, 9), round(high, 9)}
        assert low < lower and high > upper


def test_velocity_figure_marks_the_minimum_jerk_peak_at_mid_movement(arm) -> None:
    seconds, q, dq = swing()
    fig = velocity_figure(arm, seconds, q, dq)
    (speed,) = lines(fig, "hand speed")
    np.testing.assert_allclose(speed.get_xdata(), seconds)
    peaks = lines(fig, "peak")
    hand_peak = [p for p in peaks if p.axes is speed.axes]
    assert len(hand_peak) == 1
    # minimum jerk: peak speed 1.875 times the mean, at half the duration
    assert hand_peak[0].get_xdata()[0] == pytest.approx(DURATION / 2, abs=1e-9)
    assert hand_peak[0].get_ydata()[0] == pytest.approx(65.0 * 0.5 * np.pi * 1.875 / DURATION, rel=1e-9)
    velocity = {line.get_label(): line for line in lines(fig, "joint velocity")}
    assert set(velocity) == {"shoulder", "elbow"}
    np.testing.assert_allclose(velocity["shoulder"].get_ydata(), np.degrees(dq[:, 0]), atol=1e-9)
    shoulder_peak = [p for p in peaks if p.get_color() == velocity["shoulder"].get_color()]
    assert shoulder_peak[0].get_xdata()[0] == pytest.approx(1.0, abs=1e-9)
    assert shoulder_peak[0].get_ydata()[0] == pytest.approx(90.0 * 1.875 / DURATION, rel=1e-9)
    assert len(peaks) == 3 and fig.axes[-1].get_xlabel() == TIME_LABEL
