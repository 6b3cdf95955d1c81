"""3-D stick figures of a kinematic model (matplotlib, Agg canvas: no screen needed).

A posture is drawn as the chain of frame origins ``model.joint_positions(q)``
(shape (n+1, 3)) followed by the hand point ``model.fk(q)``. The segment after
joint i (from origin i to origin i+1, the displacement its DH row makes after
the joint moves) takes the colour of joint i's body part:

=========  =========
part       segment
=========  =========
torso      spine
clavicle   clavicle
shoulder   upper arm
elbow      forearm
forearm    forearm
wrist      hand
=========  =========

Axes are in cm, x forward, y to the body's left, z up, with equal scaling and
an orthographic view from the front-right (the side of the right arm, see
:data:`VIEW`); a light grey shadow of each chain on the floor of the box and a
dotted drop line from the target help to read depth. The figures are built
on :class:`matplotlib.figure.Figure` with an Agg canvas, not through pyplot, so
they never open a window and never pile up in pyplot's figure list.

Every artist drawn here carries a ``gid`` naming what it is: ``"chain"``
(one line per run of joints of the same segment kind, in chain order),
``"joints"``, ``"hand"``, ``"target"``, ``"path"`` and ``"shadow"``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence, TypedDict

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.segment_colors import SEGMENT_COLORS, segment_kinds
from motionpred.framework.results.atomic import write_atomic

if TYPE_CHECKING:
    from matplotlib.typing import ColorType, LineStyleType, MarkerType

#: Camera of the 3-D views: elevation and azimuth (deg). Azimuth -60 looks from the front (+x) right (-y),
#: closer to the right side than to the front, so that a forward reach (along x) reads across the picture;
#: the low elevation keeps a point near the camera from looking lower than it is.
VIEW = (12.0, -60.0)
DPI = 110
#: Snapshot instants (normalized time) of the seed's Figs 4.6/4.7 and 4.11/4.12.
SNAPSHOT_TIMES = (0.0, 0.25, 0.5, 0.75, 1.0)
#: zlib level of the PNGs written (1 fastest, 9 smallest).
PNG_COMPRESS_LEVEL = 1
JOINT_COLOR = "#333333"
TARGET_COLOR = "black"


class MarkerOptions(TypedDict):
    """Keyword arguments of a marker-only line (``ax.plot``, :class:`~matplotlib.lines.Line2D`)."""

    linestyle: LineStyleType
    marker: MarkerType
    markerfacecolor: ColorType
    markeredgecolor: ColorType
    markeredgewidth: float


#: The target's marker: an open black circle (on the figure and in its legend, in their own sizes).
TARGET_MARKER: MarkerOptions = {
    "linestyle": "",
    "marker": "o",
    "markerfacecolor": "none",
    "markeredgecolor": TARGET_COLOR,
    "markeredgewidth": 1.5,
}
PATH_COLOR = "#222222"
#: Shortest side of a 3-D box as a share of its longest (:func:`set_equal_limits`).
MIN_SIDE_SHARE = 0.35
#: Height of a 3-D panel as a share of its width: a reach seen from the front-right is wider than high.
PANEL_HEIGHT_SHARE = 0.75
#: mplot3d's zoom of a 3-D box in its axes.
BOX_ZOOM = 1.2
SHADOW_COLOR = "#c8c8c8"


def new_figure(width: float, height: float) -> Figure:
    """A figure on an Agg canvas (no screen, not registered with pyplot)."""
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def add_3d_axes(fig: Figure, *args: int, view: tuple[float, float] = VIEW):
    """A 3-D subplot (``fig.add_subplot(*args, projection="3d")``), orthographic, with this module's labels.

    ``view`` is the camera's (elevation, azimuth) in degrees, :data:`VIEW` by default.
    """
    ax = fig.add_subplot(*args, projection="3d", proj_type="ortho")
    ax.set_xlabel("x forward (cm)")
    ax.set_ylabel("y left (cm)")
    ax.set_zlabel("z up (cm)")
    ax.view_init(elev=view[0], azim=view[1])
    # Artists draw in the order added, by zorder: shadows, then the chains base to hand (the arm over the
    # spine, right for a view from the right), then path and target. mplot3d's own depth sort of whole
    # lines often puts the long spine in front of the arm.
    ax.computed_zorder = False
    # The y axis looks shortest from the default view: fewer ticks so that its labels do not collide.
    for axis, bins in ((ax.xaxis, 5), (ax.yaxis, 3), (ax.zaxis, 5)):
        axis.set_major_locator(MaxNLocator(nbins=bins, steps=[1, 2, 2.5, 5, 10]))
        axis.labelpad = 2
    ax.tick_params(labelsize=8, pad=0)
    return ax


def posture_points(model: KinematicModel, postures: np.ndarray) -> np.ndarray:
    """The drawn points of each posture: frame origins then the hand, shape (k, n+2, 3) cm.

    Parameters
    ----------
    postures : ndarray, shape (n,) or (k, n)
    """
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    origins = model.joint_positions(q)
    hands = model.fk(q)
    return np.concatenate([origins, hands[:, None, :]], axis=1)


def view_extent(*parts: np.ndarray | Sequence[float] | None) -> np.ndarray:
    """The points a view must hold, shape (m, 3) cm: each part (shape (..., 3)) in turn, the None ones left out."""
    return np.concatenate([np.asarray(part, dtype=float).reshape(-1, 3) for part in parts if part is not None])


def set_equal_limits(ax, points: np.ndarray, margin: float = 0.08, zoom: float = BOX_ZOOM) -> None:
    """Fit ``ax`` to all ``points`` (shape (..., 3)) with a margin, at equal scale on x, y and z.

    The box takes the shape of the points' extent (its aspect is the three ranges), so a flat
    or long motion does not sit small inside a cube; no side is shorter than
    :data:`MIN_SIDE_SHARE` of the longest.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    if points.size == 0:
        points = np.zeros((1, 3))
    low, high = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (low + high)
    half = 0.5 * (high - low) * (1.0 + 2.0 * margin)
    half = np.maximum(half, max(MIN_SIDE_SHARE * float(half.max()), 1.0))
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(half), zoom=zoom)


def draw_postures(
    ax,
    model: KinematicModel,
    postures: np.ndarray,
    target: Sequence[float] | np.ndarray | None = None,
    alphas: Sequence[float] | np.ndarray | float | None = None,
    colors: Mapping[str, str] | str | None = None,
    path: np.ndarray | None = None,
    extent: np.ndarray | None = None,
    linewidth: float = 3.0,
    show_joints: bool = True,
    shadow: bool = True,
    zoom: float = BOX_ZOOM,
) -> list:
    """Draw postures of ``model`` as stick figures on a 3-D axes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        Made with ``projection="3d"`` (e.g. by :func:`add_3d_axes`).
    model : KinematicModel
    postures : ndarray, shape (n,) or (k, n)
        Joint values (rad; cm for prismatic joints).
    target : sequence of 3 floats, optional
        A point (cm) drawn as a black ring (the hand dot sits inside it when reached).
    alphas : float or sequence of k floats, optional
        Opacity of each posture; 1 by default.
    colors : mapping or str, optional
        Colours by segment kind (``"spine"``, ``"clavicle"``, ``"upper arm"``,
        ``"forearm"``, ``"hand"``, ``"other"``) replacing those of
        :data:`SEGMENT_COLORS`, or one colour for every segment.
    path : ndarray, shape (T, 3), optional
        A hand path (cm) drawn as a dashed line.
    extent : ndarray, shape (..., 3), optional
        Points the view must hold; by default everything drawn. The axes get
        equal scaling either way.
    linewidth : float
        Width of the chain lines (points).
    show_joints : bool
        Mark the frame origins with small dots.
    shadow : bool
        Draw each chain (and the path) projected on the floor of the box in
        light grey, and a dotted drop line from the target, as depth cues.
    zoom : float
        The 3-D box's size in its square (matplotlib's ``set_box_aspect`` zoom).

    Returns
    -------
    list of Line3D
        The chain lines (gid ``"chain"``), posture by posture, base to hand;
        consecutive joints of the same segment kind share one polyline.
    """
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    count = q.shape[0]
    if alphas is None:
        alpha_of = np.ones(count)
    else:
        alpha_of = np.broadcast_to(np.asarray(alphas, dtype=float), (count,))
    palette = dict(SEGMENT_COLORS)
    if isinstance(colors, str):
        palette = {kind: colors for kind in palette}
    elif colors is not None:
        palette.update(colors)
    kinds = segment_kinds(model)
    # The hand segment (last origin to the tool point) belongs to the last joint's part.
    segment_kind = kinds + [kinds[-1]]
    points = posture_points(model, q)
    point = None if target is None else np.asarray(target, dtype=float).reshape(3)
    path = None if path is None else np.asarray(path, dtype=float).reshape(-1, 3)
    if extent is None:
        extent = view_extent(points, path, point)
    set_equal_limits(ax, extent, zoom=zoom)
    floor = ax.get_zlim()[0]
    lines = []
    for k in range(count):
        alpha = float(alpha_of[k])
        chain = points[k]
        if shadow:
            (line,) = ax.plot(
                chain[:, 0],
                chain[:, 1],
                np.full(len(chain), floor),
                color=SHADOW_COLOR,
                linewidth=0.6 * linewidth,
                alpha=alpha,
                solid_capstyle="round",
                zorder=1,
            )
            line.set_gid("shadow")
        for start, stop, kind in _runs(segment_kind):
            xyz = chain[start : stop + 1]
            (line,) = ax.plot(
                xyz[:, 0],
                xyz[:, 1],
                xyz[:, 2],
                color=palette.get(kind, palette["other"]),
                linewidth=linewidth,
                alpha=alpha,
                solid_capstyle="round",
                zorder=2,
            )
            line.set_gid("chain")
            lines.append(line)
        if show_joints:
            origins = chain[:-1]
            (dots,) = ax.plot(
                origins[:, 0],
                origins[:, 1],
                origins[:, 2],
                linestyle="",
                marker="o",
                markersize=2.5,
                color=JOINT_COLOR,
                alpha=alpha,
                zorder=2,
            )
            dots.set_gid("joints")
        (hand,) = ax.plot(
            chain[-1:, 0],
            chain[-1:, 1],
            chain[-1:, 2],
            linestyle="",
            marker="o",
            markersize=5,
            color=palette["hand"],
            markeredgecolor="black",
            markeredgewidth=0.5,
            alpha=alpha,
            zorder=2,
        )
        hand.set_gid("hand")
    if path is not None:
        (line,) = ax.plot(path[:, 0], path[:, 1], path[:, 2], linestyle="--", linewidth=1.2, color=PATH_COLOR, zorder=3)
        line.set_gid("path")
        if shadow:
            (line,) = ax.plot(
                path[:, 0],
                path[:, 1],
                np.full(len(path), floor),
                linestyle="--",
                linewidth=0.8,
                color=SHADOW_COLOR,
                zorder=1,
            )
            line.set_gid("shadow")
    if point is not None:
        (mark,) = ax.plot(
            [point[0]],
            [point[1]],
            [point[2]],
            markersize=11,
            zorder=4,
            **TARGET_MARKER,
        )
        mark.set_gid("target")
        if shadow:
            (drop,) = ax.plot(
                [point[0], point[0]],
                [point[1], point[1]],
                [floor, point[2]],
                linestyle=":",
                linewidth=0.8,
                color=SHADOW_COLOR,
                zorder=1,
            )
            drop.set_gid("shadow")
    return lines


def posture_figure(
    model: KinematicModel,
    postures: np.ndarray,
    titles: Sequence[str] | None = None,
    target: Sequence[float] | np.ndarray | None = None,
    path: np.ndarray | None = None,
    suptitle: str | None = None,
    panel_size: float = 4.8,
    view: tuple[float, float] = VIEW,
) -> Figure:
    """Postures side by side, one 3-D subplot each, on common axis limits.

    Parameters
    ----------
    model : KinematicModel
    postures : ndarray, shape (n,) or (k, n)
    titles : sequence of k str, optional
    target : sequence of 3 floats, optional
        Drawn in every panel.
    path : ndarray, shape (T, 3), optional
        A hand path drawn in every panel.
    suptitle : str, optional
        The figure's title; the model's label by default.
    panel_size : float
        Width and height of one panel, inches.
    view : (float, float)
        Camera elevation and azimuth, deg.

    Returns
    -------
    Figure
        With k axes, in the order of ``postures``.
    """
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    count = q.shape[0]
    if titles is not None and len(titles) != count:
        raise ValueError(f"titles must give one title per posture ({count}); got {len(titles)}")
    extent = view_extent(posture_points(model, q), target, path)
    fig = new_figure(panel_size * count, PANEL_HEIGHT_SHARE * panel_size + 1.0)
    for k in range(count):
        ax = add_3d_axes(fig, 1, count, k + 1, view=view)
        draw_postures(ax, model, q[k], target=target, path=path, extent=extent)
        if titles is not None:
            ax.set_title(titles[k])
    _finish(fig, model, suptitle, target is not None, path is not None)
    return fig


def overlay_figure(
    model: KinematicModel,
    postures: np.ndarray,
    target: Sequence[float] | np.ndarray | None = None,
    path: np.ndarray | None = None,
    title: str | None = None,
    min_alpha: float = 0.2,
    size: float = 6.0,
    view: tuple[float, float] = VIEW,
) -> Figure:
    """All postures on one 3-D axes, the later ones more opaque (e.g. snapshots of a motion).

    Parameters
    ----------
    model : KinematicModel
    postures : ndarray, shape (n,) or (k, n)
        In time order; opacity rises linearly from ``min_alpha`` to 1.
    target : sequence of 3 floats, optional
    path : ndarray, shape (T, 3), optional
        The hand path, drawn as a dashed line.
    title : str, optional
        The figure's title; the model's label by default.
    min_alpha : float
        Opacity of the first posture.
    size : float
        Width and height of the figure, inches.
    view : (float, float)
        Camera elevation and azimuth, deg.

    Returns
    -------
    Figure
        With one axes.
    """
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    alphas = np.linspace(min_alpha, 1.0, q.shape[0]) if q.shape[0] > 1 else np.ones(1)
    fig = new_figure(size, PANEL_HEIGHT_SHARE * size + 1.0)
    ax = add_3d_axes(fig, 1, 1, 1, view=view)
    draw_postures(ax, model, q, target=target, path=path, alphas=alphas)
    _finish(fig, model, title, target is not None, path is not None)
    return fig


def fixed_margins(
    fig: Figure, left: float, right: float, top: float, bottom: float, hspace: float = 0.2, wspace: float = 0.2
) -> None:
    """Margins in inches (``tight_layout`` measures every label first, most of a small figure's cost)."""
    width, height = fig.get_figwidth(), fig.get_figheight()
    fig.subplots_adjust(
        left=left / width,
        right=1.0 - right / width,
        top=1.0 - top / height,
        bottom=bottom / height,
        hspace=hspace,
        wspace=wspace,
    )


def save_figure(fig: Figure, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` as a PNG atomically (parent folders made) and close it; returns the path.

    zlib level :data:`PNG_COMPRESS_LEVEL`, not PIL's 6: a report's figures encode in about half
    the time for files about a tenth larger.
    """
    path = Path(path)
    options = {"compress_level": PNG_COMPRESS_LEVEL}
    write_atomic(path, lambda stream: fig.savefig(stream, dpi=dpi, format="png", pil_kwargs=options), mode="wb")
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close(fig)
    return path


def save_png_and_svg(fig: Figure, path: str | Path, dpi: int = DPI) -> list[Path]:
    """Write ``fig`` as a PNG at ``path`` and as an SVG beside it (same stem), atomically, and close it."""
    svg = Path(path).with_suffix(".svg")
    write_atomic(svg, lambda stream: fig.savefig(stream, format="svg"), mode="wb")
    return [save_figure(fig, path, dpi=dpi), svg]


def part_legend_handles(model: KinematicModel) -> list[Line2D]:
    """Legend entries for the segment kinds the model has, in chain order."""
    seen: list[str] = []
    for kind in segment_kinds(model):
        if kind not in seen:
            seen.append(kind)
    return [Line2D([], [], color=SEGMENT_COLORS[kind], linewidth=3, label=kind) for kind in seen]


def legend_handles(model: KinematicModel, target: bool, path: bool) -> list[Line2D]:
    """Legend entries for the model's segment kinds and, where drawn, the target and the hand path."""
    handles = part_legend_handles(model)
    if target:
        handles.append(Line2D([], [], markersize=9, label="target", **TARGET_MARKER))
    if path:
        handles.append(Line2D([], [], linestyle="--", color=PATH_COLOR, label="hand path"))
    return handles


def _finish(fig: Figure, model: KinematicModel, title: str | None, target: bool, path: bool) -> None:
    handles = legend_handles(model, target, path)
    width_in = fig.get_figwidth()
    ncol = len(handles) if width_in >= 1.3 * len(handles) else int(np.ceil(len(handles) / 2))
    fig.legend(handles=handles, loc="lower center", ncol=ncol, frameon=False, fontsize=9)
    fig.suptitle(title if title is not None else model.label)
    height = fig.get_figheight()
    rows = 1 if ncol == len(handles) else 2
    fig.subplots_adjust(
        left=0.02, right=0.98, bottom=(0.15 + 0.2 * rows) / height, top=1.0 - 0.75 / height, wspace=0.05
    )


def _runs(kinds: Sequence[str]) -> list[tuple[int, int, str]]:
    """Maximal runs of equal kinds as (first segment, last segment + 1, kind): segment i joins points i, i+1."""
    runs = []
    start = 0
    for i in range(1, len(kinds) + 1):
        if i == len(kinds) or kinds[i] != kinds[start]:
            runs.append((start, i, kinds[start]))
            start = i
    return runs
