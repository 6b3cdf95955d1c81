"""Pinocchio models of the kinematic models: a DH chain with de Leva's segments, or a URDF with its inertials.

The Pinocchio model works in SI units: lengths in m, prismatic joint values in m;
its world frame is the kinematic model's base frame, gravity -9.81 m/s^2 along -z.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from motionpred.framework.dynamics.anthropometry import Subject
from motionpred.framework.dynamics.segments import CM, PlacedSegment, dh_segments, hand_grip
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.dh import DHTable, link_transforms
from motionpred.framework.model import KinematicModel

#: Gravity, m/s^2, along -z of the base frame.
GRAVITY = 9.81


def pinocchio() -> Any:
    """The ``pinocchio`` module, or a UserError naming the extra that installs it."""
    try:
        import pinocchio
    except ImportError:
        raise UserError(
            "subject/load/torque objectives: the dynamics need Pinocchio; install it with pip install 'motionpred[dynamics]'"
        ) from None
    return pinocchio


def dh_pin_model(
    model: KinematicModel, table: DHTable, subject: Subject, load_kg: float
) -> tuple[Any, list[PlacedSegment]]:
    """The chain of ``table`` with ``subject``'s segments (and ``load_kg`` at the grip) as a Pinocchio model.

    Joint k of the Pinocchio model sits at DH frame k-1 and turns about (slides
    along) its z axis; its body is DH frame k, ``A_k`` (the joint's constant DH
    transform) away from the joint frame.

    Returns
    -------
    pinocchio.Model, and the segments placed on the chain (for listing the masses).
    """
    pin = pinocchio()
    segments = dh_segments(model, table, subject)
    constant = link_transforms(table, np.zeros((1, table.dof)))[0]
    constant[:, :3, 3] *= CM
    base = table.base.copy()
    base[:3, 3] *= CM
    built = pin.Model()
    built.gravity = pin.Motion(np.array([0.0, 0.0, -GRAVITY, 0.0, 0.0, 0.0]))
    parent = 0
    for index, name in enumerate(model.joint_names):
        placement = base if index == 0 else constant[index - 1]
        joint = pin.JointModelPZ() if table.prismatic[index] else pin.JointModelRZ()
        parent = built.addJoint(parent, joint, pin.SE3(placement[:3, :3], placement[:3, 3]), name)
        built.appendBodyToJoint(parent, pin.Inertia.Zero(), pin.SE3.Identity())
    for segment in segments:
        if segment.body == 0:
            continue
        to_joint = constant[segment.body - 1]
        rotation = to_joint[:3, :3]
        inertia = pin.Inertia(
            segment.mass_kg, rotation @ segment.com + to_joint[:3, 3], rotation @ segment.inertia @ rotation.T
        )
        built.appendBodyToJoint(segment.body, inertia, pin.SE3.Identity())
    if load_kg > 0.0:
        grip = hand_grip(model, table, subject)
        if grip is None:
            raise UserError(
                f"load.mass_kg: model {model.label} has no hand frame (no 'wrist' joint) to hold a load; use load.mass_kg=0"
            )
        last = constant[-1]
        built.appendBodyToJoint(
            table.dof, pin.Inertia(load_kg, last[:3, :3] @ grip + last[:3, 3], np.zeros((3, 3))), pin.SE3.Identity()
        )
    return built, segments


def urdf_pin_model(model: KinematicModel, load_kg: float) -> Any:
    """The URDF model's chain with the file's own ``<inertial>`` elements (and ``load_kg`` at the tool point).

    The joints outside the chain from ``base_link`` to ``tip_link`` are locked at
    zero; links below the chain's bodies count with them.
    """
    pin = pinocchio()
    if getattr(model, "length_unit", "m") != "m":
        raise UserError(f"model {model.label}: the dynamics read URDF files in metres only (length_unit=m)")
    full = pin.buildModelFromXML(model.urdf_text)  # type: ignore[attr-defined]  # a URDF model's own file
    locked = [index for index in range(1, full.njoints) if full.names[index] not in model.joint_names]
    built = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
    if list(built.names)[1:] != list(model.joint_names):
        raise UserError(
            f"model {model.label}: Pinocchio reads the joints {list(built.names)[1:]} from the URDF, the model"
            f" {model.joint_names}"
        )
    built.gravity = pin.Motion(np.array([0.0, 0.0, -GRAVITY, 0.0, 0.0, 0.0]))
    if load_kg > 0.0:
        tip = built.frames[built.getFrameId(model.tip_link)]  # type: ignore[attr-defined]  # a URDF model's tool link
        point = tip.placement.act(np.asarray(model.tool, dtype=float) * CM)
        built.appendBodyToJoint(tip.parentJoint, pin.Inertia(load_kg, point, np.zeros((3, 3))), pin.SE3.Identity())
    return built
