"""Signed distances to spheres, capsules, boxes and half-spaces: hand-computed values and finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.scene.signed_distance import (
    box_distance,
    capsule_distance,
    half_space_distance,
    sphere_distance,
)

STEP = 1e-6


def turned(angle: float) -> np.ndarray:
    """A rotation about z by ``angle`` rad, its columns the box's axes."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def numeric_gradient(distance, p: np.ndarray) -> np.ndarray:
    """Central differences of ``distance(p)`` (..., 3) -> (...,) in each coordinate of ``p``."""
    columns = []
    for axis in range(3):
        shift = np.zeros(3)
        shift[axis] = STEP
        columns.append((distance(p + shift) - distance(p - shift)) / (2 * STEP))
    return np.stack(columns, axis=-1)


def test_sphere_by_hand() -> None:
    d, g = sphere_distance(np.array([[3.0, 4.0, 0.0], [0.5, 0.0, 0.0]]), np.zeros(3), 1.0)
    np.testing.assert_allclose(d, [4.0, -0.5])
    np.testing.assert_allclose(g, [[0.6, 0.8, 0.0], [1.0, 0.0, 0.0]])


def test_half_space_by_hand() -> None:
    # {x : 2 z <= 2} is z <= 1: a point at z = 3 is 2 above it, one at z = 0 is 1 inside
    d, g = half_space_distance(np.array([[5.0, -1.0, 3.0], [0.0, 0.0, 0.0]]), np.array([0.0, 0.0, 2.0]), 2.0)
    np.testing.assert_allclose(d, [2.0, -1.0])
    np.testing.assert_allclose(g, [[0.0, 0.0, 1.0]] * 2)


def test_box_by_hand() -> None:
    points = np.array([[2.0, 3.0, 1.0], [0.5, 0.0, 0.0], [0.0, -0.2, 0.9], [4.0, 0.0, 0.0]])
    d, g = box_distance(points, np.zeros(3), np.array([2.0, 2.0, 2.0]))
    # outside a corner region: (1, 2, 0) beyond the faces; inside: the nearest face 0.5 and 0.1 away
    np.testing.assert_allclose(d, [np.sqrt(5.0), -0.5, -0.1, 3.0])
    np.testing.assert_allclose(g[0], [1.0 / np.sqrt(5.0), 2.0 / np.sqrt(5.0), 0.0])
    np.testing.assert_allclose(g[1:], [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def test_turned_box_by_hand() -> None:
    # a 2 x 4 x 2 box turned 90 deg about z: its long axis along x; the point 3 ahead is 1 beyond its end
    d, g = box_distance(np.array([3.0, 0.0, 0.0]), np.zeros(3), np.array([2.0, 4.0, 2.0]), turned(np.pi / 2))
    assert d == pytest.approx(1.0)
    np.testing.assert_allclose(g, [1.0, 0.0, 0.0], atol=1e-12)


def test_capsule_by_hand() -> None:
    a, b = np.zeros(3), np.array([2.0, 0.0, 0.0])
    d, gp, ga, gb = capsule_distance(np.array([[1.0, 2.0, 0.0], [4.0, 0.0, 0.0], [1.0, 0.2, 0.0]]), a, b, 0.5)
    np.testing.assert_allclose(d, [1.5, 1.5, -0.3])
    np.testing.assert_allclose(gp, [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    # the nearest points at s = 0.5, 1, 0.5 of the segment: the ends share -n by (1 - s, s)
    np.testing.assert_allclose(ga, [[0.0, -0.5, 0.0], [0.0, 0.0, 0.0], [0.0, -0.5, 0.0]])
    np.testing.assert_allclose(gb, [[0.0, -0.5, 0.0], [-1.0, 0.0, 0.0], [0.0, -0.5, 0.0]])


def random_points(seed: int, count: int = 1000, scale: float = 3.0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-scale, scale, (count, 3))


@pytest.mark.parametrize(
    "name, distance",
    [
        ("sphere", lambda p: sphere_distance(p, np.array([0.3, -0.2, 0.1]), 1.3)),
        ("half-space", lambda p: half_space_distance(p, np.array([1.0, -2.0, 0.5]), 0.7)),
        ("box", lambda p: box_distance(p, np.array([0.2, 0.1, -0.3]), np.array([2.0, 1.0, 3.0]))),
        ("turned box", lambda p: box_distance(p, np.array([0.2, 0.1, -0.3]), np.array([2.0, 1.0, 3.0]), turned(0.4))),
        ("capsule", lambda p: capsule_distance(p, np.array([-1.0, 0.5, 0.0]), np.array([1.5, -0.5, 1.0]), 0.8)[:2]),
    ],
)
def test_gradients_match_finite_differences(name: str, distance) -> None:
    p = random_points(3)
    d, g = distance(p)
    np.testing.assert_allclose(g, numeric_gradient(lambda x: distance(x)[0], p), atol=1e-6)
    assert np.any(d < 0) and np.any(d > 0), name  # both sides of the surface are checked
    np.testing.assert_allclose(np.linalg.norm(g, axis=-1), 1.0)


def test_capsule_gradients_in_its_ends_match_finite_differences() -> None:
    p = random_points(5)
    a, b = np.array([-1.0, 0.5, 0.0]), np.array([1.5, -0.5, 1.0])
    _, _, ga, gb = capsule_distance(p, a, b, 0.8)
    np.testing.assert_allclose(ga, numeric_gradient(lambda x: capsule_distance(p, x, b, 0.8)[0], a), atol=1e-6)
    np.testing.assert_allclose(gb, numeric_gradient(lambda x: capsule_distance(p, a, x, 0.8)[0], b), atol=1e-6)
