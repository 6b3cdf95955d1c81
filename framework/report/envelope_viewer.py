"""``envelope.html``: the reach envelope's boundary as a 3-D isosurface, on one self-contained offline page.

The reachable flag of the envelope's table (1 reachable, 0 not) is laid on the envelope's
grid (:func:`reach_field`), padded by one unreachable cell on every side so that the surface
closes at the box, and its 0.5 level is the reach boundary (:func:`reach_surface`): scikit-image's
marching cubes (``skimage.measure.marching_cubes``, the optional extra ``envelope``) places each
vertex halfway along a grid edge between a reachable and an unreachable target, so every vertex
lies within half a cell of the true boundary along that edge. The page (the template
:data:`TEMPLATE`, package data beside this module) draws the triangles in depth order on a
canvas, shaded by their facing and half transparent, with the body at its neutral posture
inside for scale (:func:`motionpred.framework.report.body_shape.body_shape`), and views from the
front, the side, the top and an orbit (drag). Vertices are rounded to 0.1 cm and the mesh's data
are embedded as JSON (``<script type="application/json" id="envelope-data">``); the page makes no
network request.

Without scikit-image the page is skipped with one logged line (:func:`write_envelope_page`).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.body_shape import body_shape
from motionpred.framework.report.envelope_plots import AXES, envelope_table
from motionpred.framework.report.viewer import page_template
from motionpred.framework.results.atomic import write_atomic

PAGE_FILE = "envelope.html"
TEMPLATE = "envelope_page.html"
#: Vertices are stored in units of this many cm (0.1 cm: integers in the page's JSON).
VERTEX_STEP_CM = 0.1
LOG = logging.getLogger(__name__)


def reach_field(table: pd.DataFrame) -> tuple[list[np.ndarray], np.ndarray]:
    """The reachable flag of ``table`` (from :func:`envelope_table`) on its grid.

    Returns
    -------
    axes : list of 3 ndarray, shapes (X,), (Y,), (Z,)
        cm, the grid's coordinates along x, y and z (the table's distinct values).
    field : ndarray, shape (X, Y, Z)
        1.0 where the target is reachable, 0.0 where it is not or the grid has no target.
    """
    points = table[[f"target_{name}" for name in AXES]].to_numpy(dtype=float)
    axes, cells = zip(*(np.unique(points[:, k], return_inverse=True) for k in range(3)))
    field = np.zeros(tuple(axis.size for axis in axes))
    field[cells] = table["reachable"].to_numpy(dtype=float)
    return list(axes), field


def reach_surface(axes: list[np.ndarray], field: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 0.5 level of ``field`` on the grid ``axes`` (from :func:`reach_field`), closed at the box.

    Needs scikit-image. Marching cubes runs on the grid's indices; a vertex's index along each
    axis is then mapped linearly onto the axis' coordinates between its two grid points (the padding's
    points a step beyond the ends, a step of 1 cm on an axis of one point), so a grid need not be
    uniform.

    Returns
    -------
    vertices : ndarray, shape (V, 3)
        cm.
    faces : ndarray, shape (T, 3)
        Vertex indices of each triangle; none where no target (or every grid point's
        neighbour outside the box) is reachable.
    """
    from skimage.measure import marching_cubes

    padded = np.pad(field, 1)
    if padded.max() <= 0.5:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    vertices, faces, _, _ = marching_cubes(padded, level=0.5)
    for k, axis in enumerate(axes):
        low, high = (axis[1] - axis[0], axis[-1] - axis[-2]) if axis.size > 1 else (1.0, 1.0)
        padded_axis = np.concatenate([[axis[0] - low], axis, [axis[-1] + high]])
        vertices[:, k] = np.interp(vertices[:, k], np.arange(padded_axis.size), padded_axis)
    return vertices, faces


def page_data(table: pd.DataFrame, model: KinematicModel | None = None, title: str = "") -> dict[str, Any]:
    """The page's data: the mesh (vertices in units of :data:`VERTEX_STEP_CM`, flat lists), the grid and the body.

    Parameters
    ----------
    table : DataFrame
        The envelope's table (:func:`envelope_table`): ``target_x/y/z`` (cm) and ``reachable``.
    model : KinematicModel, optional
        Its body at the neutral posture is drawn inside the surface; none without it.
    title : str
        Shown above the view.
    """
    axes, field = reach_field(table)
    vertices, faces = reach_surface(axes, field)
    data: dict[str, Any] = {
        "title": title or "Reach envelope",
        "step_cm": VERTEX_STEP_CM,
        "vertices": np.rint(vertices / VERTEX_STEP_CM).astype(int).ravel().tolist(),
        "faces": np.asarray(faces, dtype=int).ravel().tolist(),
        "counts": [int(axis.size) for axis in axes],
        "box": [[round(float(axis[0]), 2), round(float(axis[-1]), 2)] for axis in axes],
        "targets": int(len(table)),
        "reachable": int(table["reachable"].sum()),
        "body": None,
    }
    if model is not None:
        body = body_shape(model, model.neutral[None, :])
        data["body"] = {
            "points": np.round(body.points[0], 1).tolist(),
            "capsules": [[i, j, round(r, 2), colour] for i, j, r, colour in body.capsules],
            "spheres": [[i, round(r, 2), colour] for i, r, colour in body.spheres],
        }
    return data


def page(data: dict[str, Any]) -> str:
    """The page holding ``data`` (from :func:`page_data`)."""
    template = page_template(TEMPLATE)
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return template.replace("/*ENVELOPE_DATA*/", text)


def write_envelope_page(
    directory: str | Path, summary: pd.DataFrame, model: KinematicModel | None = None, title: str = ""
) -> Path | None:
    """Write ``envelope.html`` for the batch ``summary`` into ``directory`` atomically; returns its path.

    Without scikit-image (the extra ``envelope``) nothing is written: one line is logged and None returned.
    """
    try:
        import skimage.measure  # noqa: F401
    except ImportError:
        LOG.warning("%s skipped: the isosurface needs scikit-image (pip install 'motionpred[envelope]')", PAGE_FILE)
        return None
    path = Path(directory) / PAGE_FILE
    text = page(page_data(envelope_table(summary), model, title))
    write_atomic(path, lambda stream: stream.write(text))
    return path
