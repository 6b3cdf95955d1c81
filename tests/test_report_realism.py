"""The sweep report's realism figures: joint trajectories on a common scale, trunk motion against reach."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.report import report
from motionpred.framework.report.report import distinct_colors, joints_figure, key_table, reach_figure

TIMES = np.linspace(0.0, 1.0, 11)


def job_folder(root: Path, name: str, columns: dict[str, np.ndarray], parts: list[str]) -> str:
    folder = root / name
    folder.mkdir()
    table = pd.DataFrame({"t": TIMES, **columns, "hand_x_cm": 0.0, "hand_y_cm": 0.0, "hand_z_cm": 0.0})
    table.to_csv(folder / "trajectory.csv", index=False)
    (folder / "problem.json").write_text(json.dumps({"model": {"parts": parts}}))
    return name


def curves(ax) -> list[tuple[np.ndarray, np.ndarray, tuple, str]]:
    """Every curve of ``ax``'s line collections: (x, y, RGBA colour, line style), in the order drawn."""
    found = []
    for collection in ax.collections:
        colour = tuple(np.round(collection.get_color()[0], 6))
        style = "-" if collection.get_linestyle()[0][1] is None else "--"
        found += [(segment[:, 0], segment[:, 1], colour, style) for segment in collection.get_segments()]
    return found


def test_joint_rows_share_their_scale_across_configurations(tmp_path: Path) -> None:
    small = job_folder(
        tmp_path, "0", {"lumbar_flexion_deg": 2 * TIMES, "shoulder_flexion_deg": 30 * TIMES}, ["torso", "shoulder"]
    )
    large = job_folder(
        tmp_path,
        "1",
        {"lumbar_flexion_deg": 20 * TIMES, "shoulder_elevation_cm": 3 * TIMES, "shoulder_flexion_deg": 90 * TIMES},
        ["torso", "clavicle", "shoulder"],
    )
    summary = pd.DataFrame(
        {"job": [0, 1], "label": ["a", "b"], "status": "success", "folder": [small, large], "duration_s": [2.0, 2.0]}
    )
    fig, caption = joints_figure(tmp_path, summary)
    # One axes per body part, the two jobs side by side along it: torso, clavicle (job 1 only), shoulder.
    torso, clavicle, shoulder = fig.axes
    assert [ax.get_ylabel() for ax in fig.axes] == ["torso (deg)", "clavicle (cm)", "shoulder (deg)"]
    # Job 0 over 0-2 s, job 1 from 2 s plus the gap; each line in seconds from its job's start.
    (small_line, large_line) = curves(shoulder)
    np.testing.assert_allclose(small_line[0], 2.0 * TIMES)
    start = large_line[0][0]
    assert start > 2.0
    np.testing.assert_allclose(large_line[0] - start, 2.0 * TIMES)
    np.testing.assert_allclose(large_line[1], 90 * TIMES)
    assert shoulder.get_ylim()[1] >= 90.0 and torso.get_ylim()[1] >= 20.0
    assert small_line[2] == large_line[2]  # a joint keeps its colour across the jobs
    assert any(text.get_text() == "no clavicle joints" for text in clavicle.texts)
    assert len(curves(clavicle)) == 1
    legends = {
        ax.get_legend().get_title().get_text(): [t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes
    }
    assert legends == {
        "torso": ["lumbar flexion"],
        "clavicle": ["shoulder elevation"],
        "shoulder": ["shoulder flexion"],
    }
    assert shoulder.get_xlabel().startswith("time (s)") and torso.get_xlabel() == ""
    assert "common scale" in caption


def test_a_part_in_deg_and_cm_gets_a_right_axis(tmp_path: Path) -> None:
    revolute = job_folder(tmp_path, "0", {"clavicle_elevation_deg": 20 * TIMES}, ["clavicle"])
    prismatic = job_folder(tmp_path, "1", {"shoulder_elevation_cm": 3 * TIMES}, ["clavicle"])
    summary = pd.DataFrame({"job": [0, 1], "label": ["a", "b"], "status": "success", "folder": [revolute, prismatic]})
    fig, _ = joints_figure(tmp_path, summary)
    left, right = fig.axes
    assert left.get_ylabel() == "clavicle (deg)" and right.get_ylabel() == "clavicle (cm)"
    np.testing.assert_allclose(curves(left)[0][1], 20 * TIMES)
    np.testing.assert_allclose(curves(right)[0][1], 3 * TIMES)
    assert curves(left)[0][3] == "-" and curves(right)[0][3] == "--"


def test_distinct_colors_never_repeat() -> None:
    for count in (3, 12, 21, 30):
        colors = distinct_colors(count)
        assert len({tuple(np.round(color, 6)) for color in colors}) == count


def test_reach_figure_needs_several_reach_ratios(tmp_path: Path) -> None:
    ratios = np.array([0.5, 0.8, 1.0, 1.2, 0.5, 0.8, 1.0, 1.2])
    summary = pd.DataFrame(
        {
            "status": "success",
            "reach_ratio": ratios,
            "trunk_range_deg": 30 * np.maximum(0, ratios - 1),
            "trunk_net_deg": 25 * np.maximum(0, ratios - 1),
            "target_azimuth_deg": [0.0] * 4 + [-45.0] * 4,
            "target_elevation_deg": 0.0,
        }
    )
    fig, _ = reach_figure(summary)
    labels = [line.get_label() for line in fig.axes[0].lines]
    assert "azimuth 0, elevation 0 deg" in labels and "azimuth -45, elevation 0 deg" in labels
    np.testing.assert_allclose(fig.axes[0].lines[0].get_xdata(), [0.5, 0.8, 1.0, 1.2])
    assert reach_figure(summary.iloc[[0, 1]]) is None


def test_past_six_directions_the_reach_figure_draws_every_point_as_one_line_of_markers() -> None:
    ratios = np.array([0.9, 0.3, 1.1, 0.5, 0.7, 1.3, 0.4])
    summary = pd.DataFrame(
        {
            "status": "success",
            "reach_ratio": ratios,
            "trunk_range_deg": 10 * ratios,
            "trunk_net_deg": -5 * ratios,
            "target_azimuth_deg": 10.0 * np.arange(7),  # seven directions: more than the six joined
            "target_elevation_deg": 0.0,
        }
    )
    fig, _ = reach_figure(summary)
    for ax, factor in zip(fig.axes, (10.0, -5.0)):
        points, arm = ax.lines
        assert points.get_linestyle() == "None" and points.get_marker() == "o" and arm.get_label() == "arm's length"
        np.testing.assert_allclose(points.get_xdata(), np.sort(ratios))
        np.testing.assert_allclose(points.get_ydata(), factor * np.sort(ratios))


def test_key_table_shows_the_realism_metrics_in_display_units() -> None:
    summary = pd.DataFrame({"wasted_motion_fraction": [0.25], "trunk_range_deg": [3.5], "trunk_leans": ["away"]})
    table = key_table(summary)
    assert table["wasted motion (%)"].tolist() == [25.0]
    assert table["trunk range (deg)"].tolist() == [3.5] and table["trunk leans"].tolist() == ["away"]


def test_a_batch_overlays_its_targets_one_row_per_body_part(tmp_path: Path) -> None:
    (tmp_path / "batch_info.json").write_text("{}")  # a batch: one configuration, many targets
    folders = [
        job_folder(
            tmp_path,
            str(job),
            {"lumbar_flexion_deg": (job + 1) * TIMES, "shoulder_flexion_deg": 10 * (job + 1) * TIMES},
            ["torso", "shoulder"],
        )
        for job in range(3)
    ]
    summary = pd.DataFrame(
        {"job": [0, 1, 2], "label": "batch", "status": "success", "folder": folders, "duration_s": 2.0}
    )
    fig, caption = joints_figure(tmp_path, summary)
    torso, shoulder = fig.axes  # one panel per body part, not one span per job
    assert [ax.get_ylabel() for ax in fig.axes] == ["torso (deg)", "shoulder (deg)"]
    # One line per target, every one over the same 0-2 s span.
    assert len(curves(torso)) == len(curves(shoulder)) == 3
    for job, line in enumerate(curves(shoulder)):
        np.testing.assert_allclose(line[0], 2.0 * TIMES)
        np.testing.assert_allclose(line[1], 10 * (job + 1) * TIMES)
    assert len({line[2] for line in curves(shoulder)}) == 1  # the joint's colour for every target
    assert not torso.patches  # no gaps between spans
    assert "one line per target" in caption


def test_a_batch_snapshots_few_targets_spread_over_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "batch_info.json").write_text("{}")
    folders = [job_folder(tmp_path, str(job), {"lumbar_flexion_deg": TIMES}, ["torso"]) for job in range(10)]
    finished = pd.DataFrame({"job": range(10), "status": "success", "folder": folders})
    asked: list[int] = []
    monkeypatch.setattr(report, "_model", lambda folder, cache: asked.append(int(folder.name)))
    assert report.snapshots_figure(tmp_path, finished) is None  # no model built here: no figure
    # MAX_BATCH_SNAPSHOTS = 4 of the 10 targets, the first and the last among them: round(linspace(0, 9, 4)).
    assert asked == [0, 3, 6, 9]
    (tmp_path / "batch_info.json").unlink()  # a sweep: its first MAX_PANELS = 8 jobs
    asked.clear()
    report.snapshots_figure(tmp_path, finished)
    assert asked == list(range(8))
