"""An end posture clear of the scene and the body: the predicted posture, moved out of any overlap.

The posture prediction (:func:`~motionpred.framework.run.posture.predict_posture`) knows no scene; the
motion's end posture is fixed, so no term of the motion can move it. Where the predicted posture
overlaps an obstacle or the body, :func:`cleared_posture` solves the posture prediction again with
the clearances as inequality constraints (nlopt's LD_SLSQP, exact gradients, as
:func:`~motionpred.framework.run.posture.least_displacement`): the least weighted
displacement from the same reference, plus the same static effort where the prediction weighs one
(``posture_effort``, :class:`~motionpred.framework.run.static_effort.StaticEffort`), the hand within eps of
the target, and every sphere of the
arm at least :data:`CLEARANCE_AIM` from each solid nearer than :data:`WATCHED_CM` at the predicted
posture; from the predicted posture, then from the reference and the middle of the limits, the
first clear result kept.
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.model import KinematicModel
from motionpred.framework.run.posture import least_displacement
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.scene.clearance import ClearanceGeometry

#: The clearance the moved posture keeps, cm.
CLEARANCE_AIM = 0.1
#: How far (cm) nlopt may leave a clearance short of its aim.
CLEARANCE_TOLERANCE_CM = 1e-6
#: Pairs of an arm sphere and a solid nearer than this (cm) at the predicted posture are constrained.
WATCHED_CM = 5.0


def cleared_posture(
    model: KinematicModel,
    geometry: ClearanceGeometry,
    q: np.ndarray,
    target: np.ndarray,
    eps: float,
    weights: np.ndarray,
    reference: np.ndarray,
    max_evaluations: int = 500,
    effort: StaticEffort | None = None,
) -> np.ndarray:
    """``q`` (n,) where it overlaps nothing, else the nearest clear posture that reaches ``target`` (see the module).

    Parameters
    ----------
    model : KinematicModel
    geometry : ClearanceGeometry
    q : ndarray, shape (n,)
        The predicted posture, rad (cm for prismatic joints).
    target : ndarray, shape (3,)
        cm.
    eps : float
        cm^2: the hand within ``sqrt(eps)`` of the target.
    weights, reference : ndarray, shape (n,)
        The posture prediction's weights and the posture its displacement counts from.
    max_evaluations : int
    effort : StaticEffort, optional
        The static effort the prediction weighed (``posture_effort``), weighed here the same; None for none.

    Returns
    -------
    ndarray, shape (n,)
        ``q`` itself where it is clear or where no start gave a clear posture within the evaluations.
    """
    distance = geometry.contacts(q[None]).distance[0]
    if distance.min() >= 0.0:
        return q
    watched = np.where(distance < WATCHED_CM, np.inf, -np.inf)  # a margin that keeps exactly these pairs

    def clear(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        contacts = geometry.contacts(p[None], watched)
        values = contacts.distance[0][contacts.sphere, contacts.solid]
        return CLEARANCE_AIM - values, -contacts.gradient

    for start in (q, reference, 0.5 * (model.lower + model.upper)):
        moved, _ = least_displacement(
            model,
            target,
            eps,
            start,
            weights,
            max_evaluations,
            reference,
            [(clear, CLEARANCE_TOLERANCE_CM)],
            effort,
        )
        reached = float(np.sum((model.fk(moved) - target) ** 2)) <= eps
        if reached and geometry.contacts(moved[None]).distance.min() >= 0.0:
            return moved
    return q
