"""The segment kind after each joint of a kinematic model and the colour each kind is drawn in.

The segment after joint i (from frame origin i to origin i+1) takes the kind of
joint i's body part (:data:`SEGMENT_OF_PART`). The stick figures
(:mod:`motionpred.framework.report.drawing`) and the body with volume around the
chain (:mod:`motionpred.framework.report.body_shape`) share these; this module
imports no matplotlib, so that the collision body of a run's clearance metric
does not load it.
"""

from __future__ import annotations

from motionpred.framework.model import KinematicModel

#: The segment kind drawn after a joint of each body part.
SEGMENT_OF_PART: dict[str, str] = {
    "torso": "spine",
    "clavicle": "clavicle",
    "shoulder": "upper arm",
    "elbow": "forearm",
    "forearm": "forearm",
    "wrist": "hand",
    "other": "other",
}

#: Colours of the segment kinds.
SEGMENT_COLORS: dict[str, str] = {
    "spine": "#4c72b0",
    "clavicle": "#8172b2",
    "upper arm": "#dd8452",
    "forearm": "#55a868",
    "hand": "#c44e52",
    "other": "#7f7f7f",
}


def segment_kinds(model: KinematicModel) -> list[str]:
    """The segment kind after each joint, length n (see :data:`SEGMENT_OF_PART`)."""
    return [SEGMENT_OF_PART.get(part, "other") for part in model.parts]
