"""An animated GIF of the stick figure moving along the path (matplotlib's PillowWriter)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.lines import Line2D
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.drawing import (
    PANEL_HEIGHT_SHARE,
    add_3d_axes,
    draw_postures,
    legend_handles,
    new_figure,
    posture_points,
)

#: Frames of a motion's animation, evenly spaced in time.
FRAMES = 25
#: Frames per second of the GIF: the 25 frames of a 1 s movement play in 2 s.
FPS = 12
#: Width (inches) and resolution of the animation: 640 x 580 pixels.
SIZE = 6.4
ANIMATION_DPI = 100
TRACE_COLOR = "#c44e52"


def write_animation(
    path: str | Path,
    model: KinematicModel,
    postures: np.ndarray,
    times: np.ndarray,
    target: Sequence[float] | None = None,
    hand_path: np.ndarray | None = None,
    duration: float = 1.0,
    fps: int = FPS,
) -> Path:
    """Write a GIF of ``postures`` played in order, on fixed axes, with the path and the hand's trace so far.

    Parameters
    ----------
    path : str or Path
        The GIF to write; written to a temporary file beside it, then renamed, so
        that a reader never sees a partial file.
    model : KinematicModel
    postures : ndarray, shape (k, n)
        The frames' postures (rad; cm for prismatic joints), in time order.
    times : ndarray, shape (k,)
        Their normalized times, shown in each frame's title (as seconds of ``duration``).
    target : sequence of 3 floats, optional
        cm.
    hand_path : ndarray, shape (T, 3), optional
        The path the hand follows, cm, drawn dashed in every frame.
    duration : float
        The movement's duration, s.
    fps : int
        Frames per second of the GIF.

    Returns
    -------
    Path
    """
    path = Path(path)
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    points = posture_points(model, q)
    extent = [points.reshape(-1, 3)]
    extent += [] if target is None else [np.asarray(target, dtype=float).reshape(1, 3)]
    extent += [] if hand_path is None else [np.asarray(hand_path, dtype=float).reshape(-1, 3)]
    extent = np.concatenate(extent)
    fig = new_figure(SIZE, PANEL_HEIGHT_SHARE * SIZE + 1.0)
    handles = legend_handles(model, target is not None, hand_path is not None)
    handles.append(Line2D([], [], color=TRACE_COLOR, linewidth=1.2, label="hand so far"))
    fig.legend(handles=handles, loc="lower center", ncol=int(np.ceil(len(handles) / 2)), frameon=False, fontsize=9)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.12, top=0.94)
    writer = PillowWriter(fps=fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, scratch = tempfile.mkstemp(suffix=".gif", prefix=f".{path.stem}.", dir=path.parent)
    os.close(handle)
    os.chmod(scratch, 0o644)
    try:
        ax = add_3d_axes(fig, 1, 1, 1)
        with writer.saving(fig, scratch, dpi=ANIMATION_DPI):
            for frame in range(q.shape[0]):
                # One 3-D axes for every frame (making one costs more than drawing a frame): only its lines change.
                for line in list(ax.lines):
                    line.remove()
                draw_postures(ax, model, q[frame], target=target, path=hand_path, extent=extent, linewidth=2.5)
                trace = points[: frame + 1, -1]
                ax.plot(trace[:, 0], trace[:, 1], trace[:, 2], color=TRACE_COLOR, linewidth=1.2, gid="trace")
                ax.set_title(f"{model.label}: t = {times[frame] * duration:.2f} s", fontsize=10)
                writer.grab_frame()
        os.replace(scratch, path)
    finally:
        Path(scratch).unlink(missing_ok=True)
    return path
