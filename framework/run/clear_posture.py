"""An end posture clear of the scene and the body: the predicted posture, moved out of any overlap.

The posture prediction (:func:`~motionpred.framework.run.posture.predict_posture`) knows no scene; the
motion's end posture is fixed, so no term of the motion can move it. Where the predicted posture
overlaps an obstacle or the body, :func:`cleared_posture` solves the posture prediction again with
the clearances as inequality constraints (nlopt's LD_SLSQP, exact gradients, as
:func:`~motionpred.framework.run.posture.least_displacement`): the least weighted displacement from the same
reference, plus the same static effort where the prediction weighs one (``posture_effort``,
:class:`~motionpred.framework.run.static_effort.StaticEffort`), the hand within eps of the target, and one row per
solid (the obstacles and the body's capsules), the Kreisselmeier-Steinhauser aggregate of its spheres'
``CLEARANCE_AIM - d`` at most 0 (:func:`~motionpred.framework.scene.clearance_constraints.clearance_rows`), so
every sphere of the arm ends at least :data:`CLEARANCE_AIM` from each solid.

Where the predicted posture overlaps the obstacles by less than :data:`SHALLOW_CM` (or only the body), its own
solve is tried first and kept where it ends clear at a measure at most :data:`ACCEPTED_RATIO` times the predicted
posture's. Otherwise the search, local, starts from a fixed set of postures: the predicted one and the
:func:`~motionpred.framework.scene.clear_starts.swivel_starts` (the elbow swivelled about the shoulder-target line,
the hand then led to the target clear of the solids), ranked clear ones first, each group by the posture measure;
the first start whose solve ends clear gives the posture (the predicted posture's solve, where already done, is
reused). Where none does, or where the hand point at the target
lies inside an obstacle, no clear end posture exists that the search can find: :class:`NoClearPosture`, one line
naming the target and the obstacles.
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.run.posture import least_displacement
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.scene.clear_starts import swivel_starts
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.scene.clearance_constraints import clearance_rows

#: The clearance the moved posture keeps, cm.
CLEARANCE_AIM = 0.1
#: How far (cm) nlopt may leave a row short of its aim.
CLEARANCE_TOLERANCE_CM = 1e-6
#: rho (1/cm) of the rows' aggregate: it asks at most log(1 + A) / rho more than the aim for A spheres equally near.
CLEARANCE_SHARPNESS = 50.0
#: The deepest overlap with an obstacle (cm) below which the predicted posture's own solve is tried first: above the
#: shelf's board (3.5 to 3.9 cm deep) the forearm crosses it and that solve ends in it or far from the reference.
SHALLOW_CM = 3.0
#: The predicted posture's own solve is kept where its measure is at most this many times the predicted posture's.
ACCEPTED_RATIO = 2.0


class NoClearPosture(UserError):
    """No end posture found puts the hand on the target with the arm clear of the scene and the body."""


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
    """``q`` (n,) where it overlaps nothing, else the clear posture of least measure that reaches ``target`` (see
    the module).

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
        The evaluation limit of each start's solve.
    effort : StaticEffort, optional
        The static effort the prediction weighed (``posture_effort``), weighed here the same; None for none.

    Returns
    -------
    ndarray, shape (n,)
        ``q`` itself where it is clear; else a posture whose every sphere lies at least :data:`CLEARANCE_AIM` (less
        nlopt's tolerance) from each solid.

    Raises
    ------
    NoClearPosture
        Where the hand point at the target lies inside an obstacle, or no start gives a clear posture.
    """
    distance = geometry.contacts(q[None]).distance[0]  # (S, K)
    if distance.min() >= 0.0:
        return q
    _check_hand_outside(model, geometry, target, eps)
    margins, single = np.full(distance.shape, CLEARANCE_AIM), np.zeros(distance.shape, dtype=bool)

    def clear(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rows = clearance_rows(geometry, p[None], margins, CLEARANCE_SHARPNESS, single)
        return rows.values[0], rows.gradient[0]

    def measure(p: np.ndarray) -> float:
        return posture_measure(p, weights, reference, effort)

    def solve(start: np.ndarray) -> tuple[np.ndarray, float, bool]:
        """The start's constrained solve, its nearest clearance (cm) and whether the hand reached the target."""
        moved, _ = least_displacement(
            model, target, eps, start, weights, max_evaluations, reference, [(clear, CLEARANCE_TOLERANCE_CM)], effort
        )
        reached = float(np.sum((model.fk(moved) - target) ** 2)) <= eps
        return moved, float(geometry.contacts(moved[None]).distance.min()), reached

    own = None
    if -distance[:, : geometry.n_obstacles].min(initial=0.0) < SHALLOW_CM:
        own = solve(q)
        moved, nearest, reached = own
        if reached and nearest >= 0.0 and measure(moved) <= ACCEPTED_RATIO * measure(q):
            return moved
    starts = [q, *swivel_starts(model, geometry, q, target, weights)]
    overlap = [geometry.contacts(p[None]).distance.min() < 0.0 for p in starts]
    order = sorted(range(len(starts)), key=lambda i: (overlap[i], measure(starts[i]), i))
    deepest = float("inf")
    for index in order:
        moved, nearest, reached = own if index == 0 and own is not None else solve(starts[index])
        if reached and nearest >= 0.0:
            return moved
        deepest = min(deepest, -nearest) if reached else deepest
    found = f"the least overlap with the hand there {deepest:.3g} cm" if np.isfinite(deepest) else "none reached it"
    raise NoClearPosture(
        f"target {target.round(3).tolist()} cm: no end posture of {model.label} found with the hand there and the arm "
        f"clear of {_scene(geometry)} and of the body ({len(starts)} starts; {found}); move the target or the obstacles"
    )


def posture_measure(p: np.ndarray, weights: np.ndarray, reference: np.ndarray, effort: StaticEffort | None) -> float:
    """The measure :func:`cleared_posture` ranks and keeps postures by: ``sum(weights * (p - reference)**2)``, plus
    the static effort at ``p`` (n,) where ``effort`` is given."""
    return float(np.sum(weights * (p - reference) ** 2)) + (0.0 if effort is None else effort.value(p))


def _check_hand_outside(model: KinematicModel, geometry: ClearanceGeometry, target: np.ndarray, eps: float) -> None:
    """Raise :class:`NoClearPosture` where the hand's last sphere, centred within ``sqrt(eps)`` of ``target``,
    overlaps an obstacle whatever the posture."""
    reach = geometry.radius[-1] - np.sqrt(eps)  # the last sphere of the chain is centred on the hand point
    for name, solid in zip(geometry.obstacle_names, geometry.solids):
        inside = reach - float(solid(target[None])[0][0])
        if inside > 0.0:
            raise NoClearPosture(
                f"target {target.round(3).tolist()} cm: the hand there lies {inside:.3g} cm inside obstacles.{name} "
                f"whatever the posture of {model.label}, so no end posture clears the scene; move the target or the "
                f"obstacle"
            )


def _scene(geometry: ClearanceGeometry) -> str:
    """The obstacles by their fields, e.g. ``"the scene (obstacles.boxes[0])"``; ``"the scene (no obstacles)"``."""
    names = ", ".join(f"obstacles.{name}" for name in geometry.obstacle_names)
    return f"the scene ({names or 'no obstacles'})"
