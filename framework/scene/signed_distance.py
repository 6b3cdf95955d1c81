"""Signed distances from points to solid shapes, with their gradients (cm; negative inside the shape).

Every function takes points ``p`` of shape (..., 3) and returns the signed distance (...,) and its
gradient with respect to the points (..., 3), a unit vector wherever the distance is differentiable:

* a sphere (centre ``c``, radius ``R``): ``|p - c| - R``;
* a capsule (the points within ``R`` of the segment ``a b``): ``|p - c(p)| - R`` with ``c(p)`` the
  segment's point nearest ``p``; also the gradients with respect to ``a`` and ``b``, for a capsule that
  moves (the body's own segments). ``c(p)`` is unique, so the distance is differentiable wherever
  ``p`` is off the segment, and by the envelope theorem its gradient in ``a`` is ``-(1 - s) n`` and in
  ``b`` ``-s n`` (``s`` the nearest point's place on the segment, ``n`` the unit normal);
* a box (centre, edge lengths, axes as the columns of a rotation): the exact Euclidean distance
  outside, minus the distance to the nearest face inside; differentiable outside and off the
  inner medial planes;
* a half-space ``{x : normal . x <= offset}``: ``(normal . p - offset) / |normal|``.
"""

from __future__ import annotations

import numpy as np


def sphere_distance(p: np.ndarray, center: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (...,) cm and gradient (..., 3) of points ``p`` (..., 3) to a sphere."""
    offset = p - np.asarray(center, dtype=float)
    length = np.linalg.norm(offset, axis=-1)
    return length - radius, offset / np.where(length > 0.0, length, 1.0)[..., None]


def half_space_distance(p: np.ndarray, normal: np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (...,) cm and gradient (..., 3) of points ``p`` (..., 3) to ``{x : normal . x <= offset}``."""
    normal = np.asarray(normal, dtype=float)
    size = float(np.linalg.norm(normal))
    unit = normal / size
    return p @ unit - offset / size, np.broadcast_to(unit, p.shape)


def box_distance(
    p: np.ndarray, center: np.ndarray, size: np.ndarray, rotation: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (...,) cm and gradient (..., 3) of points ``p`` (..., 3) to a box.

    Parameters
    ----------
    p : ndarray, shape (..., 3)
    center : ndarray, shape (3,)
    size : ndarray, shape (3,)
        Edge lengths along the box's axes, cm.
    rotation : ndarray, shape (3, 3), optional
        The box's axes as columns (identity: aligned with the base frame).
    """
    axes = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    local = (p - np.asarray(center, dtype=float)) @ axes
    excess = np.abs(local) - 0.5 * np.asarray(size, dtype=float)
    sign = np.where(local < 0.0, -1.0, 1.0)
    outside = np.maximum(excess, 0.0)
    out_length = np.linalg.norm(outside, axis=-1)
    deepest = np.argmax(excess, axis=-1)
    inside = np.take_along_axis(excess, deepest[..., None], axis=-1)[..., 0]
    is_out = out_length > 0.0
    grad_out = sign * outside / np.where(is_out, out_length, 1.0)[..., None]
    grad_in = sign * (np.arange(3) == deepest[..., None])
    grad_local = np.where(is_out[..., None], grad_out, grad_in)
    return np.where(is_out, out_length, inside), grad_local @ axes.T


def capsule_distance(
    p: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Signed distance of points to a capsule and its gradients with respect to the points and the segment's ends.

    Parameters
    ----------
    p : ndarray, shape (..., 3)
    a, b : ndarray, shape (..., 3) or (3,)
        The segment's ends (broadcast against ``p``), cm.
    radius : float
        cm.

    Returns
    -------
    distance : ndarray, shape (...,)
    grad_p, grad_a, grad_b : ndarray, shape (..., 3)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = b - a
    length2 = np.sum(axis * axis, axis=-1)
    along = np.sum((p - a) * axis, axis=-1) / np.where(length2 > 0.0, length2, 1.0)
    s = np.clip(along, 0.0, 1.0)
    offset = p - (a + s[..., None] * axis)
    length = np.linalg.norm(offset, axis=-1)
    normal = offset / np.where(length > 0.0, length, 1.0)[..., None]
    return length - radius, normal, -(1.0 - s)[..., None] * normal, -s[..., None] * normal
