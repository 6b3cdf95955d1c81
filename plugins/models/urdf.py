"""The URDF model plugin: a serial chain read from a URDF file with pytorch-kinematics.

The chain runs from ``base_link`` to ``tip_link``; its joints are the movable
(revolute, continuous, prismatic) joints on that path, base to tip, and the
fixed joints between them are kept as fixed transforms. ``base_link``'s frame
is the model's base (world) frame.

Lengths: a URDF is in metres; the model works in centimetres. ``length_unit``
(default ``"m"``) says what the file uses, and every length (joint origins,
prismatic limits) is scaled to cm when the chain is built, so prismatic joint
values are in cm and revolute ones in rad like every other model.

Precision and conventions: pytorch-kinematics' URDF reader turns each
``<origin>`` into a float32 transform (roll-pitch-yaw through a float32
quaternion) and gives a joint without ``<axis>`` the z axis. The chain built
here keeps pytorch-kinematics' structure (``pk.build_serial_chain_from_urdf``)
but recomputes every joint origin and axis from the URDF in float64, scaled to
cm, and gives a joint without ``<axis>`` the URDF default axis (1, 0, 0)
(ROS ``urdf/XML/joint``); forward kinematics and the Jacobian are then
pytorch-kinematics' own, in float64.

A URDF is not a DH table: :attr:`URDFModel.dh` lists the joints with their types
and NaN for ``theta, d, a, alpha``.
"""

from __future__ import annotations

import codecs
import math
import re
import xml.parsers.expat
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pandas as pd
import pytorch_kinematics as pk
import torch
from motionpred.framework.checks import one_of
from motionpred.framework.config.input_files import file_problem, read_bytes_limited
from motionpred.framework.config.limits import MAX_JOINTS, MAX_MODEL_FILE_BYTES, MAX_URDF_FILE_JOINTS
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.errors import UserError
from motionpred.framework.model import BODY_PARTS, KinematicModel
from motionpred.framework.registry import register

#: Accepted ``length_unit`` values and their size in cm.
LENGTH_UNITS = {"m": 100.0, "dm": 10.0, "cm": 1.0, "mm": 0.1}
_MOVABLE = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
_SUPPORTED = set(_MOVABLE) | {"fixed"}
#: The URDF default joint axis.
URDF_DEFAULT_AXIS = (1.0, 0.0, 0.0)
#: An XML declaration (``<?xml version="1.0" encoding="utf-8"?>``) at the start of a file, after an optional BOM.
_DECLARATION = re.compile(rb"\A(?:\xef\xbb\xbf)?\s*<\?xml\b[^>]*\?>")
_ENCODING = re.compile(rb"""encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""")


@register("model", "urdf")
class URDFModel(KinematicModel):
    """A serial chain from ``base_link`` to ``tip_link`` of a URDF file.

    Parameters
    ----------
    label : str
        The model's name.
    file : str
        Path to the URDF file. A relative path is looked up in the current
        directory first, then in the built-in model folder ``conf/model/``
        (so ``file: urdf/three_link_arm.urdf`` in ``conf/model/urdf_example.yaml``
        works from any directory).
    base_link, tip_link : str
        Links of the URDF where the chain starts (the model's base frame) and ends.
    tool : sequence of 3 floats
        The end-effector point in the ``tip_link`` frame, cm (default the link origin).
    neutral : sequence of n floats, optional
        The neutral posture, deg for revolute and cm for prismatic joints
        (default 0, moved into the limits where 0 lies outside them).
    weights : sequence of n floats, optional
        Discomfort weights, >= 0 (default 1).
    parts : sequence of n str, optional
        Body part of each joint, one of :data:`motionpred.framework.model.BODY_PARTS` or
        ``"other"`` (the default).
    length_unit : str
        Unit of lengths in the file: ``"m"`` (default, the URDF standard),
        ``"dm"``, ``"cm"`` or ``"mm"``.
    backend : str
        Only ``"pytorch_kinematics"`` (accepted so that a ``backend`` override
        given to every model fails with a clear message instead of a TypeError).
    device : str
        Torch device for the chain.
    description, sources : str, optional
        Free text kept with the model.

    Joint limits come from the URDF ``<limit lower upper>`` of each joint;
    a ``continuous`` joint gets [-pi, pi].
    """

    def __init__(
        self,
        label: str,
        file: str,
        base_link: str,
        tip_link: str,
        tool: Sequence[float] = (0.0, 0.0, 0.0),
        neutral: Sequence[float] | None = None,
        weights: Sequence[float] | None = None,
        parts: Sequence[str] | None = None,
        length_unit: str = "m",
        backend: str = "pytorch_kinematics",
        device: str = "cpu",
        description: str = "",
        sources: str = "",
    ) -> None:
        self.label = label
        self.description = description
        self.sources = sources
        where = f"model {label}"
        self.length_unit = one_of(f"{where}: length_unit", length_unit, LENGTH_UNITS)
        if backend != "pytorch_kinematics":
            raise UserError(
                f"{where}: backend {backend!r} is not available for a URDF model; accepted: pytorch_kinematics"
            )
        self.backend = backend
        scale = LENGTH_UNITS[length_unit]
        self.file = resolve_file(label, file)
        data = read_urdf_text(label, self.file)
        #: The URDF text, kept so that a problem record can carry the model (its DH columns are NaN).
        self.urdf_text = data
        robot = _parse(label, self.file, data)
        self.base_link = str(base_link)
        self.tip_link = str(tip_link)
        path = _joint_path(label, self.file.name, robot, self.base_link, self.tip_link)
        movable = [joint for joint in path if joint.type in _MOVABLE]
        if len(movable) > MAX_JOINTS:
            raise UserError(
                f"{where}: the chain from {self.base_link!r} to {self.tip_link!r} has {len(movable)} movable "
                f"joints; at most {MAX_JOINTS} are accepted (motionpred.framework.config.limits.MAX_JOINTS)"
            )
        if not movable:
            raise UserError(
                f"{where}: no movable joint between base_link {self.base_link!r} and tip_link {self.tip_link!r}"
                f" in {self.file.name}"
            )
        self.joint_names = [joint.name for joint in movable]
        self.joint_types = [_MOVABLE[joint.type] for joint in movable]
        lower, upper = zip(*(_limits(label, joint, scale) for joint in movable))
        self.lower = np.array(lower)
        self.upper = np.array(upper)
        self.tool = _floats(label, "tool", tool, 3)
        self.neutral = self._neutral(neutral)
        self.weights = np.ones(self.dof) if weights is None else _floats(label, "weights", weights, self.dof)
        if np.any(self.weights < 0):
            raise UserError(f"{where}: weights must be >= 0; got {list(weights or ())!r}")
        self.parts = self._parts(parts)

        self.device = torch.device(device)
        self.dtype = torch.float64
        self.chain = _build_chain(robot, data, self.base_link, self.tip_link, scale, self.dtype, self.device)
        if self.chain.get_joint_parameter_names() != self.joint_names:
            raise RuntimeError(
                f"pytorch-kinematics joint order {self.chain.get_joint_parameter_names()} differs from the URDF path"
                f" {self.joint_names}"
            )
        self._tip_index = int(self.chain.frame_to_idx[self.tip_link])
        # joint_positions: the base link, the joints 2..n (where they sit before they move), the tip link
        self._joint_frames = torch.tensor(
            [self.chain.frame_to_idx[joint.child] for joint in movable[1:]], dtype=torch.long, device=self.device
        )
        axes = [self.chain.find_frame(joint.child).joint.axis for joint in movable[1:]]
        self._joint_axes = (torch.stack(axes) if axes else torch.zeros(0, 3)).to(dtype=self.dtype, device=self.device)
        self._joint_prismatic = torch.tensor(
            [kind == "prismatic" for kind in self.joint_types[1:]], dtype=torch.bool, device=self.device
        )
        self._base_index = int(self.chain.frame_to_idx[self.base_link])
        self._tool = torch.as_tensor(self.tool, dtype=self.dtype, device=self.device)

    @property
    def dh(self) -> pd.DataFrame:
        """The joints with their types; ``theta, d, a, alpha`` are NaN since a URDF is not a DH table."""
        nan = np.full(self.dof, np.nan)
        return pd.DataFrame(
            {"joint": self.joint_names, "type": self.joint_types, "theta": nan, "d": nan, "a": nan, "alpha": nan}
        )

    # -- torch entries (postures (T, n) -> tensors on self.device) -----------

    def as_tensor(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """Postures (T, n) as a float64 tensor on the model's device."""
        if isinstance(q, np.ndarray) and not q.flags.writeable:
            q = q.copy()  # torch warns on (and may not own) read-only arrays
        return torch.as_tensor(q, dtype=self.dtype, device=self.device)

    def hand_positions_torch(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """(T, n) -> (T, 3) tensor, cm."""
        tip = self.chain.forward_kinematics_tensor(self.as_tensor(q))[self._tip_index]
        return tip[:, :3, :3] @ self._tool + tip[:, :3, 3]

    def hand_jacobians_torch(self, q: np.ndarray | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(T, n) -> (T, 3) tensor cm, (T, 3, n) tensor (pytorch-kinematics' Jacobian at the tool point)."""
        jac, pose = self.chain.jacobian(self.as_tensor(q), locations=self._tool, ret_eef_pose=True)
        return pose[:, :3, 3], jac[:, :3, :]

    def frame_origins_torch(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """(T, n) -> (T, n+1, 3) tensor, cm: points along the chain, as the DH frame origins 0..n are.

        Point 0 is the ``base_link`` origin, point k (1 <= k < n) the place of
        joint k+1 (its child frame's origin with that joint at zero: a
        prismatic joint's own travel belongs to the next segment), point n the
        ``tip_link`` origin; segment k-1 -> k is then the link that joint k moves.
        """
        q = self.as_tensor(q)
        transforms = self.chain.forward_kinematics_tensor(q)
        joints = transforms[self._joint_frames]  # (n-1, T, 4, 4)
        axes = torch.einsum("jtab,jb->jta", joints[:, :, :3, :3], self._joint_axes)
        travel = torch.where(
            self._joint_prismatic[:, None], q[:, 1:].T, torch.zeros((), dtype=q.dtype, device=q.device)
        )
        places = joints[:, :, :3, 3] - travel[..., None] * axes
        points = torch.cat(
            [transforms[self._base_index, None, :, :3, 3], places, transforms[self._tip_index, None, :, :3, 3]], dim=0
        )
        return points.transpose(0, 1)

    def _hand_positions(self, q: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return _numpy(self.hand_positions_torch(q))

    def _hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with torch.no_grad():
            x, jac = self.hand_jacobians_torch(q)
            return _numpy(x), _numpy(jac)

    def _frame_origins(self, q: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return _numpy(self.frame_origins_torch(q))

    # -- config checks -------------------------------------------------------

    def _to_joint_units(self, values: np.ndarray) -> np.ndarray:
        return np.where(self.revolute, np.radians(values), values)

    def _neutral(self, neutral: Sequence[float] | None) -> np.ndarray:
        if neutral is None:
            return np.clip(np.zeros(self.dof), self.lower, self.upper)
        values = _floats(self.label, "neutral", neutral, self.dof)
        result = self._to_joint_units(values)
        outside = [
            name
            for name, value, low, high in zip(self.joint_names, result, self.lower, self.upper)
            if not low <= value <= high
        ]
        if outside:
            raise UserError(
                f"model {self.label}: neutral {list(neutral)!r} (deg/cm) lies outside the URDF limits"
                f" for joint(s) {', '.join(outside)}"
            )
        return result

    def _parts(self, parts: Sequence[str] | None) -> list[str]:
        if parts is None:
            return ["other"] * self.dof
        if isinstance(parts, str) or len(parts) != self.dof:
            raise UserError(f"model {self.label}: parts must be a list of {self.dof} names; got {parts!r}")
        accepted = BODY_PARTS + ("other",)
        for part in parts:
            if part not in accepted:
                raise UserError(f"model {self.label}: part {part!r} is not known; accepted: {', '.join(accepted)}")
        return [str(part) for part in parts]


def resolve_file(label: str, file: str | Path) -> Path:
    """The URDF path: as given if absolute, else relative to the current directory, else to ``conf/model/``."""
    given = Path(str(file)).expanduser()
    candidates = [given] if given.is_absolute() else [Path.cwd() / given, CONF_DIR / "model" / given]
    for candidate in candidates:
        problem = file_problem(candidate, MAX_MODEL_FILE_BYTES)
        if problem is None:
            return candidate.resolve()
        if problem != "does not exist":
            raise UserError(f"model {label}: file {str(candidate)!r} {problem}")
    looked = " or ".join(str(candidate) for candidate in candidates)
    raise UserError(f"model {label}: file {str(file)!r} does not exist (looked for {looked})")


def read_urdf_text(label: str, path: Path) -> str:
    """A URDF file's text, decoded as its XML declaration says (UTF-8 without one), the declaration left out.

    pytorch-kinematics' parser (lxml) refuses a text string that still carries an encoding
    declaration, which most ROS URDFs have; the text after it is the same document.
    """
    what = f"model {label}: file {path}"
    data = read_bytes_limited(what, path, MAX_MODEL_FILE_BYTES)
    declaration = _DECLARATION.match(data)
    declared = _ENCODING.search(declaration.group()) if declaration else None
    encoding = declared.group(1).decode("ascii") if declared else "UTF-8"
    try:
        codecs.lookup(encoding)
    except LookupError:
        raise UserError(f"{what} declares the unknown encoding {encoding!r}") from None
    start = declaration.end() if declaration else 0
    try:
        text = data[start:].decode("utf-8-sig" if encoding.lower().replace("_", "-") == "utf-8" else encoding)
    except UnicodeDecodeError as error:
        offset = start + error.start
        raise UserError(
            f"{what} is not {encoding} text (byte {data[offset]:#04x} at offset {offset}); save it as "
            f'UTF-8 or declare its encoding, e.g. <?xml version="1.0" encoding="ISO-8859-1"?>'
        ) from None
    return text


def robot_joint_count(data: str) -> int:
    """The ``<joint>`` elements directly under ``<robot>`` (scanned with expat; 0 for malformed XML)."""
    parser = xml.parsers.expat.ParserCreate()
    depth = 0
    count = 0

    def start(name: str, _: Any) -> None:
        nonlocal depth, count
        depth += 1
        count += depth == 2 and name == "joint"

    def end(_: str) -> None:
        nonlocal depth
        depth -= 1

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError:  # the URDF parser reports it
        return count
    return count


def _parse(label: str, path: Path, data: str) -> Any:
    if declares_dtd(data):
        raise UserError(
            f"model {label}: file {path} declares a DTD (<!DOCTYPE ...>), which is refused: its "
            f"entities could read other files or grow without bound, and a URDF needs none"
        )
    joints = robot_joint_count(data)
    if joints > MAX_URDF_FILE_JOINTS:
        raise UserError(
            f"model {label}: file {path} has {joints} joints; at most {MAX_URDF_FILE_JOINTS} are accepted "
            f"(motionpred.framework.config.limits.MAX_URDF_FILE_JOINTS: the chain builder recurses once per joint)"
        )
    try:
        robot = pk.URDF.from_xml_string(data)
    except Exception as error:  # the parser raises several types (ParseError, AssertionError, ...)
        reason = " ".join(str(error).split()) or type(error).__name__
        raise UserError(f"model {label}: file {path} is not a valid URDF: {reason}") from None
    for joint in robot.joints:
        if joint.type not in _SUPPORTED:
            raise UserError(
                f"model {label}: joint {joint.name!r} of {path.name} has type {joint.type!r};"
                f" accepted: {', '.join(sorted(_SUPPORTED))}"
            )
    return robot


class _DoctypeFound(Exception):
    """Stops the expat scan at the first DTD."""


def declares_dtd(data: str) -> bool:
    """Whether an XML text has a document type declaration (scanned with expat, which fetches nothing)."""
    parser = xml.parsers.expat.ParserCreate()

    def found(*_: Any) -> None:
        raise _DoctypeFound

    parser.StartDoctypeDeclHandler = found
    try:
        parser.Parse(data, True)
    except _DoctypeFound:
        return True
    except xml.parsers.expat.ExpatError:  # malformed XML: the URDF parser reports it
        return False
    return False


def _joint_path(label: str, file_name: str, robot: Any, base_link: str, tip_link: str) -> list[Any]:
    """The URDF joints from ``base_link`` down to ``tip_link``, base first."""
    links = [link.name for link in robot.links]
    for field, name in (("base_link", base_link), ("tip_link", tip_link)):
        if name not in robot.link_map:
            raise UserError(f"model {label}: {field} {name!r} is not a link of {file_name}; links: {', '.join(links)}")
    path = []
    link = tip_link
    while link != base_link:
        if link not in robot.parent_map:
            raise UserError(f"model {label}: tip_link {tip_link!r} is not below base_link {base_link!r} in {file_name}")
        joint_name, link = robot.parent_map[link]
        path.append(robot.joint_map[joint_name])
    path.reverse()
    for joint in path:
        if joint.mimic is not None:
            raise UserError(f"model {label}: joint {joint.name!r} of {file_name} is a mimic joint; not supported")
    return path


def _limits(label: str, joint: Any, scale: float) -> tuple[float, float]:
    if joint.type == "continuous":
        return -math.pi, math.pi
    if joint.limit is None or joint.limit.lower is None or joint.limit.upper is None:
        raise UserError(
            f"model {label}: joint {joint.name!r} has no <limit lower upper>; a {joint.type} joint needs one"
        )
    lower, upper = float(joint.limit.lower), float(joint.limit.upper)
    if joint.type == "prismatic":
        lower, upper = lower * scale, upper * scale
    if not lower < upper:
        raise UserError(
            f"model {label}: joint {joint.name!r} has limit lower {joint.limit.lower:g} >= upper {joint.limit.upper:g}"
        )
    return lower, upper


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The URDF rotation of roll-pitch-yaw (fixed x, y, z axes): ``Rz(yaw) Ry(pitch) Rx(roll)``, float64."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def origin_matrix(origin: Any, scale: float) -> np.ndarray:
    """A URDF ``<origin>`` (or None) as a float64 4x4 pose, translation scaled by ``scale``."""
    pose = np.eye(4)
    if origin is not None:
        pose[:3, :3] = rpy_matrix(origin.rpy if origin.rpy is not None else (0.0, 0.0, 0.0))
        pose[:3, 3] = np.asarray(origin.xyz if origin.xyz is not None else (0.0, 0.0, 0.0), dtype=float) * scale
    return pose


def _build_chain(
    robot: Any, data: str, base_link: str, tip_link: str, scale: float, dtype: torch.dtype, device: torch.device
) -> pk.SerialChain:
    """pytorch-kinematics' serial chain of the URDF, with float64 origins and axes in cm (see the module docstring)."""
    serial = pk.build_serial_chain_from_urdf(data, tip_link, base_link)

    def transform(matrix: np.ndarray) -> pk.Transform3d:
        return pk.Transform3d(matrix=torch.as_tensor(matrix, dtype=dtype, device=device), dtype=dtype, device=device)

    for name in serial.get_frame_names(exclude_fixed=False):
        frame = serial.find_frame(name)
        joint = robot.joint_map.get(frame.joint.name) if frame.joint.name is not None else None
        if joint is None:  # the root frame: pytorch-kinematics resets it to identity
            frame.joint.axis = frame.joint.axis.to(dtype=dtype, device=device)
            continue
        frame.joint.offset = transform(origin_matrix(joint.origin, scale))
        axis = np.asarray(joint.axis if joint.axis is not None else URDF_DEFAULT_AXIS, dtype=float)
        frame.joint.axis = torch.as_tensor(axis / np.linalg.norm(axis), dtype=dtype, device=device)
        link = robot.link_map[frame.link.name]
        frame.link.offset = None if link.origin is None else transform(origin_matrix(link.origin, scale))
        if frame.joint.joint_type == "prismatic" and frame.joint.limits is not None:
            frame.joint.limits = tuple(value * scale for value in frame.joint.limits)
    return pk.SerialChain(serial, tip_link, dtype=dtype, device=device)


def _floats(label: str, field: str, values: Any, count: int) -> np.ndarray:
    try:
        vector = np.array([float(value) for value in values])
    except (TypeError, ValueError):
        raise UserError(f"model {label}: {field} must be {count} numbers; got {values!r}") from None
    if vector.shape != (count,) or not np.all(np.isfinite(vector)):
        raise UserError(f"model {label}: {field} must be {count} finite numbers; got {list(values)!r}")
    return vector


def _numpy(tensor: torch.Tensor) -> np.ndarray:
    return tensor.detach().to("cpu", torch.float64).numpy()
