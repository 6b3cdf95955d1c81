"""The DH chain of a run as an OpenSim model (.osim), built with OpenSim's own API.

Every DH frame is a body (``frame_0`` .. ``frame_n``, then ``hand`` at the tool point). Row i,
``Rot_z(theta_i + q_i) Trans_z(d_i + q_i) Trans_x(a_i) Rot_x(alpha_i)``, is one joint from
``frame_{i-1}`` to ``frame_i``: its frame in the parent is ``Rot_z(theta_i) Trans_z(d_i)``, its frame
in the child the inverse of ``Trans_x(a_i) Rot_x(alpha_i)``; a revolute joint is a ``PinJoint``
(rotation about the common z axis), a prismatic joint a ``SliderJoint`` (whose axis, x, the two frames
turn onto the DH z axis). Each joint's coordinate is named after the model's joint, with its limits.
A weld joint places ``frame_0`` in the ground: OpenSim's ground is Y up (X forward, Z to the right),
the project's base frame z up (:data:`~motionpred.framework.export.axes.Y_UP`). Lengths are in
metres. Where the run carried the body's dynamics (a subject, a load or a torque objective), each body
has the mass, centre of mass and inertia of the segments its frame carries, the load included, and the
model the run's gravity, so OpenSim's inverse dynamics gives the run's joint torques; otherwise every
body carries a nominal mass and inertia (:data:`NOMINAL_MASS`, :data:`NOMINAL_INERTIA`; OpenSim refuses
a chain of massless bodies) and the model is for kinematics only (visualizing, inverse kinematics on
the markers). A sphere marks each DH frame and a cylinder each link (its length at q = 0 for a prismatic
joint). The virtual markers of
:func:`~motionpred.framework.export.markers.marker_frames` sit on their bodies.
"""

from __future__ import annotations

import secrets
from pathlib import Path

import numpy as np
from motionpred.framework.export.axes import Y_UP, xyz_angles
from motionpred.framework.export.markers import HAND, marker_frames
from motionpred.framework.export.mot import CM_PER_METRE
from motionpred.framework.export.run_motion import RunMotion

#: The slider's axis (x) turned onto the DH joint axis (z): Rot_y(-90 deg).
_X_ONTO_Z = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
#: The mass of every body, kg, and its principal moments of inertia about its origin, kg m^2: nominal values.
NOMINAL_MASS = 1e-3
NOMINAL_INERTIA = 1e-6
#: Where the bodies carry the run's segments, the mass (kg) and principal moments (kg m^2) of a frame that carries
#: none: OpenSim refuses massless bodies; these change the torques by about 1e-8 of their size.
EMPTY_MASS = 1e-9
EMPTY_INERTIA = 1e-12
#: Radius of the sphere drawn at each DH frame and of the cylinder drawn along each link, m.
_SPHERE_RADIUS = 0.01
_SEGMENT_RADIUS = 0.006
#: Links shorter than this get no cylinder, cm.
_SHORTEST_SEGMENT = 1e-6


def frame_name(index: int) -> str:
    """The name of the body of DH frame ``index`` (0: the base)."""
    return f"frame_{index}"


def build_model(motion: RunMotion):
    """The OpenSim model (``opensim.Model``) of the run's chain, with its markers, connections finalized.

    OpenSim's log then goes to the console only: its default file, opensim.log in the working folder, is
    not opened.
    """
    import opensim as osim

    osim.Logger.removeFileSink()

    table = motion.table
    model = osim.Model()
    model.setName(motion.label)
    empty: tuple[float, np.ndarray, np.ndarray] = (EMPTY_MASS, np.zeros(3), EMPTY_INERTIA * np.eye(3))
    inertials: list[tuple[float, np.ndarray, np.ndarray] | None] = [None] * (table.dof + 2)
    if motion.bodies:
        inertials = [body or empty for body in motion.bodies]
        inertials.append(empty)
    names = [frame_name(index) for index in range(table.dof + 1)] + [HAND]
    bodies = [_body(osim, name, inertial) for name, inertial in zip(names, inertials)]
    if motion.bodies:
        model.setGravity(osim.Vec3(0.0, -motion.gravity, 0.0))
    for body in bodies:
        model.addBody(body)
    base = np.eye(4)
    base[:3, :3] = Y_UP
    base = base @ table.base
    model.addJoint(_weld(osim, "base_pose", model.getGround(), base, bodies[0], np.eye(4)))
    for i in range(table.dof):
        parent = _rot_z(table.theta[i]) @ _trans(2, table.d[i])
        child = np.linalg.inv(_trans(0, table.a[i]) @ _rot_x(table.alpha[i]))
        if table.prismatic[i]:
            turn = np.eye(4)
            turn[:3, :3] = _X_ONTO_Z
            parent, child = parent @ turn, child @ turn
        kind = osim.SliderJoint if table.prismatic[i] else osim.PinJoint
        joint = kind(f"{motion.joint_names[i]}_joint", bodies[i], *_offset(parent), bodies[i + 1], *_offset(child))
        coordinate = joint.updCoordinate()
        coordinate.setName(motion.joint_names[i])
        scale = 1.0 / CM_PER_METRE if table.prismatic[i] else 1.0
        coordinate.setRangeMin(float(motion.lower[i] * scale))
        coordinate.setRangeMax(float(motion.upper[i] * scale))
        coordinate.setDefaultValue(0.0)
        model.addJoint(joint)
    model.addJoint(_weld(osim, "tool", bodies[-2], _trans_xyz(table.tool), bodies[-1], np.eye(4)))
    for i in range(table.dof):
        _attach_segment(
            osim,
            bodies[i + 1],
            np.linalg.inv(_trans(2, table.d[i]) @ _trans(0, table.a[i]) @ _rot_x(table.alpha[i]))[:3, 3],
        )
    _attach_segment(osim, bodies[-1], -table.tool)
    for label, frame in marker_frames(motion):
        model.addMarker(osim.Marker(label, bodies[frame], osim.Vec3(0.0)))
    model.addMarker(osim.Marker(HAND, bodies[-1], osim.Vec3(0.0)))
    model.finalizeConnections()
    return model


def write_osim(path: Path, motion: RunMotion) -> None:
    """Write the OpenSim model of the run's chain (:func:`build_model`) to ``path``, atomically."""
    path = Path(path)
    temporary = path.parent / f".{path.stem}.{secrets.token_hex(6)}.tmp{path.suffix}"
    try:
        if not build_model(motion).printToXML(str(temporary)):
            raise OSError(f"OpenSim could not write {path}")
        temporary.replace(path)
    finally:
        temporary.unlink(missing_ok=True)


def _body(osim, name: str, inertial: tuple[float, np.ndarray, np.ndarray] | None):
    """A body with ``inertial`` (mass kg, centre of mass m, inertia about it kg m^2), or the nominal one where None."""
    if inertial is None:
        body = osim.Body(name, NOMINAL_MASS, osim.Vec3(0.0), osim.Inertia(NOMINAL_INERTIA))
    else:
        mass, com, inertia = inertial
        moments = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        body = osim.Body(name, mass, osim.Vec3(*com), osim.Inertia(*(float(value) for value in moments)))
    body.attachGeometry(osim.Sphere(_SPHERE_RADIUS))
    return body


def _attach_segment(osim, body, parent_origin: np.ndarray) -> None:
    """Draw a cylinder from the origin of ``body`` to its parent's origin, ``parent_origin`` (3,) cm in the
    body's frame (at q = 0 for a prismatic joint); none where the two coincide."""
    length = float(np.linalg.norm(parent_origin))
    if length < _SHORTEST_SEGMENT:
        return
    along = parent_origin / length  # the cylinder's axis is its frame's y axis
    helper = np.eye(3)[int(np.argmin(np.abs(along)))]
    x_axis = np.cross(along, helper)
    x_axis /= np.linalg.norm(x_axis)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x_axis, along, np.cross(x_axis, along)])
    pose[:3, 3] = parent_origin / 2.0
    location, orientation = _offset(pose)
    frame = osim.PhysicalOffsetFrame()
    frame.setName(f"{body.getName()}_segment")
    frame.setParentFrame(body)
    frame.set_translation(location)
    frame.set_orientation(orientation)
    body.addComponent(frame)
    frame.attachGeometry(osim.Cylinder(_SEGMENT_RADIUS, length / CM_PER_METRE / 2.0))


def _weld(osim, name: str, parent, in_parent: np.ndarray, child, in_child: np.ndarray):
    return osim.WeldJoint(name, parent, *_offset(in_parent), child, *_offset(in_child))


def _offset(pose: np.ndarray) -> tuple:
    """An OpenSim offset frame's location (m) and orientation (body-fixed X-Y-Z angles, rad) of a 4x4 pose in cm."""
    import opensim as osim

    return osim.Vec3(*(pose[:3, 3] / CM_PER_METRE)), osim.Vec3(*xyz_angles(pose[:3, :3]))


def _rot_z(angle: float) -> np.ndarray:
    pose = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    pose[:2, :2] = [[c, -s], [s, c]]
    return pose


def _rot_x(angle: float) -> np.ndarray:
    pose = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    pose[1:3, 1:3] = [[c, -s], [s, c]]
    return pose


def _trans(axis: int, length: float) -> np.ndarray:
    pose = np.eye(4)
    pose[axis, 3] = length
    return pose


def _trans_xyz(point: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = point
    return pose
