"""The body's volumes around a kinematic chain, as shares of the model's arm length ``L``.

:func:`~motionpred.framework.kinematics.body_frames.arm_length` gives ``L`` (77.2 cm for santos21); the
radii follow the segment proportions of a 50th-percentile adult. The viewer draws the body with them
(:mod:`motionpred.framework.report.body_shape`) and the collision capsules of the arm and trunk use them
(:mod:`motionpred.framework.scene.collision_body`).
"""

from __future__ import annotations

#: Capsule radius of each segment kind of the chain, as a share of the arm length.
SEGMENT_RADIUS: dict[str, float] = {
    "spine": 0.13,
    "clavicle": 0.035,
    "upper arm": 0.055,
    "forearm": 0.045,
    "hand": 0.035,
    "other": 0.04,
}
HEAD_RADIUS = 0.12
NECK_LENGTH = 0.08
NECK_RADIUS = 0.055
CHEST_RADIUS = 0.11
CHEST_HALF_WIDTH = 0.1
CHEST_DROP = 0.14
PELVIS_RADIUS = 0.12
PELVIS_HALF_WIDTH = 0.12
JOINT_SPHERE = 0.065
HAND_SPHERE = 0.045
