"""The chain and motion of a run as a BVH file (Blender, MotionBuilder): centimetres, Y up.

BVH offsets are translations only, so each DH frame's fixed turn goes into its joint's rotation
channels, which need no Euler conversion: a DH row ``Rot_z(theta_i + q_i) Trans_z(d_i) Trans_x(a_i)
Rot_x(alpha_i)`` makes the joint of the next row sit at offset ``(a_i, 0, d_i)`` and turn by
``Rot_x(alpha_i) Rot_z(theta_{i+1} + q_{i+1})``, i.e. the channels ``Xrotation Zrotation Yrotation``
with the values ``(alpha_i, theta_{i+1} + q_{i+1}, 0)`` in degrees. The hierarchy:

* ``ROOT base``: the model's base pose in the Y-up frame (X forward, Y up, Z to the right;
  :data:`~motionpred.framework.export.axes.Y_UP`), six constant channels (position, then
  ``Xrotation Yrotation Zrotation``);
* one ``JOINT`` per DH joint, named after it, at the origin of the frame it turns about;
* ``JOINT hand`` at the last DH frame, its ``End Site`` at the hand point (the model's tool point).

The joint after a prismatic one carries position channels as well (``Xposition Yposition
Zposition``, which replace its offset, as Blender and MotionBuilder read them): ``(a_i, 0, d_i + q_i)``.
Rotations are intrinsic in channel order (``Xrotation Zrotation Yrotation``: ``Rx Rz Ry``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from motionpred.framework.export.axes import Y_UP, xyz_angles
from motionpred.framework.export.markers import HAND
from motionpred.framework.export.run_motion import RunMotion
from motionpred.framework.results.atomic import write_atomic

#: The name of the root joint (the model's base frame).
ROOT = "base"
_ROOT_CHANNELS = "Xposition Yposition Zposition Xrotation Yrotation Zrotation"
_TURN_CHANNELS = "Xrotation Zrotation Yrotation"
_SLIDE_CHANNELS = "Xposition Yposition Zposition " + _TURN_CHANNELS


def write_bvh(path: Path, motion: RunMotion) -> None:
    """Write the run as a BVH file (hierarchy and motion; see the module's description)."""
    table = motion.table
    n = table.dof
    count = len(motion.times)
    frame_time = 1.0 / motion.rate
    names = [*motion.joint_names, HAND]
    # alpha before each joint (0 before the first: the root carries the base pose), phi of each joint.
    alpha_before = np.concatenate([[0.0], table.alpha])
    phi = table.theta + np.where(table.prismatic, 0.0, motion.q)
    phi = np.concatenate([phi, np.zeros((count, 1))], axis=1)
    offsets = np.stack([np.zeros(3), *(np.array([a, 0.0, d]) for a, d in zip(table.a, table.d))])
    slides = np.concatenate([[False], table.prismatic])
    end_site = table.tool

    lines = ["HIERARCHY", f"ROOT {ROOT}", "{", "\tOFFSET 0 0 0", f"\tCHANNELS 6 {_ROOT_CHANNELS}"]
    for depth, name in enumerate(names, start=1):
        indent = "\t" * depth
        channels = _SLIDE_CHANNELS if slides[depth - 1] else _TURN_CHANNELS
        lines += [
            f"{indent}JOINT {name}",
            f"{indent}{{",
            f"{indent}\tOFFSET {_numbers(offsets[depth - 1])}",
            f"{indent}\tCHANNELS {len(channels.split())} {channels}",
        ]
    indent = "\t" * (n + 2)
    lines += [f"{indent}End Site", f"{indent}{{", f"{indent}\tOFFSET {_numbers(end_site)}", f"{indent}}}"]
    lines += ["\t" * depth + "}" for depth in range(n + 1, -1, -1)]

    root_position = Y_UP @ table.base[:3, 3]
    root_angles = np.degrees(xyz_angles(Y_UP @ table.base[:3, :3]))
    lines += ["MOTION", f"Frames: {count}", f"Frame Time: {frame_time!r}"]
    for k in range(count):
        values = [*root_position, *root_angles]
        for joint in range(n + 1):
            if slides[joint]:
                previous = joint - 1
                values += [table.a[previous], 0.0, table.d[previous] + motion.q[k, previous]]
            values += [np.degrees(alpha_before[joint]), np.degrees(phi[k, joint]), 0.0]
        lines.append(_numbers(values))
    write_atomic(path, lambda stream: stream.write("\n".join(lines) + "\n"))


def _numbers(values) -> str:
    return " ".join(repr(float(value)) for value in values)
