"""de Leva's segments placed on a DH chain: which body carries each, its centre of mass and inertia.

The arm's segments ride on the arm's joints: the upper arm (shoulder centre to
elbow centre) on the body after the last ``shoulder`` joint, the forearm (elbow
to wrist centre) on the body after the last ``forearm`` joint (else the last
``elbow`` one), the hand (from the wrist centre toward the hand point, de Leva's
wrist-to-third-metacarpal length) on the last body. The joint centres are the
model's own (frame origins), so the arm's lengths are the model's; the hand's
length, the trunk's and the head's come from the table scaled by stature.

The rest of the body above the torso centre is carried by the spine: the middle
trunk (xiphoid to omphalion), the upper trunk (cervicale to xiphoid), the head
with the neck and the other arm (hanging, at the shoulder mirrored to the other
side) are placed along the base's vertical at the neutral posture, the torso
centre at the omphalion (the L3/L4 level), and each rides on the body after the
highest ``torso`` joint at or below its centre of mass (the other arm: on the
body after the last ``torso`` joint, which carries the shoulder girdle). The lower trunk lies
below the torso centre and moves with the base: it takes no joint torque.

Principal axes: longitudinal along the segment, sagittal along the base's x
(forward) made normal to it at the neutral posture, transverse the third.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.dynamics.anthropometry import Subject
from motionpred.framework.kinematics.dh import DHTable, frame_poses
from motionpred.framework.model import KinematicModel

CM = 0.01  # m per cm


@dataclass(frozen=True)
class PlacedSegment:
    """A segment on the chain.

    Attributes
    ----------
    name : str
    mass_kg : float
    body : int
        The DH frame (1..n) it moves with; 0: the base (no joint carries it).
    com : ndarray, shape (3,)
        Centre of mass in that frame, m.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass in that frame's axes, kg m^2.
    """

    name: str
    mass_kg: float
    body: int
    com: np.ndarray
    inertia: np.ndarray


def dh_segments(model: KinematicModel, table: DHTable, subject: Subject) -> list[PlacedSegment]:
    """de Leva's segments of ``subject`` on the DH chain ``table`` of ``model`` (see the module docstring)."""
    neutral = model.neutral[None, :]
    poses = frame_poses(table, neutral)[0]
    poses[:, :3, 3] *= CM
    origins = poses[:, :3, 3]
    hand_point = (poses[-1] @ np.append(table.tool * CM, 1.0))[:3]
    first = {part: _first(model.parts, part) for part in ("shoulder", "elbow", "wrist")}
    placed: list[tuple[str, float, np.ndarray, np.ndarray, int]] = []
    shoulder = origins[first["shoulder"]] if first["shoulder"] is not None else None
    elbow = origins[first["elbow"]] if first["elbow"] is not None else None
    wrist = origins[first["wrist"]] if first["wrist"] is not None else None
    if shoulder is not None and elbow is not None:
        body = (_last(model.parts, "shoulder") or 0) + 1
        placed.append(("upper_arm", *_limb(subject, "upper_arm", shoulder, elbow, None), body))
    if elbow is not None and wrist is not None:
        carrier = _last(model.parts, "forearm")
        body = (carrier if carrier is not None else (_last(model.parts, "elbow") or 0)) + 1
        placed.append(("forearm", *_limb(subject, "forearm", elbow, wrist, None), body))
    if wrist is not None:
        placed.append(("hand", *_limb(subject, "hand", wrist, hand_point, subject.table_length("hand")), model.dof))
    placed.extend(_trunk(model, subject, origins, shoulder, elbow, wrist))
    return [_in_body_frame(name, mass, com, inertia, body, poses[body]) for name, mass, com, inertia, body in placed]


def body_inertials(segments: list[PlacedSegment], dof: int) -> list[tuple[float, np.ndarray, np.ndarray] | None]:
    """The segments lumped per DH frame 0..n: (mass kg, centre of mass m, inertia about it kg m^2) in that
    frame's axes, or None for a frame that carries none."""
    bodies: list[tuple[float, np.ndarray, np.ndarray] | None] = []
    for body in range(dof + 1):
        parts = [(s.mass_kg, s.com, s.inertia) for s in segments if s.body == body]
        bodies.append(lumped(parts) if parts else None)
    return bodies


def loaded_inertials(
    model: KinematicModel, table: DHTable, subject: Subject, segments: list[PlacedSegment], load_kg: float
) -> list[tuple[float, np.ndarray, np.ndarray] | None]:
    """:func:`body_inertials` with ``load_kg`` as a point mass at the grip (:func:`hand_grip`) lumped into the last
    frame's body; the caller has checked that a loaded model has a hand frame."""
    bodies = body_inertials(segments, table.dof)
    if load_kg > 0.0:
        parts = [(load_kg, hand_grip(model, table, subject), np.zeros((3, 3)))]
        bodies[-1] = lumped(parts + ([bodies[-1]] if bodies[-1] is not None else []))
    return bodies


def hand_grip(model: KinematicModel, table: DHTable, subject: Subject) -> np.ndarray | None:
    """Where a DH model holds a load: the hand's centre of mass in the last frame, m; None without a wrist joint."""
    hand = [segment for segment in dh_segments(model, table, subject) if segment.name == "hand"]
    return hand[0].com if hand else None


def _first(parts: list[str], part: str) -> int | None:
    return next((index for index, name in enumerate(parts) if name == part), None)


def _last(parts: list[str], part: str) -> int | None:
    indices = [index for index, name in enumerate(parts) if name == part]
    return indices[-1] if indices else None


def _principal_inertia(mass: float, length: float, row, axis: np.ndarray) -> np.ndarray:
    """The inertia tensor (3, 3), world axes, of a segment whose long axis is ``axis``."""
    axis = axis / np.linalg.norm(axis)
    forward = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    sagittal = forward - axis * (forward @ axis)
    sagittal /= np.linalg.norm(sagittal)
    transverse = np.cross(axis, sagittal)
    radii = np.array([row.r_sagittal, row.r_transverse, row.r_longitudinal]) * length
    axes = np.column_stack([sagittal, transverse, axis])
    return mass * (axes * radii**2) @ axes.T


def _limb(
    subject: Subject, name: str, proximal: np.ndarray, distal: np.ndarray, length: float | None
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass (world, m) and inertia (world axes) of a limb segment from ``proximal`` toward ``distal``."""
    row = subject.segment(name)
    span = distal - proximal
    length = float(np.linalg.norm(span)) if length is None else length
    axis = span / np.linalg.norm(span)
    mass = subject.segment_mass(name)
    return mass, proximal + row.com * length * axis, _principal_inertia(mass, length, row, axis)


def _trunk(
    model: KinematicModel,
    subject: Subject,
    origins: np.ndarray,
    shoulder: np.ndarray | None,
    elbow: np.ndarray | None,
    wrist: np.ndarray | None,
) -> list[tuple[str, float, np.ndarray, np.ndarray, int]]:
    """The middle and upper trunk, the head and the other arm, each on the spine body below its centre of mass."""
    base = origins[0]
    up = np.array([0.0, 0.0, 1.0])
    lengths = {name: subject.table_length(name) for name in ("middle_trunk", "upper_trunk", "head")}
    top = 0.0
    pieces = []
    for name in ("middle_trunk", "upper_trunk", "head"):
        row = subject.segment(name)
        top += lengths[name]
        mass = subject.segment_mass(name)
        com = base + up * (top - row.com * lengths[name])
        pieces.append((name, mass, com, _principal_inertia(mass, lengths[name], row, up)))
    if shoulder is not None:
        pieces.append(("other_arm", *_other_arm(subject, shoulder, elbow, wrist)))
    torso = [index for index, part in enumerate(model.parts) if part == "torso"]
    placed = []
    for name, mass, com, inertia in pieces:
        # the other arm hangs from the shoulder girdle: it rides on the thorax wherever its centre of mass lies
        height = np.inf if name == "other_arm" else com[2] + 1e-12
        below = [index for index in torso if origins[index][2] <= height]
        placed.append((name, mass, com, inertia, below[-1] + 1 if below else 0))
    return placed


def _other_arm(
    subject: Subject, shoulder: np.ndarray, elbow: np.ndarray | None, wrist: np.ndarray | None
) -> tuple[float, np.ndarray, np.ndarray]:
    """The other arm hanging straight down from the shoulder mirrored across the midline: one lumped segment."""
    top = shoulder * np.array([1.0, -1.0, 1.0])
    upper = float(np.linalg.norm(elbow - shoulder)) if elbow is not None else subject.table_length("upper_arm")
    fore = float(np.linalg.norm(wrist - elbow)) if elbow is not None and wrist is not None else None
    fore = subject.table_length("forearm") if fore is None else fore
    down = np.array([0.0, 0.0, -1.0])
    offsets = {"upper_arm": 0.0, "forearm": upper, "hand": upper + fore}
    lengths = {"upper_arm": upper, "forearm": fore, "hand": subject.table_length("hand")}
    parts = []
    for name, start in offsets.items():
        row = subject.segment(name)
        mass = subject.segment_mass(name)
        com = top + down * (start + row.com * lengths[name])
        parts.append((mass, com, _principal_inertia(mass, lengths[name], row, down)))
    return lumped(parts)


def lumped(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """One rigid body of several: total mass, centre of mass and inertia about it (parallel axes)."""
    mass = float(sum(part[0] for part in parts))
    com = sum((part[0] * part[1] for part in parts), np.zeros(3)) / mass
    inertia = np.zeros((3, 3))
    for part_mass, part_com, part_inertia in parts:
        r = part_com - com
        inertia += part_inertia + part_mass * (r @ r * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def _in_body_frame(
    name: str, mass: float, com: np.ndarray, inertia: np.ndarray, body: int, pose: np.ndarray
) -> PlacedSegment:
    rotation, origin = pose[:3, :3], pose[:3, 3]
    return PlacedSegment(name, mass, body, rotation.T @ (com - origin), rotation.T @ inertia @ rotation)
