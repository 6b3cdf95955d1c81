"""The plots of one run: joint trajectories and velocities, posture snapshots, the hand path (PNG and SVG),
an animation (GIF) and the interactive viewer (HTML).

Time is in seconds everywhere: normalized time t in [0, 1] times the movement's ``duration``.
Every joint has a colour of its own (:func:`joint_colors`), the same in every figure.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colormaps  # noqa: E402
from motionpred.framework.model import BODY_PARTS, KinematicModel  # noqa: E402
from motionpred.framework.report.animation import FRAMES, write_animation  # noqa: E402
from motionpred.framework.report.drawing import (  # noqa: E402
    SNAPSHOT_TIMES,
    overlay_figure,
    posture_figure,
    save_png_and_svg,
)
from motionpred.framework.report.profiles import hand_speed, joint_velocities, peak  # noqa: E402
from motionpred.framework.report.viewer import VIEWER_FILE, viewer_job, write_viewer  # noqa: E402
from motionpred.framework.results.metrics import DenseTrajectory  # noqa: E402
from motionpred.framework.run_record import Run  # noqa: E402

ANIMATION_FILE = "motion.gif"
#: The figures written as PNG and SVG, by file stem.
FIGURES = ("joints", "velocities", "snapshots", "overlay", "path")
#: Colour of the region beyond a joint's limits.
LIMIT_COLOR = "#d62728"
PEAK_COLOR = "#c44e52"
TIME_LABEL = "time (s)"


def unit_label(revolute: np.ndarray) -> str:
    """The axis unit of a group of joints: ``deg``, ``cm`` (prismatic) or ``deg, cm`` when mixed."""
    if np.all(revolute):
        return "deg"
    return "cm" if not np.any(revolute) else "deg, cm"


def joint_colors(count: int) -> list[tuple[float, float, float, float]]:
    """``count`` distinct colours: tab10, the darkest then the middle shades of tab20b's five hues, the light
    hues of tab20, then samples of turbo."""
    tab20b = _listed_colors("tab20b")
    palette = _listed_colors("tab10") + tab20b[0::4] + tab20b[2::4] + _listed_colors("tab20")[1::2]
    if count > len(palette):
        palette += [colormaps["turbo"](x) for x in np.linspace(0.0, 1.0, count - len(palette))]
    return [matplotlib.colors.to_rgba(colour) for colour in palette[:count]]


def _listed_colors(name: str) -> list[tuple[float, float, float, float]]:
    """The colours of matplotlib's listed colormap ``name`` (``tab10``, ...) in order, RGBA (an integer picks
    a colormap's colour by its index)."""
    colormap = colormaps[name]
    return [colormap(index) for index in range(colormap.N)]


#: The panels of the velocity figure: a name and the body parts whose joints it draws.
VELOCITY_PANELS = (
    ("trunk", ("torso",)),
    ("shoulder girdle, shoulder", ("clavicle", "shoulder")),
    ("elbow, forearm, wrist", ("elbow", "forearm", "wrist")),
    ("other", ("other",)),
)


def part_groups(model: KinematicModel) -> list[tuple[str, list[int]]]:
    """The model's body parts in body order, each with its joints' indices."""
    parts = [part for part in BODY_PARTS + ("other",) if part in model.parts]
    return [(part, [i for i, p in enumerate(model.parts) if p == part]) for part in parts]


def velocity_groups(model: KinematicModel) -> list[tuple[str, list[int]]]:
    """The panels of :data:`VELOCITY_PANELS` that the model has joints for, each with its joints' indices."""
    groups = [(name, [i for i, p in enumerate(model.parts) if p in parts]) for name, parts in VELOCITY_PANELS]
    return [(name, members) for name, members in groups if members]


def joint_figure(model: KinematicModel, seconds: np.ndarray, q: np.ndarray, columns: int = 3) -> plt.Figure:
    """One panel per joint (deg; cm for prismatic joints) against time, the region beyond its limits shaded.

    Parameters
    ----------
    model : KinematicModel
    seconds : ndarray, shape (D,)
        s.
    q : ndarray, shape (D, n)
        rad; cm for prismatic joints.
    columns : int
        Panels per row.

    Returns
    -------
    Figure
        Joint i's curve has gid ``"joint"`` and label its name; the shaded limit regions have gid ``"limit"``.
    """
    n = model.dof
    rows = int(np.ceil(n / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 1.9 * rows + 0.8), sharex=True, squeeze=False)
    colours = joint_colors(n)
    order = [i for _, members in part_groups(model) for i in members]
    for ax, index in zip(axes.flat, order):
        revolute = bool(model.revolute[index])
        scale = 180.0 / np.pi if revolute else 1.0
        values = scale * q[:, index]
        lower, upper = scale * model.lower[index], scale * model.upper[index]
        ax.plot(seconds, values, color=colours[index], linewidth=1.8, gid="joint", label=model.joint_names[index])
        span = [values.min(), values.max()] + [v for v in (lower, upper) if np.isfinite(v)]
        low, high = min(span), max(span)
        pad = 0.12 * max(high - low, 1.0)
        ax.set_ylim(low - pad, high + pad)
        if np.isfinite(upper):
            ax.axhspan(upper, high + pad, color=LIMIT_COLOR, alpha=0.15, linewidth=0, gid="limit")
        if np.isfinite(lower):
            ax.axhspan(low - pad, lower, color=LIMIT_COLOR, alpha=0.15, linewidth=0, gid="limit")
        ax.set_title(f"{model.parts[index]}: {model.joint_names[index]}", fontsize=9, color=colours[index])
        ax.set_ylabel("deg" if revolute else "cm", fontsize=8)
        ax.tick_params(labelsize=8)
        ax.grid(alpha=0.3)
        ax.set_xlim(seconds[0], seconds[-1])
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for k, ax in enumerate(axes.flat[:n]):
        if k + columns >= n:  # no panel below: this one shows the time axis
            ax.xaxis.set_tick_params(labelbottom=True)
            ax.set_xlabel(TIME_LABEL)
    fig.suptitle(f"Joint trajectories: {model.label} (shaded: beyond the joint's limits)")
    # Fixed margins (inches): tight_layout costs seconds on 21 panels.
    height = fig.get_figheight()
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.55 / height, top=1.0 - 0.55 / height, hspace=0.45, wspace=0.22)
    return fig


def velocity_figure(model: KinematicModel, seconds: np.ndarray, q: np.ndarray, dq: np.ndarray) -> plt.Figure:
    """The hand's speed (cm/s) and the joint velocities (deg/s; cm/s for prismatic joints), peaks marked.

    Parameters
    ----------
    model : KinematicModel
    seconds : ndarray, shape (D,)
        s.
    q, dq : ndarray, shape (D, n)
        Joint positions (rad; cm) and their derivatives per second.

    Returns
    -------
    Figure
        The hand speed (gid ``"hand speed"``), one curve per joint (gid ``"joint velocity"``), one peak
        marker per curve (gid ``"peak"``, at the largest absolute value, refined by :func:`peak`).
    """
    groups = velocity_groups(model)
    fig, axes = plt.subplots(len(groups) + 1, 1, figsize=(11, 2.4 * (len(groups) + 1) + 0.6), sharex=True)
    speed = hand_speed(model, q, dq)
    top = peak(seconds, speed)
    axes[0].plot(seconds, speed, color=PEAK_COLOR, linewidth=2, gid="hand speed", label="hand")
    axes[0].plot([top.time], [top.value], "v", color="black", markersize=7, gid="peak")
    axes[0].annotate(
        f"peak {top.value:.1f} cm/s at {top.time:.3f} s",
        (top.time, top.value),
        xytext=(8, -4),
        textcoords="offset points",
        fontsize=8,
        va="top",
    )
    axes[0].set_ylabel("hand speed\n(cm/s)")
    axes[0].set_ylim(0.0, 1.15 * max(top.value, 1e-9))
    velocities = joint_velocities(model, dq)
    colours = joint_colors(model.dof)
    for ax, (part, members) in zip(axes[1:], groups):
        for index in members:
            curve = velocities[:, index]
            ax.plot(
                seconds,
                curve,
                color=colours[index],
                linewidth=1.5,
                gid="joint velocity",
                label=model.joint_names[index],
            )
            best = peak(seconds, curve)
            sign = np.sign(np.interp(best.time, seconds, curve)) or 1.0
            ax.plot([best.time], [sign * best.value], "o", color=colours[index], markersize=4, gid="peak")
        units = "/s, ".join(unit_label(model.revolute[members]).split(", ")) + "/s"
        ax.set_ylabel(f"{part}\n({units})")
        ax.axhline(0.0, color="0.6", linewidth=0.8)
        ax.legend(
            fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, ncol=1 if len(members) <= 8 else 2
        )
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.set_xlim(seconds[0], seconds[-1])
    axes[-1].set_xlabel(TIME_LABEL)
    fig.suptitle(f"Hand speed and joint velocities: {model.label} (markers: peaks)")
    fig.tight_layout()
    return fig


def snapshot_postures(run: Run, times: Sequence[float] | np.ndarray = SNAPSHOT_TIMES) -> np.ndarray:
    """The postures at ``times`` (normalized), shape (k, n); :data:`SNAPSHOT_TIMES` by default."""
    ctx = run.problem.context
    maps = run.plugins.trajectory.maps(ctx.q_init, ctx.q_final, np.asarray(times, dtype=float), ctx.lower, ctx.upper)
    return maps.sample(run.result.z, 0)


def path_figure(run: Run, dense: DenseTrajectory, duration: float = 1.0) -> plt.Figure:
    """Hand path against the target path (3 coordinates over time, s) and the distance at each instant (mm)."""
    problem = run.problem
    samples = problem.samples(run.result.z)
    distance = np.linalg.norm(samples.hand - problem.context.path, axis=1)
    seconds = duration * dense.times
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for axis, key in enumerate("xyz"):
        top.plot(seconds, dense.path[:, axis], color=f"C{axis}", lw=3, alpha=0.35, label=f"path {key}")
        top.plot(seconds, dense.hand[:, axis], color=f"C{axis}", lw=1, label=f"hand {key}")
    top.set_ylabel("position (cm)")
    top.legend(fontsize=7, ncol=2)
    top.grid(alpha=0.3)
    dense_distance = np.linalg.norm(dense.hand - dense.path, axis=1)
    bottom.plot(seconds, 10 * dense_distance, color="0.6", lw=1, label="10x grid")
    bottom.plot(duration * problem.context.times, 10 * distance, "o", ms=3, label="instants")
    bottom.axhline(10 * np.sqrt(problem.eps), color="r", ls="--", lw=1, label="sqrt(eps)")
    bottom.set_ylabel("hand to path (mm)")
    bottom.set_xlabel(TIME_LABEL)
    bottom.legend(fontsize=7)
    bottom.grid(alpha=0.3)
    fig.suptitle("Hand path")
    fig.tight_layout()
    return fig


def write_motion_plots(
    directory: Path,
    run: Run,
    dense: DenseTrajectory,
    duration: float = 1.0,
    obstacles: Mapping[str, Any] | None = None,
    load: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Write the :data:`FIGURES` (PNG and SVG), motion.gif and viewer.html into ``directory``; returns their paths.

    ``duration`` (s) turns normalized time into seconds; ``obstacles`` and ``load`` are drawn
    in the viewer (see :func:`motionpred.framework.report.viewer.viewer_job`).
    """
    directory = Path(directory)
    model = run.problem.model
    postures = snapshot_postures(run)
    seconds = duration * dense.times
    velocity = dense.q[1] / duration
    titles = [f"t = {duration * t:.2f} s" for t in SNAPSHOT_TIMES]
    figures = {
        "joints": joint_figure(model, seconds, dense.q[0]),
        "velocities": velocity_figure(model, seconds, dense.q[0], velocity),
        "snapshots": posture_figure(model, postures, titles, target=run.target, path=dense.path),
        "overlay": overlay_figure(model, postures, target=run.target, path=dense.path),
        "path": path_figure(run, dense, duration),
    }
    written = []
    for name, fig in figures.items():
        written += save_png_and_svg(fig, directory / f"{name}.png")
    frame_times = np.linspace(0.0, 1.0, FRAMES)
    written.append(
        write_animation(
            directory / ANIMATION_FILE,
            model,
            snapshot_postures(run, frame_times),
            frame_times,
            target=run.target,
            hand_path=dense.path,
            duration=duration,
        )
    )
    target = ", ".join(f"{v:.1f}" for v in run.target)
    job = viewer_job(
        model,
        seconds,
        dense.q[0],
        velocity,
        dense.path,
        run.target,
        title=f"{model.label}: reach to ({target}) cm in {duration:g} s",
        obstacles=obstacles,
        load=load,
    )
    written.append(write_viewer(directory / VIEWER_FILE, [job]))
    return written
