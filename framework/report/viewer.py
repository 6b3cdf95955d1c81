"""``viewer.html``: one self-contained page that plays a motion in 3-D, offline.

The page (the template :data:`TEMPLATE`, package data beside this module) is a
small hand-written canvas renderer: an orthographic view draws a capsule as a
thick line with round caps and a sphere as a disc, exactly, in depth order, so
the page needs no WebGL and no library. The motion's data are embedded in the
page as JSON (``<script type="application/json" id="motion-data">``): one job for
a run, or several for a sweep (:func:`write_sweep_viewer`), between which the
page switches. It makes no network request.

The data of one job (:func:`viewer_job`): the body of :mod:`motionpred.framework.report.body_shape`
at up to :data:`MAX_FRAMES` instants, the hand path and the target, optional
obstacles and a load at the hand, the joint trajectories with their limits and
the hand speed, all against time in seconds.
"""

from __future__ import annotations

import html
import json
import math
import re
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.body_shape import body_shape
from motionpred.framework.report.profiles import hand_speed, peak
from motionpred.framework.results.aggregate import job_folders
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.scene.obstacles import checked_load, checked_obstacles

VIEWER_FILE = "viewer.html"
TEMPLATE = "viewer_page.html"
#: The 3-D drawing of the viewer and the envelope's page, spliced into both.
DRAWING_SCRIPT = "drawing3d.js"
#: Most frames of the body the page holds (the curves keep every sample).
MAX_FRAMES = 121
#: Most jobs a sweep's page holds.
MAX_SWEEP_JOBS = 60
#: Most frames of the body, and most samples of each curve and of the path, a job keeps on a sweep's page.
SWEEP_FRAMES = 41
SWEEP_SAMPLES = 101
_DATA = re.compile(r'<script type="application/json" id="motion-data">(.*?)</script>', re.S)


def viewer_job(
    model: KinematicModel,
    seconds: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    path: np.ndarray,
    target: Sequence[float] | np.ndarray,
    title: str | None = None,
    obstacles: Mapping[str, Any] | None = None,
    load: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The data of one motion for the page.

    Parameters
    ----------
    model : KinematicModel
    seconds : ndarray, shape (D,)
        Sample times, s (``duration`` times the normalized time).
    q, dq : ndarray, shape (D, n)
        Joint positions (rad; cm for prismatic joints) and their derivatives per second.
    path : ndarray, shape (D, 3)
        The path the hand follows, cm.
    target : sequence of 3 floats
        cm.
    title : str, optional
        Shown above the view; the model's label by default.
    obstacles : mapping, optional
        Lists under the keys of :data:`~motionpred.framework.scene.obstacles.OBSTACLE_FIELDS` (cm; a box's ``rotation``, a 3x3 matrix whose
        columns are its axes, is optional; a half-space holds the points x with ``normal . x <= offset``).
    load : mapping, optional
        A load at the hand: ``mass_kg`` and/or ``force_n`` (3 numbers), and an optional ``label``.

    Returns
    -------
    dict
        JSON-ready.
    """
    seconds = np.asarray(seconds, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    frames = spread(len(seconds), MAX_FRAMES)
    body = body_shape(model, q[frames])
    speed = hand_speed(model, q, dq)
    speed_peak = peak(seconds, speed)
    joints = []
    for index, name in enumerate(model.joint_names):
        revolute = bool(model.revolute[index])
        scale = 180.0 / np.pi if revolute else 1.0
        joints.append(
            {
                "name": name,
                "part": model.parts[index],
                "unit": "deg" if revolute else "cm",
                "values": _rounded(scale * q[:, index], 3),
                "lower": _finite(scale * model.lower[index]),
                "upper": _finite(scale * model.upper[index]),
            }
        )
    return {
        "title": title if title is not None else model.label,
        "frame_seconds": _rounded(seconds[frames], 4),
        "points": _rounded(body.points, 2),
        "capsules": [[i, j, round(r, 2), colour] for i, j, r, colour in body.capsules],
        "spheres": [[i, round(r, 2), colour] for i, r, colour in body.spheres],
        "hand": body.hand,
        "path": _rounded(np.asarray(path, dtype=float), 2),
        "target": _rounded(np.asarray(target, dtype=float).reshape(3), 3),
        "seconds": _rounded(seconds, 4),
        "joints": joints,
        "hand_speed": _rounded(speed, 3),
        "hand_speed_peak": {"time": round(speed_peak.time, 4), "value": round(speed_peak.value, 3)},
        "obstacles": checked_obstacles(obstacles),
        "load": checked_load(load),
    }


def spread(count: int, most: int) -> np.ndarray:
    """At most about ``most`` indices into ``count`` samples, evenly spaced, the first and the last among them."""
    step = max(1, math.ceil((count - 1) / (most - 1)))
    return np.unique(np.append(np.arange(0, count, step), count - 1))


def thinned(job: Mapping[str, Any], frames: int = SWEEP_FRAMES, samples: int = SWEEP_SAMPLES) -> dict[str, Any]:
    """``job`` (from :func:`viewer_job`) with at most about ``frames`` body frames and ``samples`` curve samples.

    A sweep's page holds many jobs; this keeps each to about a quarter of a run's page. The kept
    frames and samples are the job's own (evenly spaced, the first and the last kept), the body's
    points rounded to 0.1 cm and the joint values to 0.01; the hand speed's peak stays the one
    refined on every sample.
    """
    kept_frames = spread(len(job["frame_seconds"]), frames)
    kept = spread(len(job["seconds"]), samples)
    kept_path = spread(len(job["path"]), samples)
    return {
        **job,
        "frame_seconds": [job["frame_seconds"][k] for k in kept_frames],
        "points": _rounded(np.asarray(job["points"])[kept_frames], 1),
        "path": [job["path"][k] for k in kept_path],
        "seconds": [job["seconds"][k] for k in kept],
        "joints": [{**joint, "values": _rounded(np.asarray(joint["values"])[kept], 2)} for joint in job["joints"]],
        "hand_speed": [job["hand_speed"][k] for k in kept],
    }


def page_template(name: str) -> str:
    """The page template ``name`` (package data beside this module) with the 3-D drawing the pages share
    (``drawing3d.js``) in its place, ``/*DRAWING_3D*/``."""
    folder = resources.files("motionpred.framework.report")
    drawing = folder.joinpath(DRAWING_SCRIPT).read_text(encoding="utf-8")
    return folder.joinpath(name).read_text(encoding="utf-8").replace("/*DRAWING_3D*/", drawing)


def page(jobs: Sequence[Mapping[str, Any]]) -> str:
    """The page holding ``jobs`` (each from :func:`viewer_job`, with a ``name`` for a sweep's menu)."""
    template = page_template(TEMPLATE)
    data = json.dumps({"jobs": list(jobs)}, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return template.replace("/*MOTION_DATA*/", data)


def write_viewer(path: str | Path, jobs: Sequence[Mapping[str, Any]]) -> Path:
    """Write the page of ``jobs`` to ``path`` atomically; returns the path."""
    path = Path(path)
    text = page(jobs)
    write_atomic(path, lambda stream: stream.write(text))
    return path


def read_jobs(path: str | Path) -> list[dict[str, Any]]:
    """The jobs embedded in a ``viewer.html``; a file that holds none raises a UserError."""
    path = Path(path)
    match = _DATA.search(path.read_text(encoding="utf-8"))
    if match is None:
        raise UserError(f"{path}: not a motionpred viewer page (no motion data in it)")
    return json.loads(match.group(1).replace("<\\/", "</"))["jobs"]


def sweep_viewer_jobs(sweep_dir: str | Path) -> list[Path]:
    """The job folders of a sweep that hold a ``viewer.html``, in folder order."""
    return [folder for folder in job_folders(Path(sweep_dir)) if (folder / VIEWER_FILE).is_file()]


def write_sweep_viewer(sweep_dir: str | Path) -> Path:
    """One page for a sweep folder that switches between its jobs, or overlays several; returns its path.

    The jobs are those of :func:`sweep_viewer_jobs`, the first :data:`MAX_SWEEP_JOBS` of them, each
    :func:`thinned` to :data:`SWEEP_FRAMES` frames and named by its folder and its overrides.
    """
    sweep_dir = Path(sweep_dir)
    folders = sweep_viewer_jobs(sweep_dir)
    if not folders:
        raise UserError(
            f"{sweep_dir}: neither a run folder with a {VIEWER_FILE} nor a sweep folder with jobs that have one "
            "(run with plots=true)"
        )
    jobs: list[dict[str, Any]] = []
    for folder in folders[:MAX_SWEEP_JOBS]:
        overrides = _overrides(folder)
        name = folder.name + (": " + " ".join(overrides) if overrides else "")
        jobs.extend({**thinned(job), "name": name} for job in read_jobs(folder / VIEWER_FILE))
    return write_viewer(sweep_dir / VIEWER_FILE, jobs)


def viewer_embed(name: str) -> str:
    """The HTML with which a sweep's report embeds its viewer page ``name`` (an iframe) and links it."""
    source = html.escape(name)
    return (
        f"<h2>Interactive viewer</h2><p>Every job's motion in 3-D (play, time slider, views): pick a job, or tick "
        f'several under "Overlay" to draw them at once. <a href="{source}">Open {source} on its own page</a>.</p>'
        f'<iframe id="viewer" src="{source}" title="interactive viewer of the jobs" '
        'style="width:1280px;height:1000px;border:1px solid #ddd"></iframe>'
    )


def _overrides(folder: Path) -> list[str]:
    """A job's command-line overrides as Hydra recorded them (``.hydra/overrides.yaml``)."""
    import yaml

    listed = yaml.safe_load((folder / ".hydra" / "overrides.yaml").read_text(encoding="utf-8"))
    return [str(item) for item in listed or []]


def _rounded(values: np.ndarray, digits: int) -> list:
    return np.round(np.asarray(values, dtype=float), digits).tolist()


def _finite(value: float) -> float | None:
    return round(float(value), 3) if np.isfinite(value) else None
