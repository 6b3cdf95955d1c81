"""The body dynamics of a kinematic model for a subject, a load and a movement's duration."""

from __future__ import annotations

from typing import Any

import numpy as np
from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT, MODEL_REFERENCE_STATURE_CM, Subject
from motionpred.framework.dynamics.dh_rnea import CompiledDHDynamics
from motionpred.framework.dynamics.inverse import InverseDynamics
from motionpred.framework.dynamics.load import Load
from motionpred.framework.dynamics.pin_models import GRAVITY, dh_pin_model, urdf_pin_model
from motionpred.framework.dynamics.segments import loaded_inertials
from motionpred.framework.dynamics.strength import joint_strength
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.dh import DHTable
from motionpred.framework.model import KinematicModel


def body_dynamics(
    model: KinematicModel, subject: Subject = DEFAULT_SUBJECT, load: Load | None = None, duration: float = 1.0
) -> InverseDynamics:
    """The inverse dynamics of ``model``: de Leva's segments of ``subject`` on a DH chain, a URDF's own inertials.

    A DH chain's dynamics also carry the compiled Newton-Euler kernel
    (:mod:`motionpred.framework.dynamics.dh_rnea`) for its torques and weighted gradients.

    A DH model's link lengths are taken as they are: :func:`scaled_to_stature`
    scales them to the subject first.

    Raises
    ------
    UserError
        For a model with neither a DH table nor a URDF, a load on a model without a hand frame, or
        without Pinocchio installed.
    """
    load = Load() if load is None else load
    table = getattr(model, "table", None)
    strength = joint_strength(model.parts, ~model.revolute, subject.sex)
    if isinstance(table, DHTable):
        pin_model, segments = dh_pin_model(model, table, subject, load.mass_kg)
        bodies = loaded_inertials(model, table, subject, segments, load.mass_kg)
        compiled = CompiledDHDynamics(table, bodies, load.force_n, GRAVITY)
        return InverseDynamics(model, pin_model, subject, load, duration, strength, segments, compiled)
    if hasattr(model, "urdf_text"):
        return InverseDynamics(model, urdf_pin_model(model, load.mass_kg), None, load, duration, strength)
    raise UserError(f"model {model.label}: the dynamics need a DH chain or a URDF file; this model has neither")


def stature_factor(subject: Subject) -> float:
    """How much a DH model's link lengths grow for ``subject``: stature over the models' 175.5 cm."""
    return subject.stature_cm / MODEL_REFERENCE_STATURE_CM


def scaled_to_stature(model: KinematicModel, subject: Subject) -> KinematicModel:
    """A DH model's copy whose lengths (DH ``d`` and ``a``, base origin, tool, prismatic joint values) are scaled
    by :func:`stature_factor`; the model itself where the factor is 1 or the model has no DH table."""
    import copy

    from motionpred.framework.kinematics.dh import NumpyKinematics

    table = getattr(model, "table", None)
    factor = stature_factor(subject)
    if not isinstance(table, DHTable) or factor == 1.0:
        return model
    base = table.base.copy()
    base[:3, 3] *= factor
    scaled_table = DHTable(
        theta=table.theta,
        d=table.d * factor,
        a=table.a * factor,
        alpha=table.alpha,
        prismatic=table.prismatic,
        tool=table.tool * factor,
        base=base,
    )
    scaled: Any = copy.copy(model)  # a DH model: its table and kinematics are replaced below
    lengths = np.where(model.revolute, 1.0, factor)
    scaled.lower, scaled.upper, scaled.neutral = model.lower * lengths, model.upper * lengths, model.neutral * lengths
    scaled.tool = scaled_table.tool
    scaled.table = scaled_table
    scaled.kinematics = NumpyKinematics(scaled_table)
    return scaled
