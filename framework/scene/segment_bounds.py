"""Lower bounds of the distance from a segment to a solid, to skip the pairs far from each other (cm).

For segments ``a b`` given as arrays (..., 3); each function returns (...,), never more than the
smallest signed distance of a point of the segment to the solid:

* to a segment (a capsule's axis): the exact distance between the two segments (and where it is);
* to a half-space: the smaller of its ends' distances (exact: the segment is convex);
* to a box: the largest over the box's three axes of the gap between the segment's and the box's
  extents along that axis (the box lies within each of its slabs), or minus the box's smallest
  half-edge where the extents overlap on every axis (no point of the box is deeper than that).
"""

from __future__ import annotations

import numpy as np

#: Squared lengths below this (cm^2) count as a point.
DEGENERATE = 1e-12


def segment_segment_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The distance between segments ``a b`` and ``c d`` (each end (..., 3), broadcast), cm (Ericson 2005, 5.1.9)."""
    return segment_segment_closest(a, b, c, d)[0]


def segment_segment_closest(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The distance between segments ``a b`` and ``c d`` (each end (..., 3), broadcast), cm, and the place
    s in [0, 1] (...,) of a closest point on ``a b``, ``a + s (b - a)`` (Ericson 2005, 5.1.9)."""
    d1, d2, r = b - a, d - c, a - c
    length1, length2 = np.sum(d1 * d1, axis=-1), np.sum(d2 * d2, axis=-1)
    f, cross = np.sum(d2 * r, axis=-1), np.sum(d1 * d2, axis=-1)
    e = np.sum(d1 * r, axis=-1)
    safe1 = np.where(length1 > DEGENERATE, length1, 1.0)
    safe2 = np.where(length2 > DEGENERATE, length2, 1.0)
    denominator = length1 * length2 - cross * cross
    s = np.where(
        denominator > DEGENERATE,
        np.clip((cross * f - e * length2) / np.where(denominator > DEGENERATE, denominator, 1.0), 0.0, 1.0),
        0.0,
    )
    t = (cross * s + f) / safe2
    s = np.where(t < 0.0, np.clip(-e / safe1, 0.0, 1.0), np.where(t > 1.0, np.clip((cross - e) / safe1, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    point2, point1 = length2 <= DEGENERATE, length1 <= DEGENERATE  # a segment that is a point
    s, t = np.where(point2, np.clip(-e / safe1, 0.0, 1.0), s), np.where(point2, 0.0, t)
    s, t = np.where(point1, 0.0, s), np.where(point1, np.clip(f / safe2, 0.0, 1.0), t)
    gap = (a + s[..., None] * d1) - (c + t[..., None] * d2)
    return np.linalg.norm(gap, axis=-1), s


def segment_half_space_distance(a: np.ndarray, b: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """The smallest signed distance of segment ``a b`` to ``{x : normal . x <= offset}``, cm."""
    unit = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    scaled = offset / np.linalg.norm(normal)
    return np.minimum(a @ unit, b @ unit) - scaled


def segment_box_bound(
    a: np.ndarray, b: np.ndarray, center: np.ndarray, size: np.ndarray, rotation: np.ndarray | None = None
) -> np.ndarray:
    """A lower bound of the distance of segment ``a b`` to a box (see the module), cm."""
    axes = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    half = 0.5 * np.asarray(size, dtype=float)
    ends = np.stack([(a - center) @ axes, (b - center) @ axes])  # (2, ..., 3) in the box's frame
    gap = np.maximum(ends.min(axis=0) - half, -half - ends.max(axis=0))  # (..., 3): > 0 where apart on that axis
    return np.maximum(gap.max(axis=-1), -half.min())
