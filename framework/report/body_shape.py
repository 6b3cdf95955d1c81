"""A body with volume around a kinematic chain: capsules and spheres for the viewer.

The model gives only a chain of frames; the rest of the body is built around it
in proportion to the model's arm length ``L`` (:func:`~motionpred.framework.kinematics.body_frames.arm_length`,
77.2 cm for santos21), with radii from the segment proportions of a 50th-percentile adult:

* the moving chain: every segment after a joint is a capsule whose radius is
  :data:`SEGMENT_RADIUS` times ``L`` for its segment kind (spine, clavicle, upper
  arm, forearm, hand), with a sphere at the shoulder centre and at the hand point;
* carried by the trunk (the frame after the last ``torso`` joint, so it bends and
  turns with the spine): the chest across both shoulders, the neck and the head,
  the mirror image of the clavicle and shoulder in the body's sagittal plane
  (y = 0 at the zero posture) and the other arm hanging at rest from it, its
  upper arm and forearm as long as the model's;
* fixed: the pelvis across the hips at the base origin.

Coordinates are those of the model: cm, x forward, y to the body's left, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.kinematics.body_frames import arm_length, first_of_part, last_of_part, shoulder_frame
from motionpred.framework.kinematics.dh import DHTable, frame_pose
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.segment_colors import SEGMENT_COLORS, segment_kinds
from motionpred.framework.scene.body_dimensions import (
    CHEST_DROP,
    CHEST_HALF_WIDTH,
    CHEST_RADIUS,
    HAND_SPHERE,
    HEAD_RADIUS,
    JOINT_SPHERE,
    NECK_LENGTH,
    NECK_RADIUS,
    PELVIS_HALF_WIDTH,
    PELVIS_RADIUS,
    SEGMENT_RADIUS,
)

#: Colour of the parts of the body that the chain does not move itself (head, chest, other arm, pelvis).
BODY_COLOR = "#b9b4ad"


@dataclass
class BodyShape:
    """The body of a motion as points moving over frames, joined by capsules and marked by spheres.

    Attributes
    ----------
    points : ndarray, shape (F, P, 3)
        cm, per frame.
    capsules : list of (int, int, float, str)
        Point indices of the two ends, radius (cm) and colour.
    spheres : list of (int, float, str)
        Point index, radius (cm) and colour.
    hand : int
        Index of the hand point.
    """

    points: np.ndarray
    capsules: list[tuple[int, int, float, str]]
    spheres: list[tuple[int, float, str]]
    hand: int


def body_shape(model: KinematicModel, postures: np.ndarray) -> BodyShape:
    """The body of ``model`` at each of ``postures`` (shape (F, n), rad; cm for prismatic joints)."""
    q = np.atleast_2d(np.asarray(postures, dtype=float))
    length = arm_length(model)
    chain = np.concatenate([model.joint_positions(q), model.fk(q)[:, None, :]], axis=1)
    n = model.dof
    kinds = segment_kinds(model)
    capsules = [(i, i + 1, SEGMENT_RADIUS[kind] * length, SEGMENT_COLORS[kind]) for i, kind in enumerate(kinds)]
    hand_kind = kinds[-1]
    capsules.append((n, n + 1, SEGMENT_RADIUS[hand_kind] * length, SEGMENT_COLORS[hand_kind]))
    shoulder = shoulder_frame(model)
    spheres = [
        (shoulder, JOINT_SPHERE * length, SEGMENT_COLORS["upper arm"]),
        (n + 1, HAND_SPHERE * length, SEGMENT_COLORS["hand"]),
    ]

    zero = np.zeros((1, model.dof))
    zero_chain = np.concatenate([model.joint_positions(zero), model.fk(zero)[:, None, :]], axis=1)[0]
    trunk = _trunk_motion(model, q)
    shoulder0 = zero_chain[shoulder]
    midline0 = np.array([shoulder0[0], 0.0, shoulder0[2]])
    up, left = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    extra = {
        "neck": midline0,
        "head": midline0 + (NECK_LENGTH + HEAD_RADIUS) * length * up,
        "chest right": midline0 - CHEST_HALF_WIDTH * length * left - CHEST_DROP * length * up,
        "chest left": midline0 + CHEST_HALF_WIDTH * length * left - CHEST_DROP * length * up,
    }
    points = {name: trunk.carry(point) for name, point in extra.items()}
    points["pelvis right"] = np.broadcast_to(
        zero_chain[0] - PELVIS_HALF_WIDTH * length * left - 0.3 * PELVIS_RADIUS * length * up, q.shape[:1] + (3,)
    )
    points["pelvis left"] = np.broadcast_to(
        zero_chain[0] + PELVIS_HALF_WIDTH * length * left - 0.3 * PELVIS_RADIUS * length * up, q.shape[:1] + (3,)
    )
    # The other side: the clavicle's frames and the shoulder centre mirrored in the sagittal plane, carried
    # by the trunk from where the chain puts them, so that the other shoulder shrugs with this one.
    girdle = list(range(_girdle_start(model), shoulder + 1))
    for frame in girdle:
        points[f"mirror {frame}"] = trunk.carry(trunk.back(chain[:, frame]) * np.array([1.0, -1.0, 1.0]))
    elbow = first_of_part(model, "elbow")
    upper = np.linalg.norm(zero_chain[elbow] - shoulder0) if elbow is not None else 0.4 * length
    fore = np.linalg.norm(zero_chain[-1] - zero_chain[elbow]) if elbow is not None else 0.6 * length
    down_out = _unit(np.array([0.0, 0.12, -1.0]))
    down_forward = _unit(np.array([0.2, 0.05, -1.0]))
    rest_shoulder = points[f"mirror {shoulder}"]
    rotation = trunk.rotation
    points["rest elbow"] = rest_shoulder + upper * rotation @ down_out
    points["rest hand"] = points["rest elbow"] + fore * rotation @ down_forward

    names = list(points)
    index = {name: n + 2 + k for k, name in enumerate(names)}
    every = np.concatenate([chain, np.stack([points[name] for name in names], axis=1)], axis=1)
    capsules += [
        (index["chest right"], index["chest left"], CHEST_RADIUS * length, BODY_COLOR),
        (index["neck"], index["head"], NECK_RADIUS * length, BODY_COLOR),
        (index["pelvis right"], index["pelvis left"], PELVIS_RADIUS * length, BODY_COLOR),
        (index[f"mirror {shoulder}"], index["rest elbow"], SEGMENT_RADIUS["upper arm"] * length, BODY_COLOR),
        (index["rest elbow"], index["rest hand"], SEGMENT_RADIUS["forearm"] * length, BODY_COLOR),
    ]
    capsules += [
        (index[f"mirror {a}"], index[f"mirror {b}"], SEGMENT_RADIUS["clavicle"] * length, BODY_COLOR)
        for a, b in zip(girdle[:-1], girdle[1:])
    ]
    spheres += [
        (index["head"], HEAD_RADIUS * length, BODY_COLOR),
        (index[f"mirror {shoulder}"], JOINT_SPHERE * length, BODY_COLOR),
        (index["rest hand"], HAND_SPHERE * length, BODY_COLOR),
    ]
    return BodyShape(points=every, capsules=capsules, spheres=spheres, hand=n + 1)


class _TrunkMap:
    """The trunk's motion from the zero posture to each of F postures, as a rigid map of points."""

    def __init__(self, rotation: np.ndarray, origin: np.ndarray, rotation0: np.ndarray, origin0: np.ndarray):
        self.rotation = rotation @ rotation0.T
        self.origin = origin
        self.origin0 = origin0

    def carry(self, points: np.ndarray) -> np.ndarray:
        """Points at the zero posture, (3,) or (F, 3) cm, where the trunk takes them at each posture: (F, 3)."""
        points = np.broadcast_to(points, self.origin.shape)
        return np.einsum("fij,fj->fi", self.rotation, points - self.origin0) + self.origin

    def back(self, points: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`carry`: points at each posture (F, 3) cm taken back to the zero posture."""
        return np.einsum("fji,fj->fi", self.rotation, points - self.origin) + self.origin0


def _trunk_pose(model: KinematicModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orientation (F, 3, 3) and origin (F, 3) of the trunk-top frame (the base where the model has no torso)."""
    last = last_of_part(model, "torso")
    frame = 0 if last is None else last + 1
    table = getattr(model, "table", None)
    if isinstance(table, DHTable):
        return frame_pose(table, q, frame)
    return np.broadcast_to(np.eye(3), (q.shape[0], 3, 3)), model.joint_positions(q)[:, frame]


def _trunk_motion(model: KinematicModel, q: np.ndarray) -> _TrunkMap:
    rotation, origin = _trunk_pose(model, q)
    rotation0, origin0 = _trunk_pose(model, np.zeros((1, model.dof)))
    return _TrunkMap(rotation, origin, rotation0[0], origin0[0])


def _girdle_start(model: KinematicModel) -> int:
    """The first frame of the shoulder girdle: the first clavicle joint's, else the shoulder centre's."""
    first = first_of_part(model, "clavicle")
    return shoulder_frame(model) if first is None else first


def _unit(vector: np.ndarray) -> np.ndarray:
    return vector / np.linalg.norm(vector)
