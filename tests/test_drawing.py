"""Stick figures (motionpred.framework.report.drawing) and the motionpred-model command (motionpred.framework.cli.model)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from motionpred.framework.cli.model import main
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.report import drawing
from motionpred.plugins.models.dh import DHModel

JOINTS = [
    {"name": "shoulder", "type": "revolute", "a": 30.0, "lower": -180.0, "upper": 180.0, "part": "shoulder"},
    {"name": "elbow", "type": "revolute", "a": 25.0, "lower": 0.0, "upper": 150.0, "neutral": 20.0, "part": "elbow"},
]
TOOL = [10.0, 0.0, 0.0]


@pytest.fixture
def arm() -> DHModel:
    """A planar 2-link arm in the x-y plane: upper arm 30 cm, forearm 25 cm, hand 10 cm."""
    return DHModel(label="arm2", joints=JOINTS, tool=TOOL)


@pytest.fixture
def arm_yaml(tmp_path):
    path = tmp_path / "arm2.yaml"
    path.write_text(yaml.safe_dump({"name": "dh", "label": "arm2", "joints": JOINTS, "tool": TOOL}))
    return path


POSTURES = np.radians([[0.0, 0.0], [30.0, 45.0], [-60.0, 90.0]])


def chain_lines(ax) -> list:
    return [line for line in ax.get_lines() if line.get_gid() == "chain"]


def chain_points(lines) -> np.ndarray:
    """The points of consecutive chain polylines joined, shared end points counted once."""
    parts = [np.column_stack(line.get_data_3d()) for line in lines]
    return np.concatenate([parts[0]] + [part[1:] for part in parts[1:]])


def test_draw_postures_lines_follow_joint_positions(arm):
    fig = drawing.new_figure(4, 4)
    ax = drawing.add_3d_axes(fig, 1, 1, 1)
    q = POSTURES[1]
    lines = drawing.draw_postures(ax, arm, q, target=[20.0, 30.0, 0.0])
    # upper arm (shoulder part) and forearm + hand (elbow part) are two polylines
    assert len(lines) == 2 and lines == chain_lines(ax)
    expected = np.vstack([arm.joint_positions(q), arm.fk(q)])
    np.testing.assert_allclose(chain_points(lines), expected, atol=1e-12)
    colours = [line.get_color() for line in lines]
    assert colours == [drawing.SEGMENT_COLORS["upper arm"], drawing.SEGMENT_COLORS["forearm"]]
    (target,) = [line for line in ax.get_lines() if line.get_gid() == "target"]
    np.testing.assert_allclose(np.column_stack(target.get_data_3d()), [[20.0, 30.0, 0.0]])
    # equal scaling: the three axis ranges have the same length
    # equal scaling: each axis range is in proportion to the box's side along it
    spans = np.array([np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())])
    ratios = spans / np.asarray(ax.get_box_aspect())
    np.testing.assert_allclose(ratios, ratios[0])
    # the box holds the chain and the target; the flat arm's z side is the shortest allowed
    assert spans[2] == pytest.approx(drawing.MIN_SIDE_SHARE * spans.max())
    assert "cm" in ax.get_xlabel() and "cm" in ax.get_zlabel()


def test_draw_postures_batch_with_alphas(arm):
    fig = drawing.new_figure(4, 4)
    ax = drawing.add_3d_axes(fig, 1, 1, 1)
    lines = drawing.draw_postures(ax, arm, POSTURES, alphas=[0.2, 0.6, 1.0])
    assert len(lines) == 2 * len(POSTURES)
    for k, q in enumerate(POSTURES):
        mine = lines[2 * k : 2 * k + 2]
        expected = np.vstack([arm.joint_positions(q), arm.fk(q)])
        np.testing.assert_allclose(chain_points(mine), expected, atol=1e-12)
        assert all(line.get_alpha() == pytest.approx([0.2, 0.6, 1.0][k]) for line in mine)


def test_posture_figure_has_one_axes_per_posture(arm):
    fig = drawing.posture_figure(arm, POSTURES, titles=["a", "b", "c"], target=[40.0, -20.0, 0.0])
    axes = fig.get_axes()
    assert len(axes) == 3
    assert [ax.get_title() for ax in axes] == ["a", "b", "c"]
    for ax, q in zip(axes, POSTURES):
        expected = np.vstack([arm.joint_positions(q), arm.fk(q)])
        np.testing.assert_allclose(chain_points(chain_lines(ax)), expected, atol=1e-12)
    # common limits so that the panels compare
    assert len({ax.get_xlim() for ax in axes}) == 1
    with pytest.raises(ValueError):
        drawing.posture_figure(arm, POSTURES, titles=["only one"])


def test_overlay_figure_opacity_rises_and_path_is_drawn(arm):
    path = np.column_stack([np.linspace(65.0, 20.0, 7), np.linspace(0.0, 30.0, 7), np.zeros(7)])
    fig = drawing.overlay_figure(arm, POSTURES, target=path[-1], path=path)
    (ax,) = fig.get_axes()
    lines = chain_lines(ax)
    assert len(lines) == 2 * len(POSTURES)
    alphas = [lines[2 * k].get_alpha() for k in range(len(POSTURES))]
    assert alphas == sorted(alphas) and alphas[-1] == pytest.approx(1.0) and alphas[0] < 1.0
    (drawn,) = [line for line in ax.get_lines() if line.get_gid() == "path"]
    np.testing.assert_allclose(np.column_stack(drawn.get_data_3d()), path)


def test_save_figure_writes_png(arm, tmp_path):
    fig = drawing.posture_figure(arm, POSTURES[:1], titles=["zero"])
    out = drawing.save_figure(fig, tmp_path / "sub" / "fig.png")
    data = out.read_bytes()
    assert out == tmp_path / "sub" / "fig.png"
    assert len(data) > 1000 and data.startswith(b"\x89PNG\r\n\x1a\n")


def test_model_cli_writes_pngs(arm_yaml, tmp_path, capsys):
    out = tmp_path / "figs"
    status = main([str(arm_yaml), "--target", "40", "-20", "0", "--out", str(out)])
    assert status == 0
    for name in ("zero", "neutral", "predicted", "postures"):
        png = out / f"{name}.png"
        assert png.exists() and png.stat().st_size > 1000, name
    printed = capsys.readouterr().out
    assert "shoulder" in printed and "elbow" in printed and "deg" in printed
    assert str(out / "postures.png") in printed


def test_model_cli_default_out_is_model_label(arm_yaml, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([str(arm_yaml), "--target", "0", "55", "0"]) == 0
    assert (tmp_path / "model_arm2" / "predicted.png").exists()


def test_model_cli_unknown_model_is_one_line_and_status_2(capsys):
    assert main(["no_such_model"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("motionpred-model: error: ")
    assert "no_such_model" in lines[0] and "known" in lines[0]
    for known in sorted(path.stem for path in (CONF_DIR / "model").glob("*.yaml")):
        assert known in lines[0]
    assert "Traceback" not in captured.err


def test_model_cli_unreachable_target_is_status_2(arm_yaml, tmp_path, capsys):
    status = main([str(arm_yaml), "--out", str(tmp_path / "figs")])  # the seed target is out of this arm's plane
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "out of reach" in err[0]
    assert not (tmp_path / "figs").exists()
