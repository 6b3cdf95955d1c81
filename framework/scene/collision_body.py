"""The body as collision shapes: the arm's three segments as capsules and the trunk and thighs it must clear.

Built from a DH model's frames (the frames :func:`~motionpred.framework.kinematics.body_frames.shoulder_frame`
and the first ``elbow`` and ``wrist`` joints name), with the radii the viewer draws
(:mod:`motionpred.framework.scene.body_dimensions`: a share of the arm length ``L``, 77.2 cm for santos21):

* the arm: the **upper arm** from the shoulder centre to the elbow centre (radius 0.055 L), the
  **forearm** from the elbow to the wrist centre (0.045 L) and the **hand** from the wrist to the hand
  point (0.035 L);
* the body: the **spine**, a capsule (0.13 L) between each two successive distinct origins of the
  torso frames up to the trunk top; the **chest** across the shoulders (:data:`CHEST_RADIUS`) carried by the trunk
  top; the **pelvis** across the hips (:data:`HIP_RADIUS`) and the two **thighs** (:data:`THIGH_RADIUS`,
  hanging :data:`THIGH_LENGTH` from the pelvis's ends: the body stands), fixed in the base frame.

Every point is fixed in one frame of the chain (the base for the pelvis and thighs), so its position
and its Jacobian in the joints follow from the frames' poses: column i (a joint before the point's
frame) is ``z_i x (p - o_i)`` for a revolute joint, ``z_i`` for a prismatic one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, first_of_part, last_of_part, shoulder_frame
from motionpred.framework.kinematics.dh import DHTable, frame_points, frame_poses
from motionpred.framework.model import KinematicModel
from motionpred.framework.scene.body_dimensions import (
    CHEST_DROP,
    CHEST_HALF_WIDTH,
    PELVIS_RADIUS,
    SEGMENT_RADIUS,
)

#: Thigh capsule radius and length, shares of the arm length (a 50th-percentile adult: mid-thigh
#: girth about 55 cm, hip to knee about 0.245 of the stature, the arm about 0.44 of it).
THIGH_RADIUS = 0.09
THIGH_LENGTH = 0.55
#: Half the hips' width and their radius, shares of the arm length: slimmer than the pelvis the viewer draws
#: (0.12 L and 0.12 L), so that the arm of the models' own hanging posture clears them, as a person's arm hangs
#: beside the hips.
HIP_HALF_WIDTH = 0.08
HIP_RADIUS = 0.10
#: The chest's radius, a share of the arm length: slimmer than the viewer's (0.11 L) for the same reason (the
#: upper arm hangs beside it).
CHEST_RADIUS = 0.10
#: The arm's segments, each from the frame of the first joint of one part to the next's (the hand to the hand point).
ARM_SEGMENTS = (("upper arm", "shoulder", "elbow"), ("forearm", "elbow", "wrist"), ("hand", "wrist", None))


@dataclass(frozen=True)
class FramePoint:
    """A point fixed in frame ``frame`` (0: the base, k: after joint k - 1) at ``local`` (3,) cm in that frame."""

    frame: int
    local: tuple[float, ...]


@dataclass(frozen=True)
class Capsule:
    """A capsule between two points of the chain, radius cm."""

    name: str
    start: FramePoint
    end: FramePoint
    radius: float


@dataclass(frozen=True)
class CollisionBody:
    """The arm's capsules and the body's, with the chain that moves them.

    Attributes
    ----------
    table : DHTable
        The model's chain.
    arm : tuple of Capsule
        Upper arm, forearm and hand.
    body : tuple of Capsule
        Spine segments, chest, pelvis and thighs.
    """

    table: DHTable
    arm: tuple[Capsule, ...]
    body: tuple[Capsule, ...]

    def points(self, q: np.ndarray, points: list[FramePoint]) -> tuple[np.ndarray, np.ndarray]:
        """Positions (T, P, 3) cm and Jacobians (T, P, 3, n) of ``points`` at postures ``q`` (T, n)."""
        poses = frame_poses(self.table, np.asarray(q, dtype=float))
        position = self.positions(poses, points)
        return position, self.jacobians(poses, position, points)

    def point_positions(self, q: np.ndarray, points: list[FramePoint]) -> np.ndarray:
        """Positions (T, P, 3) cm of ``points`` at postures ``q`` (T, n), from one pass of the chain
        (:func:`frame_points`), without the Jacobians of :meth:`points`."""
        frames = np.array([point.frame for point in points])
        local = np.array([point.local for point in points])
        return frame_points(self.table, np.asarray(q, dtype=float), frames, local)

    @staticmethod
    def positions(poses: np.ndarray, points: list[FramePoint]) -> np.ndarray:
        """Positions (T, P, 3) cm of ``points`` in the frames ``poses`` (T, n + 1, 4, 4) of the chain."""
        frames = np.array([point.frame for point in points])
        local = np.array([point.local for point in points])
        carried = poses[:, frames, :3]  # (T, P, 3, 4)
        return (carried[..., :3] @ local[:, :, None])[..., 0] + carried[..., 3]

    def jacobians(self, poses: np.ndarray, position: np.ndarray, points: list[FramePoint]) -> np.ndarray:
        """Jacobians (T, P, 3, n) of ``points`` at their positions (T, P, 3) in the frames ``poses`` (T, n + 1, 4, 4)."""
        frames = np.array([point.frame for point in points])
        axes, origins = poses[:, :-1, :3, 2], poses[:, :-1, :3, 3]  # (T, n, 3) joint axes and origins
        lever = position[:, :, None, :] - origins[:, None, :, :]  # (T, P, n, 3)
        columns = np.where(
            self.table.prismatic[None, None, :, None], axes[:, None], np.cross(axes[:, None], lever)
        )  # (T, P, n, 3)
        before = np.arange(self.table.dof)[None, :] < frames[:, None]  # joint i moves frames i + 1 ... n
        columns = columns * before[None, :, :, None]
        return np.swapaxes(columns, 2, 3)


def collision_body(model: KinematicModel) -> CollisionBody:
    """The collision shapes of ``model``: a DH model with shoulder, elbow and wrist joints.

    Raises
    ------
    UserError
        For a model without a DH table or without those joints.
    """
    table = getattr(model, "table", None)
    elbow, wrist = first_of_part(model, "elbow"), first_of_part(model, "wrist")
    if not isinstance(table, DHTable) or elbow is None or wrist is None or first_of_part(model, "shoulder") is None:
        raise UserError(
            f"scene: collision avoidance needs a DH model with shoulder, elbow and wrist joints (santos15, santos21); "
            f"{model.label} is not one"
        )
    frames = {"elbow": elbow, "wrist": wrist, "shoulder": shoulder_frame(model)}
    length = arm_length(model)
    hand = FramePoint(model.dof, tuple(float(v) for v in table.tool))
    arm = tuple(
        Capsule(
            name,
            FramePoint(frames[first], (0.0, 0.0, 0.0)),
            hand if last is None else FramePoint(frames[last], (0.0, 0.0, 0.0)),
            SEGMENT_RADIUS[name] * length,
        )
        for name, first, last in ARM_SEGMENTS
    )
    return CollisionBody(table=table, arm=arm, body=_trunk_and_thighs(model, table, frames["shoulder"], length))


def _trunk_and_thighs(model: KinematicModel, table: DHTable, shoulder: int, length: float) -> tuple[Capsule, ...]:
    """The spine segments, chest, pelvis and thighs (see the module's description)."""
    zero = np.zeros((1, model.dof))
    poses = frame_poses(table, zero)[0]
    last = last_of_part(model, "torso")
    top = 0 if last is None else last + 1
    spine: list[int] = [0]
    for frame in range(1, top + 1):
        if np.linalg.norm(poses[frame, :3, 3] - poses[spine[-1], :3, 3]) > 1e-9:
            spine.append(frame)
    origin = (0.0, 0.0, 0.0)
    capsules = [
        Capsule(f"spine {k + 1}", FramePoint(a, origin), FramePoint(b, origin), SEGMENT_RADIUS["spine"] * length)
        for k, (a, b) in enumerate(zip(spine[:-1], spine[1:]))
    ]
    shoulder0 = poses[shoulder, :3, 3]
    up, left = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    chest_centre = np.array([shoulder0[0], 0.0, shoulder0[2]]) - CHEST_DROP * length * up
    top_rotation, top_origin = poses[top, :3, :3], poses[top, :3, 3]

    def on_top(point: np.ndarray) -> FramePoint:
        return FramePoint(top, tuple(float(v) for v in top_rotation.T @ (point - top_origin)))

    def fixed(point: np.ndarray) -> FramePoint:
        base = table.base
        return FramePoint(0, tuple(float(v) for v in base[:3, :3].T @ (point - base[:3, 3])))

    side = CHEST_HALF_WIDTH * length * left
    capsules.append(Capsule("chest", on_top(chest_centre - side), on_top(chest_centre + side), CHEST_RADIUS * length))
    pelvis = poses[0, :3, 3] - 0.3 * PELVIS_RADIUS * length * up
    hip = HIP_HALF_WIDTH * length * left
    capsules.append(Capsule("pelvis", fixed(pelvis - hip), fixed(pelvis + hip), HIP_RADIUS * length))
    knee = THIGH_LENGTH * length * up
    for name, hip_point in (("right thigh", pelvis - hip), ("left thigh", pelvis + hip)):
        capsules.append(Capsule(name, fixed(hip_point), fixed(hip_point - knee), THIGH_RADIUS * length))
    return tuple(capsules)
