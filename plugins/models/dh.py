"""The Denavit-Hartenberg model plugin: a chain given as a table in its YAML file."""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np
from motionpred.framework.checks import vector3
from motionpred.framework.config.limits import MAX_JOINTS, MAX_POSITION_CM
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.dh import JOINT_TYPES, PRISMATIC, DHTable, NumpyKinematics
from motionpred.framework.kinematics.dh_chain_model import DHChainModel
from motionpred.framework.model import BODY_PARTS
from motionpred.framework.registry import register

BACKENDS = ("numpy", "pytorch_kinematics")
_JOINT_FIELDS = {"name", "type", "theta", "d", "a", "alpha", "lower", "upper", "neutral", "weight", "part"}


@register("model", "dh")
class DHModel(DHChainModel):
    """A serial chain in standard DH form, read from a model YAML file.

    Parameters
    ----------
    label : str
        The model's name.
    joints : list of mappings
        One per joint, base to hand: ``name``, ``type`` (revolute or prismatic),
        ``theta`` and ``alpha`` (deg), ``d`` and ``a`` (cm), ``lower``,
        ``upper`` and ``neutral`` (deg for revolute, cm for prismatic joints),
        ``weight`` (discomfort weight, default 1) and ``part`` (one of
        :data:`motionpred.framework.model.BODY_PARTS`).
    tool : sequence of 3 floats
        The end-effector point in the last frame, cm.
    base_rpy : sequence of 3 floats, optional
        Roll, pitch, yaw (deg, fixed x-y-z axes) of frame 0 in the world frame.
    base_xyz : sequence of 3 floats, optional
        Origin of frame 0 in the world frame, cm.
    backend : str
        ``"numpy"`` (default) or ``"pytorch_kinematics"``.
    device : str
        Torch device for the pytorch-kinematics backend.
    description, sources : str, optional
        Free text kept with the model.
    postures : mapping of str to sequence of floats, optional
        Named postures (e.g. ``rest``, ``hanging``), n joint values each (deg for revolute,
        cm for prismatic joints) within the limits; ``initial_posture`` may name them.
    """

    def __init__(
        self,
        label: str,
        joints: Sequence[dict[str, Any]],
        tool: Sequence[float],
        base_rpy: Sequence[float] = (0.0, 0.0, 0.0),
        base_xyz: Sequence[float] = (0.0, 0.0, 0.0),
        backend: str = "numpy",
        device: str = "cpu",
        description: str = "",
        sources: str = "",
        postures: Mapping[str, Sequence[float]] | None = None,
    ) -> None:
        self.label = label
        self.description = description
        self.sources = sources
        if isinstance(joints, (str, bytes)) or not isinstance(joints, Sequence):
            raise UserError(f"model {label}: joints must be a list of joint rows (mappings); got {joints!r}")
        if len(joints) > MAX_JOINTS:
            raise UserError(
                f"model {label}: {len(joints)} joints; at most {MAX_JOINTS} are accepted "
                f"(motionpred.framework.config.limits.MAX_JOINTS)"
            )
        rows = [_parse_joint(label, index, row) for index, row in enumerate(joints)]
        if not rows:
            raise UserError(f"model {label}: 'joints' is empty; give at least one joint row")
        self.joint_names = [row["name"] for row in rows]
        repeated = sorted({name for name in self.joint_names if self.joint_names.count(name) > 1})
        if repeated:
            raise UserError(
                f"model {label}: joint name(s) {', '.join(map(repr, repeated))} given more than once; each joint "
                f"needs a name of its own (trajectory.csv has a column per joint name)"
            )
        self.joint_types = [row["type"] for row in rows]
        self.parts = [row["part"] for row in rows]
        self.lower = np.array([row["lower"] for row in rows])
        self.upper = np.array([row["upper"] for row in rows])
        self.neutral = np.array([row["neutral"] for row in rows])
        self.weights = np.array([row["weight"] for row in rows])
        self.tool = vector3(f"model {label}: tool", tool, unit=None)
        self.table = DHTable(
            theta=np.array([row["theta"] for row in rows]),
            d=np.array([row["d"] for row in rows]),
            a=np.array([row["a"] for row in rows]),
            alpha=np.array([row["alpha"] for row in rows]),
            prismatic=np.array([row["type"] == PRISMATIC for row in rows]),
            tool=self.tool,
            base=base_pose(
                vector3(f"model {label}: base_xyz", base_xyz, unit=None),
                np.radians(vector3(f"model {label}: base_rpy", base_rpy, unit=None)),
            ),
        )
        self.backend = backend
        self.kinematics = _make_backend(label, self.table, backend, device)
        self.postures = {
            str(name): _parse_posture(label, str(name), values, self) for name, values in (postures or {}).items()
        }


def _parse_posture(label: str, name: str, values: Any, model: DHModel) -> np.ndarray:
    """A named posture of the YAML (deg, cm) in rad/cm, checked against the joints' count and limits."""
    where = f"model {label}: postures.{name}"
    try:
        raw = np.array([float(value) for value in values])
    except (TypeError, ValueError):
        raise UserError(f"{where} must be a list of {model.dof} numbers (deg; cm for prismatic joints)") from None
    if raw.shape != (model.dof,) or not np.all(np.isfinite(raw)):
        raise UserError(f"{where} must list {model.dof} finite joint values (deg; cm for prismatic joints)")
    posture = np.where(model.revolute, np.radians(raw), raw)
    outside = np.flatnonzero((posture < model.lower - 1e-12) | (posture > model.upper + 1e-12))
    if outside.size:
        raise UserError(f"{where}: joint {model.joint_names[outside[0]]} = {raw[outside[0]]:g} lies outside its limits")
    return posture


def base_pose(xyz: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    """A 4x4 pose from a translation (cm) and roll-pitch-yaw angles (rad, R = Rz(yaw) Ry(pitch) Rx(roll))."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    pose = np.eye(4)
    pose[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    pose[:3, 3] = xyz
    return pose


def _make_backend(label: str, table: DHTable, backend: str, device: str) -> Any:
    if backend == "numpy":
        return NumpyKinematics(table)
    if backend == "pytorch_kinematics":
        from motionpred.framework.kinematics.dh_torch import TorchKinematics

        return TorchKinematics(table, device=device)
    raise UserError(f"model {label}: backend {backend!r} is not known; accepted: {', '.join(BACKENDS)}")


def _parse_joint(label: str, index: int, row: Any) -> dict[str, Any]:
    where = f"model {label}: joints[{index}]"
    if not isinstance(row, dict) and not hasattr(row, "keys"):
        raise UserError(f"{where} must be a mapping with fields {', '.join(sorted(_JOINT_FIELDS))}; got {row!r}")
    row = dict(row)
    unknown = set(row) - _JOINT_FIELDS
    if unknown:
        raise UserError(
            f"{where}: unknown field(s) {', '.join(sorted(unknown))}; accepted: {', '.join(sorted(_JOINT_FIELDS))}"
        )
    name = str(row.get("name", f"q{index + 1}"))
    where = f"model {label}: joint {name!r}"
    kind = row.get("type", "revolute")
    if kind not in JOINT_TYPES:
        raise UserError(f"{where}: type {kind!r} is not known; accepted: {', '.join(JOINT_TYPES)}")
    for field in ("lower", "upper"):
        if field not in row:
            raise UserError(f"{where}: field '{field}' is missing")
    values: dict[str, float] = {}
    defaults = {"theta": 0.0, "d": 0.0, "a": 0.0, "alpha": 0.0, "neutral": 0.0, "weight": 1.0}
    for field in ("theta", "d", "a", "alpha", "lower", "upper", "neutral", "weight"):
        raw = row.get(field, defaults.get(field))
        try:
            value = float(raw)
        except (TypeError, ValueError):
            raise UserError(f"{where}: {field} must be a number; got {raw!r}") from None
        if not math.isfinite(value):
            raise UserError(f"{where}: {field} must be finite; got {raw!r}")
        if field in ("d", "a") and abs(value) > MAX_POSITION_CM:
            raise UserError(
                f"{where}: {field} must be at most {MAX_POSITION_CM:g} cm in size "
                f"(motionpred.framework.config.limits.MAX_POSITION_CM); got {raw!r}"
            )
        values[field] = value
    angular = kind != PRISMATIC
    to_joint = math.radians if angular else float
    joint_unit = "deg" if angular else "cm"
    if values["lower"] >= values["upper"]:
        raise UserError(
            f"{where}: lower ({values['lower']:g} {joint_unit}) must be below upper ({values['upper']:g} {joint_unit})"
        )
    if not values["lower"] <= values["neutral"] <= values["upper"]:
        raise UserError(
            f"{where}: neutral {values['neutral']:g} {joint_unit} lies outside the limits"
            f" [{values['lower']:g}, {values['upper']:g}]"
        )
    if values["weight"] < 0:
        raise UserError(f"{where}: weight must be >= 0; got {values['weight']:g}")
    part = str(row.get("part", "other"))
    if part not in BODY_PARTS + ("other",):
        raise UserError(f"{where}: part {part!r} is not known; accepted: {', '.join(BODY_PARTS + ('other',))}")
    return {
        "name": name,
        "type": kind,
        "part": part,
        "theta": math.radians(values["theta"]),
        "d": values["d"],
        "a": values["a"],
        "alpha": math.radians(values["alpha"]),
        "lower": to_joint(values["lower"]),
        "upper": to_joint(values["upper"]),
        "neutral": to_joint(values["neutral"]),
        "weight": values["weight"],
    }
