"""A DH table as a URDF document, so that any URDF tool (Drake, pytorch-kinematics, RViz) can load the chain.

Row i of a table is ``A_i = Rot_z(theta_i + q_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)``
(revolute) or ``Rot_z(theta_i) Trans_z(d_i + q_i) Trans_x(a_i) Rot_x(alpha_i)``
(prismatic); see :mod:`motionpred.framework.kinematics.dh`. ``Rot_z`` commutes
with ``Trans_z``, so each row becomes two URDF joints:

* the movable joint, named after the model's joint, from link ``frame_{i-1}``
  to link ``moved_i``: origin ``xyz = (0, 0, d_i)``, ``rpy = (0, 0, theta_i)``,
  axis z, with the joint's limits;
* a fixed joint ``fixed_i`` from ``moved_i`` to ``frame_i``: origin
  ``xyz = (a_i, 0, 0)``, ``rpy = (alpha_i, 0, 0)``.

A fixed joint ``base_pose`` from link ``base`` to ``frame_0`` carries the
table's base pose, and a fixed joint ``tool`` from ``frame_n`` to link ``hand``
carries the tool point, so the origin of ``hand`` is the model's hand point.
The document is in URDF's units: metres (the table's centimetres / 100,
prismatic limits included) and radians. It describes the kinematics only:
the links carry no inertia, and each ``<limit>`` has ``effort="0"
velocity="0"`` (URDF requires both; a DH model has neither).
"""

from __future__ import annotations

import math
from typing import Sequence
from xml.sax.saxutils import quoteattr

import numpy as np
from motionpred.framework.kinematics.dh import DHTable

#: URDF lengths are in metres; the tables are in centimetres.
CM_PER_METRE = 100.0
#: The links of the exported chain's ends.
BASE_LINK, HAND_LINK = "base", "hand"


def dh_urdf(
    table: DHTable,
    name: str,
    lower: np.ndarray,
    upper: np.ndarray,
    joint_names: Sequence[str] | None = None,
    inertials: Sequence[tuple[float, np.ndarray, np.ndarray] | None] | None = None,
) -> str:
    """The URDF text of a DH chain, from link ``base`` to link ``hand``.

    Parameters
    ----------
    table : DHTable
        The chain (cm, rad).
    name : str
        The robot name.
    lower, upper : ndarray, shape (n,)
        Joint limits (rad for revolute, cm for prismatic joints).
    joint_names : sequence of n str, optional
        Names of the movable joints (default ``q1 .. qn``).
    inertials : sequence of n + 1 (mass kg, centre of mass (3,) m, inertia (3, 3) kg m^2) or None, optional
        The body of each DH frame 0..n in that frame's axes
        (:func:`motionpred.framework.dynamics.segments.body_inertials`), written as the
        ``<inertial>`` of link ``frame_k``; None: links without inertials.

    Returns
    -------
    str
        The URDF document (metres, radians).

    Raises
    ------
    ValueError
        When the limits or names do not have one entry per joint, or a name repeats.
    """
    n = table.dof
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    names = [f"q{i + 1}" for i in range(n)] if joint_names is None else [str(joint) for joint in joint_names]
    if lower.shape != (n,) or upper.shape != (n,) or len(names) != n:
        raise ValueError(f"dh_urdf: the table has {n} joints; give {n} lower limits, upper limits and joint names")
    fixed = {"base_pose", "tool"} | {f"fixed_{i + 1}" for i in range(n)}
    if len(set(names)) != n or fixed & set(names):
        raise ValueError(f"dh_urdf: joint names must be distinct and none of {', '.join(sorted(fixed))}")
    links = [BASE_LINK] + [f"frame_{i}" for i in range(n + 1)] + [f"moved_{i + 1}" for i in range(n)] + [HAND_LINK]
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(str(name))}>"]
    bodies = {f"frame_{k}": body for k, body in enumerate(inertials or []) if body is not None}
    lines += [line for link in links for line in _link(link, bodies.get(link))]
    lines += _fixed("base_pose", BASE_LINK, "frame_0", table.base[:3, 3], _rpy(table.base[:3, :3]))
    for i in range(n):
        scale = CM_PER_METRE if table.prismatic[i] else 1.0
        lines += [
            f"  <joint name={quoteattr(names[i])} type={quoteattr('prismatic' if table.prismatic[i] else 'revolute')}>",
            f'    <parent link="frame_{i}"/>',
            f'    <child link="moved_{i + 1}"/>',
            f"    {_origin((0.0, 0.0, table.d[i]), (0.0, 0.0, table.theta[i]))}",
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{_number(lower[i] / scale)}" upper="{_number(upper[i] / scale)}" effort="0" velocity="0"/>',
            "  </joint>",
        ]
        lines += _fixed(
            f"fixed_{i + 1}", f"moved_{i + 1}", f"frame_{i + 1}", (table.a[i], 0.0, 0.0), (table.alpha[i], 0.0, 0.0)
        )
    lines += _fixed("tool", f"frame_{n}", HAND_LINK, table.tool, (0.0, 0.0, 0.0))
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _link(name: str, body: tuple[float, np.ndarray, np.ndarray] | None) -> list[str]:
    """A ``<link>``, with its ``<inertial>`` where ``body`` (mass kg, centre of mass m, inertia kg m^2) is given."""
    if body is None:
        return [f"  <link name={quoteattr(name)}/>"]
    mass, com, inertia = body
    xyz = " ".join(_number(value) for value in com)
    moments = " ".join(
        f'{key}="{_number(inertia[i, j])}"' for key, (i, j) in zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), _UPPER)
    )
    return [
        f"  <link name={quoteattr(name)}>",
        "    <inertial>",
        f'      <origin xyz="{xyz}" rpy="0 0 0"/>',
        f'      <mass value="{_number(mass)}"/>',
        f"      <inertia {moments}/>",
        "    </inertial>",
        "  </link>",
    ]


#: The index pairs of ixx, ixy, ixz, iyy, iyz, izz.
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def _fixed(name: str, parent: str, child: str, xyz_cm: Sequence[float] | np.ndarray, rpy: Sequence[float]) -> list[str]:
    """The lines of a fixed joint whose origin is ``xyz_cm`` (cm) and ``rpy`` (rad)."""
    return [
        f'  <joint name="{name}" type="fixed">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f"    {_origin(xyz_cm, rpy)}",
        "  </joint>",
    ]


def _origin(xyz_cm: Sequence[float] | np.ndarray, rpy: Sequence[float]) -> str:
    xyz = " ".join(_number(value / CM_PER_METRE) for value in xyz_cm)
    return f'<origin xyz="{xyz}" rpy="{" ".join(_number(value) for value in rpy)}"/>'


def _number(value: float) -> str:
    """A float written so that it reads back exactly."""
    return repr(float(value))


def _rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) of a rotation matrix (3, 3): ``R = Rz(yaw) Ry(pitch) Rx(roll)``, URDF's convention."""
    pitch = math.atan2(-rotation[2, 0], math.hypot(rotation[0, 0], rotation[1, 0]))
    if math.hypot(rotation[0, 0], rotation[1, 0]) < 1e-12:  # pitch +-90 deg: only roll - yaw (or + yaw) is defined
        return math.atan2(-rotation[1, 2], rotation[1, 1]), pitch, 0.0
    return math.atan2(rotation[2, 1], rotation[2, 2]), pitch, math.atan2(rotation[1, 0], rotation[0, 0])
