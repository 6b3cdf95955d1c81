"""The planned DH chain of motionpred.framework.kinematics.dh against the plain 4x4 chain (frame_poses), on many tables.

The fast path (complex column pairs, slot placement, tan half angles) serves every
table whose alphas are multiples of 90 degrees; the reference here is the plain
product of the 4x4 joint transforms (:func:`motionpred.framework.kinematics.dh.frame_poses`), which the
module keeps for other tables.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from motionpred.framework.kinematics import dh

TOL = 1e-10


def plain_chain(table: dh.DHTable, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand, Jacobian (T, 3, n) and origins (T, n+1, 3) from the 4x4 poses, written out here."""
    poses = dh.frame_poses(table, q)
    hand = poses[:, -1, :3, :3] @ table.tool + poses[:, -1, :3, 3]
    jac = np.empty((q.shape[0], 3, table.dof))
    for k in range(table.dof):
        axis, origin = poses[:, k, :3, 2], poses[:, k, :3, 3]
        jac[:, :, k] = axis if table.prismatic[k] else np.cross(axis, hand - origin)
    return hand, jac, poses[:, :, :3, 3]


def random_table(seed: int, n: int) -> dh.DHTable:
    rng = np.random.default_rng(seed)
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rotation[:, 0] *= np.sign(np.linalg.det(rotation))
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = rotation, rng.normal(scale=20.0, size=3)
    return dh.DHTable(
        theta=rng.uniform(-math.pi, math.pi, n),
        d=rng.normal(scale=10.0, size=n) * (rng.random(n) < 0.6),
        a=rng.normal(scale=10.0, size=n) * (rng.random(n) < 0.6),
        alpha=rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi], size=n),
        prismatic=rng.random(n) < 0.3,
        tool=rng.normal(scale=5.0, size=3) * (rng.random(3) < 0.7),
        base=base,
    )


def assert_matches_plain_chain(table: dh.DHTable, q: np.ndarray) -> None:
    """Hand positions, Jacobians and frame origins of ``q`` (P, n) as the plain 4x4 chain gives them."""
    hand, jac, origins = plain_chain(table, q)
    np.testing.assert_allclose(dh.hand_position(table, q), hand, rtol=0, atol=TOL)
    x, j = dh.hand_jacobian(table, q)
    np.testing.assert_allclose(x, hand, rtol=0, atol=TOL)
    np.testing.assert_allclose(j, jac, rtol=0, atol=TOL)
    np.testing.assert_allclose(dh.frame_origins(table, q), origins, rtol=0, atol=TOL)


@pytest.mark.parametrize(
    "seed, n", [(seed, n) for seed, n in zip(range(12), [1, 2, 3, 5, 7, 15, 21, 21, 30, 4, 9, 12])]
)
@pytest.mark.parametrize("count", [1, 6, 43])
def test_fast_path_matches_the_plain_chain(seed, n, count):
    table = random_table(seed, n)
    assert dh._plan(table).fast
    rng = np.random.default_rng(seed + 100)
    q = np.where(table.prismatic, rng.uniform(-15.0, 15.0, (count, n)), rng.uniform(-7.0, 7.0, (count, n)))
    assert_matches_plain_chain(table, q)


def test_all_revolute_all_prismatic_and_zero_offsets():
    base = random_table(40, 8)
    for prismatic in (np.zeros(8, bool), np.ones(8, bool)):
        for zero in (False, True):
            table = dh.DHTable(
                theta=base.theta,
                d=base.d * (not zero),
                a=base.a * (not zero),
                alpha=base.alpha,
                prismatic=prismatic,
                tool=base.tool * (not zero),
                base=base.base,
            )
            assert_matches_plain_chain(table, np.random.default_rng(1).uniform(-3.0, 3.0, (5, 8)))


def test_angles_near_half_turns():
    """tan of the half angle is huge near phi = pi: cos and sin stay exact there."""
    table = random_table(41, 6)
    offsets = np.where(table.prismatic, 0.0, math.pi - table.theta)
    assert_matches_plain_chain(table, offsets + np.array([[0.0], [1e-12], [-1e-9], [2 * math.pi], [1e-6]]))


def test_results_are_new_arrays_each_call():
    table = random_table(42, 7)
    q = np.random.default_rng(2).uniform(-1.0, 1.0, (4, 7))
    x1, j1 = dh.hand_jacobian(table, q)
    kept = x1.copy(), j1.copy()
    x2, j2 = dh.hand_jacobian(table, q + 0.3)
    np.testing.assert_array_equal(x1, kept[0])
    np.testing.assert_array_equal(j1, kept[1])
    assert not np.shares_memory(x1, x2) and not np.shares_memory(j1, j2)


def test_other_alphas_use_the_plain_chain():
    table = random_table(43, 5)
    table = dh.DHTable(
        **{
            **{f: getattr(table, f) for f in ("theta", "d", "a", "prismatic", "tool", "base")},
            "alpha": np.array([0.3, math.pi / 2, 0.0, -1.2, math.pi]),
        }
    )
    assert not dh._plan(table).fast
    assert_matches_plain_chain(table, np.random.default_rng(3).uniform(-1.0, 1.0, (3, 5)))


@pytest.mark.parametrize("seed, n", [(44, 7), (45, 12), (46, 21)])
def test_frame_pose_is_the_plain_chains_frame(seed, n):
    table = random_table(seed, n)
    rng = np.random.default_rng(seed)
    q = np.where(table.prismatic, rng.uniform(-15.0, 15.0, (9, n)), rng.uniform(-7.0, 7.0, (9, n)))
    poses = dh.frame_poses(table, q)
    for frame in range(n + 1):
        rotation, origin = dh.frame_pose(table, q, frame)
        np.testing.assert_allclose(rotation, poses[:, frame, :3, :3], rtol=0, atol=TOL)
        np.testing.assert_allclose(origin, poses[:, frame, :3, 3], rtol=0, atol=TOL)


def test_frame_pose_of_other_alphas_is_the_plain_chains_frame():
    table = random_table(47, 5)
    table = replace(table, alpha=np.array([0.3, math.pi / 2, 0.0, -1.2, math.pi]))
    assert not dh._plan(table).fast
    q = np.random.default_rng(5).uniform(-1.0, 1.0, (4, 5))
    rotation, origin = dh.frame_pose(table, q, 3)
    np.testing.assert_array_equal(rotation, dh.frame_poses(table, q)[:, 3, :3, :3])
    np.testing.assert_array_equal(origin, dh.frame_poses(table, q)[:, 3, :3, 3])


@pytest.mark.parametrize("seed, n", [(48, 7), (49, 21)])
def test_frame_points_are_the_plain_chains_points(seed, n):
    table = random_table(seed, n)
    rng = np.random.default_rng(seed)
    q = np.where(table.prismatic, rng.uniform(-15.0, 15.0, (9, n)), rng.uniform(-7.0, 7.0, (9, n)))
    frames = np.array([0, n, 2, 2, n // 2])
    local = rng.uniform(-20.0, 20.0, (frames.size, 3))
    poses = dh.frame_poses(table, q)[:, frames]  # (T, P, 4, 4)
    expected = np.einsum("tpij,pj->tpi", poses[..., :3, :3], local) + poses[..., :3, 3]
    np.testing.assert_allclose(dh.frame_points(table, q, frames, local), expected, rtol=0, atol=TOL)


def test_frame_points_of_other_alphas_are_the_plain_chains_points():
    table = replace(random_table(50, 5), alpha=np.array([0.3, math.pi / 2, 0.0, -1.2, math.pi]))
    q = np.random.default_rng(6).uniform(-1.0, 1.0, (4, 5))
    local = np.array([[1.0, -2.0, 3.0], [0.0, 0.0, 5.0]])
    pose = dh.frame_poses(table, q)[:, 3]
    expected = np.einsum("tij,pj->tpi", pose[:, :3, :3], local) + pose[:, None, :3, 3]
    np.testing.assert_allclose(dh.frame_points(table, q, np.array([3, 3]), local), expected, rtol=0, atol=1e-12)
