"""Deterministic starts for a posture search that must keep the arm clear of the scene: the elbow swivelled.

A posture whose forearm crosses a thin obstacle (the elbow below a shelf board, the wrist above it) cannot be
moved clear by a local search from it: each sphere inside is pushed out through the nearer face, the elbow's down
and the wrist's up. Which side of the obstacle the arm passes is the choice of the elbow's place on the circle it
may take about the line from the shoulder to the target (the arm's swivel). :func:`swivel_starts` gives one start
per angle of that circle, each in two Gauss-Newton (Levenberg-Marquardt) stages that know no inequality, all
angles solved together as one batch of postures:

1. the hand towards the target and the elbow towards its place on the circle, the posture near the given one;
2. the elbow let go, the hand led to the target in :data:`LEAD_STEPS` equal steps while the spheres' clearance
   below :data:`PUSH_CM` is penalized, each joint moving at most :data:`STEP_RAD` per iteration, so that the arm
   keeps the side of each obstacle that the first stage chose instead of jumping through a thin one.

The starts are then ranked and polished by :func:`~motionpred.framework.run.clear_posture.cleared_posture`. Every
step is a fixed sequence of linear solves: the starts are the same, bit for bit, at each call.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from motionpred.framework.model import KinematicModel
from motionpred.framework.scene.clearance import ClearanceGeometry

#: Swivel angles tried, evenly spaced over the full turn (the first, 0, is the given posture's own).
SWIVEL_COUNT = 12
#: Stage 1: the weights of the hand's and of the elbow's distances (cm) to their goals.
HAND_WEIGHT = 10.0
ELBOW_WEIGHT = 1.0
#: Both stages: the weight of sqrt(w_i) (q_i - q0_i), the displacement from the given posture (rad).
STAY_WEIGHT = 1e-2
#: Stage 2: the hand's goal moves to the target in this many equal steps.
LEAD_STEPS = 4
#: Stage 2: the clearance (cm) below which a sphere is pushed out, and the weight of that push.
PUSH_CM = 0.6
PUSH_WEIGHT = 30.0
#: The largest change of any joint in one iteration (rad; cm for a prismatic joint).
STEP_RAD = 0.15
#: Iterations of stage 1 and of each step of stage 2.
SWIVEL_ITERATIONS = 40
LEAD_ITERATIONS = 15
#: The first Levenberg-Marquardt damping, and its factors after an accepted and a rejected step.
DAMPING = 1e-2
DAMPING_ACCEPTED = 0.3
DAMPING_REJECTED = 10.0
#: An accepted step that lowers the sum of squares by less than this share of it ends the iterations.
SETTLED = 1e-10

#: The sums of squares (m,) at m postures (m, n), their Gauss-Newton matrices J^T J (m, n, n) and gradients' halves
#: J^T r (m, n).
NormalEquations = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def swivel_starts(
    model: KinematicModel, geometry: ClearanceGeometry, q: np.ndarray, target: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """The starts of the elbow swivelled by the :data:`SWIVEL_COUNT` - 1 other angles (see the module).

    All starts are solved together, one batch of postures per iteration.

    Parameters
    ----------
    model : KinematicModel
    geometry : ClearanceGeometry
    q : ndarray, shape (n,)
        The posture to start from (the predicted one), rad (cm for prismatic joints).
    target : ndarray, shape (3,)
        The hand's target, cm.
    weights : ndarray, shape (n,)
        The posture measure's weights: a joint weighed more is moved less.

    Returns
    -------
    ndarray, shape (SWIVEL_COUNT - 1, n)
        Within the joint limits; the hand at the target but for what the clearance penalty leaves (a few mm at most
        on the scenes tried).
    """
    upper_arm = geometry.body.arm[0]
    ends = [upper_arm.start, upper_arm.end]
    position = geometry.body.point_positions(q[None], ends)
    shoulder, elbow = position[0]
    axis = (target - shoulder) / np.linalg.norm(target - shoulder)
    along = float((elbow - shoulder) @ axis)
    radial = elbow - shoulder - along * axis
    if np.linalg.norm(radial) < 1e-6:  # the arm straight at the target: swivel from a perpendicular to it
        radial = np.cross(axis, [0.0, 1.0, 0.0]) * np.linalg.norm(elbow - shoulder)
    angle = 2.0 * np.pi * np.arange(1, SWIVEL_COUNT)[:, None] / SWIVEL_COUNT
    elbow_goal = shoulder + along * axis + np.cos(angle) * radial + np.sin(angle) * np.cross(axis, radial)  # (m, 3)
    stay = STAY_WEIGHT * np.maximum(weights, 0.0)  # the squared weights of p - q

    def kept(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The displacement's share, and the hand's towards ``hand_goal``."""
        hand, jac = model.fk_jacobian(p)
        gap = hand - hand_goal
        cost = HAND_WEIGHT**2 * np.sum(gap * gap, axis=1) + np.sum(stay * (p - q) ** 2, axis=1)
        gram = HAND_WEIGHT**2 * np.einsum("mai,maj->mij", jac, jac) + np.diag(stay)
        slope = HAND_WEIGHT**2 * np.einsum("mai,ma->mi", jac, gap) + stay * (p - q)
        return cost, gram, slope

    def swivelled(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        cost, gram, slope = kept(p)
        at, jac = geometry.body.points(p, ends)
        gap, elbow_jac = at[:, 1] - elbow_goal, jac[:, 1]  # (m, 3), (m, 3, n)
        cost = cost + ELBOW_WEIGHT**2 * np.sum(gap * gap, axis=1)
        gram = gram + ELBOW_WEIGHT**2 * np.einsum("mai,maj->mij", elbow_jac, elbow_jac)
        return cost, gram, slope + ELBOW_WEIGHT**2 * np.einsum("mai,ma->mi", elbow_jac, gap)

    def pushed(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        cost, gram, slope = kept(p)
        near = geometry.contacts(p, PUSH_CM)
        short = PUSH_CM - near.distance[near.instant, near.sphere, near.solid]  # (A,)
        np.add.at(cost, near.instant, PUSH_WEIGHT**2 * short * short)
        np.add.at(gram, near.instant, PUSH_WEIGHT**2 * near.gradient[:, :, None] * near.gradient[:, None, :])
        np.add.at(slope, near.instant, -(PUSH_WEIGHT**2) * short[:, None] * near.gradient)
        return cost, gram, slope

    hand_goal = np.broadcast_to(target, elbow_goal.shape)
    p = _levenberg_marquardt(swivelled, np.tile(q, (len(elbow_goal), 1)), model.lower, model.upper, SWIVEL_ITERATIONS)
    hand = model.fk(p)
    for share in np.arange(1, LEAD_STEPS + 1) / LEAD_STEPS:
        hand_goal = hand + share * (target - hand)
        p = _levenberg_marquardt(pushed, p, model.lower, model.upper, LEAD_ITERATIONS)
    return p


def _levenberg_marquardt(
    equations: NormalEquations, start: np.ndarray, lower: np.ndarray, upper: np.ndarray, iterations: int
) -> np.ndarray:
    """The postures (m, n) after at most ``iterations`` damped Gauss-Newton steps from ``start`` (m, n), each
    posture on its own sum of squares (``equations``), each step at most :data:`STEP_RAD` per joint and clipped to
    ``lower`` and ``upper``; a step that does not lower a posture's sum is refused and its damping raised, a step that
    lowers it by less than :data:`SETTLED` of it ends that posture's iterations."""
    p = np.clip(start, lower, upper)
    cost, gram, slope = equations(p)
    damping = np.full(len(p), DAMPING)
    moving = np.ones(len(p), dtype=bool)
    identity = np.eye(p.shape[1])
    for _ in range(iterations):
        step = np.linalg.solve(gram + damping[:, None, None] * identity, -slope[:, :, None])[:, :, 0]
        largest = np.abs(step).max(axis=1)
        moving &= largest > 0.0
        scale = np.where(moving, np.minimum(1.0, STEP_RAD / np.where(largest > 0.0, largest, 1.0)), 0.0)
        trial = np.clip(p + scale[:, None] * step, lower, upper)
        trial_cost, trial_gram, trial_slope = equations(trial)
        better = moving & (trial_cost < cost)
        moving &= ~(better & (cost - trial_cost < SETTLED * cost))
        p[better], cost[better], gram[better], slope[better] = (
            trial[better],
            trial_cost[better],
            trial_gram[better],
            trial_slope[better],
        )
        damping = np.where(better, damping * DAMPING_ACCEPTED, damping * DAMPING_REJECTED)
        if not moving.any():
            break
    return p
