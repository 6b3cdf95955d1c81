"""The plots of one run: joint trajectories, posture snapshots, the hand path (PNG) and an animation (GIF)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from motionpred.framework.model import BODY_PARTS  # noqa: E402
from motionpred.framework.report.animation import FRAMES, write_animation  # noqa: E402
from motionpred.framework.report.drawing import overlay_figure, posture_figure, save_figure  # noqa: E402
from motionpred.framework.report.viewer import VIEWER_FILE, viewer_job, write_viewer  # noqa: E402
from motionpred.framework.results.metrics import DenseTrajectory  # noqa: E402
from motionpred.framework.run.pipeline import Run  # noqa: E402

#: Snapshot instants of the seed's Figs 4.6/4.7 and 4.11/4.12.
SNAPSHOT_TIMES = (0.0, 0.25, 0.5, 0.75, 1.0)
ANIMATION_FILE = "motion.gif"


def unit_label(revolute: np.ndarray) -> str:
    """The axis unit of a group of joints: ``deg``, ``cm`` (prismatic) or ``deg, cm`` when mixed."""
    if np.all(revolute):
        return "deg"
    return "cm" if not np.any(revolute) else "deg, cm"


def joint_figure(run: Run, dense: DenseTrajectory) -> plt.Figure:
    """Joint trajectories grouped by body part (seed Figs 4.8 and 4.13): deg (cm for prismatic) against t."""
    model = run.problem.model
    groups = [part for part in BODY_PARTS + ("other",) if part in model.parts]
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.2 * len(groups)), sharex=True, squeeze=False)
    for ax, part in zip(axes[:, 0], groups):
        members = [i for i, p in enumerate(model.parts) if p == part]
        for index in members:
            values = dense.q[0][:, index]
            revolute = model.revolute[index]
            ax.plot(
                dense.times,
                np.degrees(values) if revolute else values,
                label=model.joint_names[index] + ("" if revolute else " (cm)"),
            )
        ax.set_ylabel(f"{part}\n({unit_label(model.revolute[members])})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    axes[-1, 0].set_xlabel("normalized time t")
    fig.suptitle(f"Joint trajectories: {model.label}")
    fig.tight_layout()
    return fig


def snapshot_postures(run: Run, times: Sequence[float] = SNAPSHOT_TIMES) -> np.ndarray:
    """The postures at ``times`` (normalized), shape (k, n); :data:`SNAPSHOT_TIMES` by default."""
    ctx = run.problem.context
    maps = run.plugins.trajectory.maps(ctx.q_init, ctx.q_final, np.asarray(times, dtype=float), ctx.lower, ctx.upper)
    return maps.sample(run.result.z, 0)


def path_figure(run: Run, dense: DenseTrajectory) -> plt.Figure:
    """Hand path against the target path (3 coordinates over t) and the distance at each instant (mm)."""
    problem = run.problem
    samples = problem.samples(run.result.z)
    distance = np.linalg.norm(samples.hand - problem.context.path, axis=1)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for axis, key in enumerate("xyz"):
        top.plot(dense.times, dense.path[:, axis], color=f"C{axis}", lw=3, alpha=0.35, label=f"path {key}")
        top.plot(dense.times, dense.hand[:, axis], color=f"C{axis}", lw=1, label=f"hand {key}")
    top.set_ylabel("position (cm)")
    top.legend(fontsize=7, ncol=2)
    top.grid(alpha=0.3)
    dense_distance = np.linalg.norm(dense.hand - dense.path, axis=1)
    bottom.plot(dense.times, 10 * dense_distance, color="0.6", lw=1, label="10x grid")
    bottom.plot(problem.context.times, 10 * distance, "o", ms=3, label="instants")
    bottom.axhline(10 * np.sqrt(problem.eps), color="r", ls="--", lw=1, label="sqrt(eps)")
    bottom.set_ylabel("hand to path (mm)")
    bottom.set_xlabel("normalized time t")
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
    """Write the figures, motion.gif and viewer.html into ``directory``; returns their paths.

    ``duration`` (s) turns normalized time into seconds; ``obstacles`` and ``load`` are drawn
    in the viewer (see :func:`motionpred.framework.report.viewer.viewer_job`).
    """
    directory = Path(directory)
    model = run.problem.model
    postures = snapshot_postures(run)
    titles = [f"t = {t:g}" for t in SNAPSHOT_TIMES]
    figures = {
        "joints.png": joint_figure(run, dense),
        "snapshots.png": posture_figure(model, postures, titles, target=run.target),
        "overlay.png": overlay_figure(model, postures, target=run.target, path=dense.path),
        "path.png": path_figure(run, dense),
    }
    written = []
    for name, fig in figures.items():
        save_figure(fig, directory / name)
        written.append(directory / name)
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
    job = viewer_job(
        model,
        duration * dense.times,
        dense.q[0],
        dense.q[1] / duration,
        dense.path,
        run.target,
        obstacles=obstacles,
        load=load,
    )
    written.append(write_viewer(directory / VIEWER_FILE, [job]))
    return written
