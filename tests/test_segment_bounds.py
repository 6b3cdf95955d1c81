"""Lower bounds of a segment's distance to a solid: against the distances of many points along it."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.scene.segment_bounds import (
    segment_box_bound,
    segment_half_space_distance,
    segment_segment_distance,
)
from motionpred.framework.scene.signed_distance import box_distance, capsule_distance, half_space_distance

ALONG = np.linspace(0.0, 1.0, 2001)


def along(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Points along segments a b (N, 3): (N, 2001, 3)."""
    return a[:, None] + ALONG[None, :, None] * (b - a)[:, None]


def random_segments(seed: int, count: int = 300) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-3, 3, (count, 3)), rng.uniform(-3, 3, (count, 3))


def test_segment_segment_distance_by_hand() -> None:
    a, b = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0])
    cases = [
        ((np.array([1.0, 1.0, -1.0]), np.array([1.0, 1.0, 1.0])), 1.0),  # crossing above the middle
        ((np.array([3.0, 0.0, 2.0]), np.array([5.0, 0.0, 2.0])), np.sqrt(5.0)),  # end to end
        ((np.array([0.5, 3.0, 0.0]), np.array([1.5, 3.0, 0.0])), 3.0),  # parallel
        ((np.array([1.0, 0.0, 4.0]), np.array([1.0, 0.0, 4.0])), 4.0),  # a point
    ]
    for (c, d), expected in cases:
        assert segment_segment_distance(a, b, c, d) == pytest.approx(expected)
    assert segment_segment_distance(a, a, a + 3.0, a + 3.0) == pytest.approx(np.sqrt(27.0))


def test_segment_segment_distance_is_the_closest_points() -> None:
    a, b = random_segments(1)
    c, d = random_segments(2)
    c[:20] = c[20:40]
    d[:20] = c[20:40] + (b - a)[:20]  # parallel to a b
    exact = segment_segment_distance(a, b, c, d)
    sampled = capsule_distance(along(a, b), c[:, None], d[:, None], 0.0)[0].min(axis=1)
    assert np.all(exact <= sampled + 1e-12)
    np.testing.assert_allclose(exact, sampled, atol=2e-3)


def test_half_space_and_box_bounds_never_exceed_the_distance() -> None:
    a, b = random_segments(3)
    points = along(a, b)
    normal = np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(
        segment_half_space_distance(a, b, normal, 0.7), half_space_distance(points, normal, 0.7)[0].min(axis=1)
    )
    c, s = np.cos(0.4), np.sin(0.4)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    centre, size = np.array([0.2, 0.1, -0.3]), np.array([2.0, 1.0, 3.0])
    bound = segment_box_bound(a, b, centre, size, rotation)
    distance = box_distance(points, centre, size, rotation)[0].min(axis=1)
    assert np.all(bound <= distance + 1e-12)
    assert np.mean(distance - bound < 0.5) > 0.5  # and mostly near it
    # a segment above a box's top, parallel to it: the bound is the exact gap
    assert segment_box_bound(np.array([-1.0, 0, 3]), np.array([1.0, 0, 3]), np.zeros(3), np.ones(3) * 2) == 2.0


def test_pruned_contacts_are_those_of_every_pair() -> None:
    model = load_model("santos21")
    obstacles = {
        "spheres": [{"center": [10.0, -26.0, 10.0], "radius": 3.0}],
        "boxes": [{"center": [50.0, -20.0, -5.0], "size": [80.0, 120.0, 3.0]}],
        "capsules": [{"a": [30.0, -30.0, -10.0], "b": [30.0, -30.0, 40.0], "radius": 3.0}],
        "half_spaces": [{"normal": [0.0, 0.0, 1.0], "offset": -20.0}],
    }
    geometry = ClearanceGeometry.of_model(model, obstacles)
    q = np.array(model.postures["rest"]) + np.random.default_rng(4).normal(0.0, 0.3, (20, model.dof))
    every = geometry.contacts(q).distance
    assert np.all(np.isfinite(every))
    for margin in (1.0, 6.0):
        pruned = geometry.contacts(q, margin)
        expected = np.argwhere(every < margin)
        found = np.column_stack([pruned.instant, pruned.sphere, pruned.solid])
        np.testing.assert_array_equal(found[np.lexsort(found.T[::-1])], expected)
        np.testing.assert_allclose(pruned.distance[tuple(expected.T)], every[tuple(expected.T)])
