"""The hand's orientation at the end of a reach: a hand axis within a tolerance of a direction.

The hand frame is the DH chain's last frame. In the project's DH models (santos15, santos21)
its x axis runs from the wrist toward the fingers, its z axis is the palm normal (out of the
palm) and -y points toward the thumb; at santos21's zero posture (arm out to the side, thumb up,
palm forward and turned 35 deg toward the floor) the fingers point along (0, -1, 0), the palm
normal along (cos 35, 0, -sin 35) and the grasp axis along (sin 35, 0, cos 35). Named axes:

* ``fingers``: the hand's long axis, wrist to fingertips (hand frame +x);
* ``palm``: the palm normal (hand frame +z);
* ``grasp``: the axis of a cylinder held in a power grip, across the palm toward the thumb
  (hand frame -y, fingers x palm).

The requirement ``angle(a(q), d) <= tol`` is the smooth inequality ``cos(tol) - a(q) . d <= 0``,
with the exact gradient ``d a / d q_j = z_j x a`` for a revolute joint j turning about the world
axis ``z_j`` (zero for a prismatic joint).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from motionpred.framework.checks import vector3
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.dh import frame_poses
from motionpred.framework.model import KinematicModel

#: The named hand axes in the hand frame (the DH chain's last frame).
HAND_AXES: dict[str, tuple[float, float, float]] = {
    "fingers": (1.0, 0.0, 0.0),
    "palm": (0.0, 0.0, 1.0),
    "grasp": (0.0, -1.0, 0.0),
}


@dataclass(frozen=True)
class HandOrientation:
    """A hand axis within ``tolerance_deg`` of ``direction`` at the end of the motion.

    Attributes
    ----------
    axis : str
        One of :data:`HAND_AXES`.
    direction : ndarray, shape (3,)
        The wanted direction in the base frame, a unit vector.
    tolerance_deg : float
        Largest angle between the axis and ``direction``, deg, in (0, 180).
    """

    axis: str
    direction: np.ndarray
    tolerance_deg: float

    @property
    def min_cosine(self) -> float:
        """cos(tolerance): the least ``a . d`` that meets the requirement."""
        return float(np.cos(np.radians(self.tolerance_deg)))


def parse_orientation(node: Any, field: str = "path.orientation") -> HandOrientation | None:
    """The orientation requirement of a config node ``{axis, direction, tolerance_deg}``; None for null.

    Raises
    ------
    UserError
        Naming the field and what is accepted.
    """
    if node is None:
        return None
    if not isinstance(node, Mapping) or set(node) != {"axis", "direction", "tolerance_deg"}:
        raise UserError(
            f"{field} must be null or {{axis: {'|'.join(HAND_AXES)}, direction: [x, y, z], tolerance_deg: d}}; "
            f"got {node!r}"
        )
    axis = node["axis"]
    if axis not in HAND_AXES:
        raise UserError(f"{field}.axis must be one of {', '.join(HAND_AXES)}; got {axis!r}")
    direction = vector3(f"{field}.direction", node["direction"], unit=None)
    norm = float(np.linalg.norm(direction))
    if not norm > 0:
        raise UserError(f"{field}.direction must be a nonzero vector (base frame: x forward, y left, z up)")
    tolerance = node["tolerance_deg"]
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not 0 < tolerance < 180:
        raise UserError(f"{field}.tolerance_deg must be a number of degrees in (0, 180); got {tolerance!r}")
    return HandOrientation(axis=str(axis), direction=direction / norm, tolerance_deg=float(tolerance))


def hand_axis(model: KinematicModel, q: np.ndarray, axis: str) -> np.ndarray:
    """The named hand axis in the base frame at posture ``q`` (n,): a unit vector, shape (3,)."""
    return _poses(model, q)[-1, :3, :3] @ np.array(HAND_AXES[axis])


def hand_axis_jacobian(model: KinematicModel, q: np.ndarray, axis: str) -> tuple[np.ndarray, np.ndarray]:
    """The hand axis (3,) at ``q`` (n,) and its derivative in the joints, shape (3, n), per rad (0 per cm)."""
    poses = _poses(model, q)
    direction = poses[-1, :3, :3] @ np.array(HAND_AXES[axis])
    joint_axes = poses[:-1, :3, 2]  # joint j turns about the z axis of frame j (frame 0: the base)
    jacobian = np.cross(joint_axes, direction).T
    jacobian[:, ~np.asarray(model.revolute)] = 0.0
    return direction, jacobian


def orientation_error_deg(model: KinematicModel, q: np.ndarray, orientation: HandOrientation) -> float:
    """The angle between the hand axis at ``q`` (n,) and the wanted direction, deg."""
    cosine = float(hand_axis(model, q, orientation.axis) @ orientation.direction)
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def orientation_constraint(
    model: KinematicModel, q: np.ndarray, orientation: HandOrientation
) -> tuple[np.ndarray, np.ndarray]:
    """``c(q) = cos(tol) - a(q) . d`` (<= 0 where met), shape (1,), and its gradient, shape (1, n)."""
    direction, jacobian = hand_axis_jacobian(model, q, orientation.axis)
    value = orientation.min_cosine - float(direction @ orientation.direction)
    return np.array([value]), -(orientation.direction @ jacobian)[None, :]


def _poses(model: KinematicModel, q: np.ndarray) -> np.ndarray:
    """World poses of the chain's frames 0..n at ``q`` (n,), shape (n+1, 4, 4); a DH model's only."""
    table = getattr(model, "table", None)
    if table is None:
        raise UserError(
            f"path.orientation: model {getattr(model, 'label', '?')} has no DH hand frame; the hand orientation "
            f"needs a DH model (santos15, santos21 or a model=dh table)"
        )
    return frame_poses(table, np.asarray(q, dtype=float)[None, :])[0]
