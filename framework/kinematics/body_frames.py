"""Body landmarks of a kinematic model for the realism metrics: trunk top, shoulder centre, arm length.

A model declares the body part of each joint (``model.parts``, one of
:data:`motionpred.framework.model.BODY_PARTS`); joint k turns about (slides along) the z
axis of frame k, whose origin is ``model.joint_positions(q)[k]``. From that:

* the **trunk top** is the frame after the last ``torso`` joint (santos21: the
  sternoclavicular joint; santos15: the top of the thorax);
* the **shoulder centre** is the origin of the first ``shoulder`` joint;
* the **arm length** is the length of the stick figure from the shoulder centre
  through the later frame origins to the hand point, at the zero posture (the
  reach of the straightened arm with the shoulder girdle at rest: 77.2 cm for
  santos21, 68.3 cm for santos15 whose hand point is on the thumb).
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.kinematics.dh import DHTable, frame_pose
from motionpred.framework.kinematics.geometry import direction_angles, polyline_length, rotation_angles
from motionpred.framework.model import KinematicModel


def last_of_part(model: KinematicModel, part: str) -> int | None:
    """Index of the last joint of ``part``, None where the model has none."""
    indices = [index for index, name in enumerate(model.parts) if name == part]
    return indices[-1] if indices else None


def first_of_part(model: KinematicModel, part: str) -> int | None:
    """Index of the first joint of ``part``, None where the model has none."""
    indices = [index for index, name in enumerate(model.parts) if name == part]
    return indices[0] if indices else None


def shoulder_frame(model: KinematicModel) -> int:
    """Frame index of the shoulder centre: the first ``shoulder`` joint's, else the first non-torso joint's."""
    first = first_of_part(model, "shoulder")
    if first is not None:
        return first
    return next((index for index, part in enumerate(model.parts) if part not in ("torso", "clavicle")), 0)


def arm_length(model: KinematicModel) -> float:
    """Stick-figure length from the shoulder centre to the hand at the zero posture, cm."""
    zero = np.zeros(model.dof)
    points = np.vstack([model.joint_positions(zero)[shoulder_frame(model) :], model.fk(zero)])
    return polyline_length(points)


def shoulder_centre(model: KinematicModel, q: np.ndarray) -> np.ndarray:
    """The shoulder centre at posture ``q`` (n,), cm, shape (3,)."""
    return model.joint_positions(q)[shoulder_frame(model)]


def trunk_motion(model: KinematicModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """The trunk's rotation from its start (rad, shape (D,)) and the trunk top's positions (cm, (D, 3)).

    For postures ``q`` (D, n). For a DH model (one with a
    :class:`~motionpred.framework.kinematics.dh.DHTable` as ``table``) the rotation is the angle of the
    trunk-top frame's rotation from its orientation at ``q[0]``; for other
    models, the angle of the trunk line (base origin to trunk top) from its
    start direction, which misses a twist about that line. Zeros and None where
    the model has no torso joint.
    """
    last = last_of_part(model, "torso")
    if last is None:
        return np.zeros(q.shape[0]), None
    table = getattr(model, "table", None)
    if isinstance(table, DHTable):
        rotation, top = frame_pose(table, q, last + 1)
        return rotation_angles(rotation), top
    origins = model.joint_positions(q)
    return direction_angles(origins[:, last + 1] - origins[:, 0]), origins[:, last + 1]
