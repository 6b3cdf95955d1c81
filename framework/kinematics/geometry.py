"""Geometry of body landmarks over time: angles of a frame or a direction from its start, polyline lengths."""

from __future__ import annotations

import numpy as np


def rotation_angles(rotations: np.ndarray) -> np.ndarray:
    """Angle of each rotation relative to the first, rad, shape (D,).

    The angle of ``R = R_0^T R_t``: ``cos = (tr R - 1) / 2`` and ``sin`` half the norm
    of ``(R_32 - R_23, R_13 - R_31, R_21 - R_12)``, combined by ``atan2`` (exact near 0).

    Parameters
    ----------
    rotations : ndarray, shape (D, 3, 3)
        Orientations of one frame over time.
    """
    relative = np.einsum("ji,tjk->tik", rotations[0], rotations)
    skew = np.stack(
        [
            relative[:, 2, 1] - relative[:, 1, 2],
            relative[:, 0, 2] - relative[:, 2, 0],
            relative[:, 1, 0] - relative[:, 0, 1],
        ],
        axis=1,
    )
    cosine = 0.5 * (np.trace(relative, axis1=1, axis2=2) - 1.0)
    return np.arctan2(0.5 * np.linalg.norm(skew, axis=1), cosine)


def direction_angles(vectors: np.ndarray) -> np.ndarray:
    """Angle between each vector and the first, rad, shape (D,), for ``vectors`` (D, 3) (by ``atan2``)."""
    first = vectors[0]
    return np.arctan2(np.linalg.norm(np.cross(first, vectors), axis=1), vectors @ first)


def polyline_length(points: np.ndarray) -> float:
    """Length of the polyline through ``points`` (k, 3), cm."""
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
