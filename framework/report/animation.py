"""An animated GIF of the stick figure moving along the path (matplotlib's PillowWriter)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import Bbox
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.drawing import (
    BOX_ZOOM,
    PANEL_HEIGHT_SHARE,
    add_3d_axes,
    draw_postures,
    legend_handles,
    new_figure,
    posture_points,
    view_extent,
)

#: Frames of a motion's animation, evenly spaced in time.
FRAMES = 25
#: Frames per second of the GIF: the 25 frames of a 1 s movement play in 2 s.
FPS = 12
#: Width (inches) and resolution of the animation: 640 pixels wide, as tall as the motion's drawing
#: needs (:func:`frame_tightly`).
SIZE = 6.4
ANIMATION_DPI = 100
TRACE_COLOR = "#c44e52"
#: Heights (inches) of the legend below the view and of the title above it.
LEGEND_INCHES, TITLE_INCHES = 0.7, 0.35
#: The view's height is kept between these shares of its width (a flat reach, a tall one: 640 x 480 pixels).
MIN_VIEW_SHARE, MAX_VIEW_SHARE = 0.5, 0.75
#: Room left around the drawing, a share of its size.
FRAME_MARGIN = 0.03


def frame_tightly(fig: Figure, ax: Any, rounds: int = 2) -> float:
    """Fit the figure's height, the 3-D box's zoom and its place to what ``ax`` draws, at the figure's width.

    A 3-D axes draws in a square (the smaller side of its area), so a flat motion (a reach in
    front of the chest) filled the width and left bands above and below. Each of ``rounds``
    rounds draws ``fig``, measures the drawing (panes, ticks, axis labels, lines), and sets the
    view's height to the drawing's (within :data:`MIN_VIEW_SHARE` and :data:`MAX_VIEW_SHARE` of the
    width), the zoom at which it spans the width (the same equal-aspect box, larger) and the
    axes' place that centres it. (Tick labels keep their size in points while the box grows,
    hence a second round.) Returns the zoom, for :func:`~motionpred.framework.report.drawing.draw_postures`.
    ``fig`` is measured on its Agg canvas (:func:`~motionpred.framework.report.drawing.new_figure`).
    """
    canvas = fig.canvas
    if not isinstance(canvas, FigureCanvasAgg):
        raise TypeError("frame_tightly measures the drawing on an Agg canvas: make the figure with new_figure")
    width = float(fig.get_size_inches()[0])
    ranges = [float(np.diff(limits)[0]) for limits in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    zoom, view = BOX_ZOOM, float(fig.get_size_inches()[1]) - LEGEND_INCHES - TITLE_INCHES
    dpi, margin = fig.dpi, 1.0 + FRAME_MARGIN
    centre = (0.5, 0.5)  # where the axes' centre goes: a share of the width, and of the view's height
    for _ in range(rounds):
        _place(fig, width, view, centre)
        ax.set_box_aspect(ranges, zoom=zoom)
        fig.draw_without_rendering()  # lays out and projects everything, draws no pixel
        renderer = canvas.get_renderer()
        axes = (ax.xaxis, ax.yaxis, ax.zaxis)
        drawn = Bbox.union(
            [axis.get_tightbbox(renderer) for axis in axes]
            + [axis.label.get_window_extent(renderer) for axis in axes]
            + [axis.pane.get_window_extent(renderer) for axis in axes]
            + [line.get_window_extent(renderer) for line in ax.lines]
        )
        square = ax.bbox
        # The drawing's scale that spans the width, or the tallest view where the drawing is tall.
        grow = min(width * dpi / (drawn.width * margin), MAX_VIEW_SHARE * width * dpi / (drawn.height * margin))
        side = min(square.width, square.height) / dpi  # the square the 3-D axes drew in, inches
        view = float(np.clip(drawn.height * grow * margin / dpi, MIN_VIEW_SHARE * width, MAX_VIEW_SHARE * width))
        zoom *= grow * side / min(width, view)
        # The drawing grows about the square's centre: move that so that the drawing's centre is the view's.
        off_x = (0.5 * (drawn.x0 + drawn.x1) - 0.5 * (square.x0 + square.x1)) * grow / dpi
        off_y = (0.5 * (drawn.y0 + drawn.y1) - 0.5 * (square.y0 + square.y1)) * grow / dpi
        centre = (0.5 - off_x / width, 0.5 - off_y / view)
    _place(fig, width, view, centre)
    return zoom


def _place(fig: Figure, width: float, view: float, centre: tuple[float, float]) -> None:
    """Size ``fig`` to ``width`` by a view ``view`` inches high between legend and title; its axes centred at ``centre``."""
    total = view + LEGEND_INCHES + TITLE_INCHES
    fig.set_size_inches(width, total)
    bottom = (LEGEND_INCHES + (centre[1] - 0.5) * view) / total
    fig.subplots_adjust(left=centre[0] - 0.5, right=centre[0] + 0.5, bottom=bottom, top=bottom + view / total)


def write_animation(
    path: str | Path,
    model: KinematicModel,
    postures: np.ndarray,
    times: np.ndarray,
    target: Sequence[float] | np.ndarray | None = None,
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
    extent = view_extent(points, target, hand_path)
    fig = new_figure(SIZE, PANEL_HEIGHT_SHARE * SIZE + LEGEND_INCHES + TITLE_INCHES)
    handles = legend_handles(model, target is not None, hand_path is not None)
    handles.append(Line2D([], [], color=TRACE_COLOR, linewidth=1.2, label="hand so far"))
    fig.legend(handles=handles, loc="lower center", ncol=int(np.ceil(len(handles) / 2)), frameon=False, fontsize=9)
    writer = PillowWriter(fps=fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, scratch = tempfile.mkstemp(suffix=".gif", prefix=f".{path.stem}.", dir=path.parent)
    os.close(handle)
    os.chmod(scratch, 0o644)
    try:
        ax = add_3d_axes(fig, 1, 1, 1)
        draw_postures(ax, model, q[-1], target=target, path=hand_path, extent=extent, linewidth=2.5)
        zoom = frame_tightly(fig, ax)
        # The title sits in its own band above the view (the axes' own title moves with the axes).
        title = fig.text(0.5, 1.0 - 0.5 * TITLE_INCHES / fig.get_size_inches()[1], "", ha="center", va="center")
        with writer.saving(fig, scratch, dpi=ANIMATION_DPI):
            for frame in range(q.shape[0]):
                # One 3-D axes for every frame (making one costs more than drawing a frame): only its lines change.
                for line in list(ax.lines):
                    line.remove()
                draw_postures(
                    ax, model, q[frame], target=target, path=hand_path, extent=extent, linewidth=2.5, zoom=zoom
                )
                trace = points[: frame + 1, -1]
                ax.plot(trace[:, 0], trace[:, 1], trace[:, 2], color=TRACE_COLOR, linewidth=1.2, gid="trace")
                title.set_text(f"{model.label}: t = {times[frame] * duration:.2f} s")
                writer.grab_frame()
        os.replace(scratch, path)
    finally:
        Path(scratch).unlink(missing_ok=True)
    return path
