"""The motion's animated GIF (motionpred.framework.report.animation)."""

from __future__ import annotations

import numpy as np
from motionpred.framework.report.animation import write_animation
from motionpred.plugins.models.dh import DHModel
from PIL import Image, ImageChops

JOINTS = [
    {"name": "shoulder", "type": "revolute", "a": 30.0, "lower": -180.0, "upper": 180.0, "part": "shoulder"},
    {"name": "elbow", "type": "revolute", "a": 25.0, "lower": 0.0, "upper": 150.0, "part": "elbow"},
]


def test_animation_has_one_frame_per_posture_and_they_differ(tmp_path) -> None:
    arm = DHModel(label="arm2", joints=JOINTS, tool=[10.0, 0.0, 0.0])
    times = np.linspace(0.0, 1.0, 4)
    postures = np.radians(np.column_stack([60.0 * times, 90.0 * times]))
    path = write_animation(
        tmp_path / "motion.gif", arm, postures, times, target=arm.fk(postures[-1]), hand_path=arm.fk(postures), fps=5
    )
    assert path == tmp_path / "motion.gif"
    assert [p.name for p in tmp_path.iterdir()] == ["motion.gif"]
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.n_frames == 4
        gif.seek(0)
        first = gif.convert("RGB")
        gif.seek(3)
        last = gif.convert("RGB")
        assert ImageChops.difference(first, last).getbbox() is not None
        assert gif.info["duration"] == 200


def drawn_columns_and_rows(image: Image.Image) -> tuple[tuple[int, int], tuple[int, int]]:
    """The first and last columns, and rows, holding a pixel that is not white."""
    ink = np.asarray(image.convert("L")) < 250
    columns, rows = np.flatnonzero(ink.any(axis=0)), np.flatnonzero(ink.any(axis=1))
    return (int(columns[0]), int(columns[-1])), (int(rows[0]), int(rows[-1]))


def test_a_flat_reach_is_framed_to_its_extent_at_the_full_width(tmp_path) -> None:
    # A swing in the horizontal plane: the drawing is wide and flat (the arm is 65 cm long, 0 cm high).
    arm = DHModel(label="arm2", joints=JOINTS, tool=[10.0, 0.0, 0.0])
    times = np.linspace(0.0, 1.0, 3)
    postures = np.radians(np.column_stack([90.0 * times, 30.0 * times]))
    path = write_animation(
        tmp_path / "motion.gif", arm, postures, times, target=arm.fk(postures[-1]), hand_path=arm.fk(postures)
    )
    with Image.open(path) as gif:
        width, height = gif.size
        gif.seek(2)
        (left, right), (top, bottom) = drawn_columns_and_rows(gif.convert("RGB"))
    # 640 pixels wide; as tall as the drawing needs plus the legend and title (the fixed camera's
    # 640 x 580 left bands above and below a flat drawing), never shorter than half the width plus them
    assert width == 640 and 0.5 * 640 + 105 <= height < 580
    # the drawing spans the width, cut on neither side
    assert left > 0 and right < width - 1 and right - left > 0.85 * width
    assert top > 0 and bottom < height - 1
