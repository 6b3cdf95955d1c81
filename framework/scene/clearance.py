"""The arm's clearance to the scene and to the body, with exact gradients in the joints.

Each arm capsule (:mod:`motionpred.framework.scene.collision_body`) is covered by a chain of spheres
on its axis, ``ceil(length / (SPHERE_SPACING r)) + 1`` of them evenly spaced (h apart), each of radius
``sqrt(r^2 + (h/2)^2)``: their union holds the capsule and exceeds it by at most 0.8 % of ``r``
(0.03 cm for santos21's upper arm), so a clearance measured on the chain is never larger than the
capsule's and smaller by at most that. The distance of a sphere to a solid is the signed distance of
its centre (:mod:`motionpred.framework.scene.signed_distance`) minus its radius, a smooth function of
the joints wherever the centre lies off the solid's medial surfaces; its gradient is the signed
distance's gradient through the Jacobians of the points that carry it (the sphere's, and for the
body's own capsules, their ends'), exact.

The clearance of a posture to the scene is the smallest such distance over the chain and the
obstacles; to the body, over the chain and the body's capsules (spine, chest, pelvis, thighs);
negative where they overlap (cm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np
from motionpred.framework.model import KinematicModel
from motionpred.framework.report.scene import checked_obstacles
from motionpred.framework.scene.collision_body import CollisionBody, collision_body
from motionpred.framework.scene.signed_distance import (
    box_distance,
    capsule_distance,
    half_space_distance,
    sphere_distance,
)

#: Distance between the centres of a chain's spheres, a share of the capsule's radius.
SPHERE_SPACING = 0.25
#: A clearance below minus this (cm) is a collision: the square root of the default eps (1e-4 cm^2), 0.1 mm.
COLLISION_TOLERANCE_CM = 0.01

#: A solid of the scene as a function of points (..., 3) to signed distances (...,) and gradients (..., 3).
Solid = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Contacts:
    """Signed distances of the arm's spheres to each solid at T postures, and the gradients of those within a margin.

    Attributes
    ----------
    distance : ndarray, shape (T, S, K)
        cm, for the S spheres of the chain and the K solids: the O obstacles, then the body's capsules.
    instant, sphere, solid : ndarray of int, shape (A,)
        The A contacts whose distance is below the margin asked for (none where none was asked for).
    gradient : ndarray, shape (A, n)
        d distance / d q of each of them at its instant (cm/rad; per cm for prismatic joints).
    """

    distance: np.ndarray
    instant: np.ndarray
    sphere: np.ndarray
    solid: np.ndarray
    gradient: np.ndarray


class ClearanceGeometry:
    """The arm's sphere chains, the obstacles and the body capsules of one model and scene.

    Parameters
    ----------
    body : CollisionBody
    obstacles : mapping
        Checked obstacle lists (:func:`~motionpred.framework.report.scene.checked_obstacles`).
    """

    def __init__(self, body: CollisionBody, obstacles: Mapping[str, list[dict[str, Any]]]) -> None:
        self.body = body
        self.obstacle_names, self.solids = _solids(obstacles)
        ends = [point for capsule in body.arm for point in (capsule.start, capsule.end)]
        self._ends = ends + [point for capsule in body.body for point in (capsule.start, capsule.end)]
        start, _ = body.points(np.zeros((1, body.table.dof)), ends)
        segment, fraction, radius = [], [], []
        for index, capsule in enumerate(body.arm):
            length = float(np.linalg.norm(start[0, 2 * index + 1] - start[0, 2 * index]))
            count = max(1, math.ceil(length / (SPHERE_SPACING * capsule.radius)))
            segment += [index] * (count + 1)
            fraction += list(np.linspace(0.0, 1.0, count + 1))
            radius += [math.hypot(capsule.radius, 0.5 * length / count)] * (count + 1)
        #: Per sphere of the chain: its arm segment (S,), its place on the segment (S,) and its radius (S,) cm.
        self.segment, self.fraction, self.radius = np.array(segment), np.array(fraction), np.array(radius)

    @classmethod
    def of_model(cls, model: KinematicModel, obstacles: Mapping[str, Any] | None) -> ClearanceGeometry:
        """The geometry of ``model`` (see :func:`collision_body`) and the obstacles of a config node (checked)."""
        return cls(collision_body(model), checked_obstacles(obstacles))

    @property
    def n_obstacles(self) -> int:
        """O: the solids of the scene, which come first among the K solids of :class:`Contacts`."""
        return len(self.solids)

    def contacts(self, q: np.ndarray, margin: float | np.ndarray | None = None, body: bool = True) -> Contacts:
        """The distances at postures ``q`` (T, n) and the gradients of those below ``margin`` (cm; None: none).

        ``margin`` is one number or one per sphere and solid, shape (S, K); ``body`` False leaves the body's
        capsules out of the contacts (their distances are still given).
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        position, jacobian = self.body.points(q, self._ends)
        arm, obstacles = 2 * len(self.body.arm), self.n_obstacles
        first, last = 2 * self.segment, 2 * self.segment + 1
        s = self.fraction[None, :, None]
        centre = (1.0 - s) * position[:, first] + s * position[:, last]  # (T, S, 3)
        count, spheres, dof = q.shape[0], len(self.segment), q.shape[1]
        solids = obstacles + len(self.body.body)
        distance = np.empty((count, spheres, solids))
        grad_centre = np.empty((count, spheres, solids, 3))
        for k, solid in enumerate(self.solids):
            distance[:, :, k], grad_centre[:, :, k] = solid(centre)
        body_ends = position[:, arm:].reshape(count, -1, 2, 3)
        grad_ends = np.empty((count, spheres, len(self.body.body), 2, 3))
        for k, capsule in enumerate(self.body.body):
            ends = body_ends[:, None, k]
            found = capsule_distance(centre, ends[..., 0, :], ends[..., 1, :], capsule.radius)
            distance[:, :, obstacles + k], grad_centre[:, :, obstacles + k] = found[:2]
            grad_ends[:, :, k, 0], grad_ends[:, :, k, 1] = found[2:]
        distance -= self.radius[None, :, None]
        if margin is None:
            none = np.zeros(0, dtype=int)
            return Contacts(distance, none, none, none, np.zeros((0, dof)))
        near = distance < margin
        if not body:
            near[:, :, obstacles:] = False
        instant, sphere, solid = np.nonzero(near)
        fraction = self.fraction[sphere][:, None, None]
        centre_jac = (1.0 - fraction) * jacobian[instant, first[sphere]] + fraction * jacobian[instant, last[sphere]]
        gradient = np.einsum("ac,acn->an", grad_centre[instant, sphere, solid], centre_jac)
        on_body = np.flatnonzero(solid >= obstacles)
        if on_body.size:
            capsule = solid[on_body] - obstacles
            at = instant[on_body]
            ends_jac = jacobian[at[:, None], arm + 2 * capsule[:, None] + np.arange(2)]  # (B', 2, 3, n)
            gradient[on_body] += np.einsum("aec,aecn->an", grad_ends[at, sphere[on_body], capsule], ends_jac)
        return Contacts(distance, instant, sphere, solid, gradient)

    def smallest(self, q: np.ndarray) -> dict[str, float | str]:
        """The smallest clearances over postures ``q`` (T, n) and where they are.

        Returns
        -------
        dict
            ``clearance_scene_cm`` (NaN without obstacles), ``clearance_scene_at`` (``"<arm segment> -
            <obstacle>"``), ``clearance_body_cm``, ``clearance_body_at`` (``"<arm segment> - <body capsule>"``).
        """
        distance = self.contacts(q).distance
        names = [capsule.name for capsule in self.body.arm]
        solids = [*self.obstacle_names, *(capsule.name for capsule in self.body.body)]
        result: dict[str, float | str] = {}
        for key, part in (("scene", distance[:, :, : self.n_obstacles]), ("body", distance[:, :, self.n_obstacles :])):
            result[f"clearance_{key}_cm"], result[f"clearance_{key}_at"] = float("nan"), ""
            if part.size:
                _, sphere, solid = np.unravel_index(np.argmin(part), part.shape)
                solid += 0 if key == "scene" else self.n_obstacles
                result[f"clearance_{key}_cm"] = float(part.min())
                result[f"clearance_{key}_at"] = f"{names[self.segment[sphere]]} - {solids[solid]}"
        return result


def collision_metrics(geometry: ClearanceGeometry | None, q: np.ndarray) -> dict[str, float | str | bool]:
    """The clearance metrics of result.json on postures ``q`` (D, n) (the 10x grid): :meth:`ClearanceGeometry.smallest`
    and ``collision_free`` (no clearance below ``-COLLISION_TOLERANCE_CM``); NaN, empty and True without a geometry
    (a model that gives none)."""
    if geometry is None:
        return {
            "clearance_scene_cm": float("nan"),
            "clearance_scene_at": "",
            "clearance_body_cm": float("nan"),
            "clearance_body_at": "",
            "collision_free": True,
        }
    smallest = geometry.smallest(q)
    worst = min(smallest["clearance_body_cm"], np.nan_to_num(smallest["clearance_scene_cm"], nan=np.inf))
    return {**smallest, "collision_free": bool(worst >= -COLLISION_TOLERANCE_CM)}


def _solids(obstacles: Mapping[str, list[dict[str, Any]]]) -> tuple[list[str], list[Solid]]:
    """The names (``"boxes[0]"``) and distance functions of checked obstacles."""
    names: list[str] = []
    solids: list[Solid] = []
    for number, item in enumerate(obstacles.get("spheres", [])):
        names.append(f"spheres[{number}]")
        solids.append(lambda p, c=np.array(item["center"]), r=item["radius"]: sphere_distance(p, c, r))
    for number, item in enumerate(obstacles.get("capsules", [])):
        names.append(f"capsules[{number}]")
        solids.append(
            lambda p, a=np.array(item["a"]), b=np.array(item["b"]), r=item["radius"]: capsule_distance(p, a, b, r)[:2]
        )
    for number, item in enumerate(obstacles.get("boxes", [])):
        names.append(f"boxes[{number}]")
        rotation = None if item.get("rotation") is None else np.array(item["rotation"])
        solids.append(
            lambda p, c=np.array(item["center"]), s=np.array(item["size"]), r=rotation: box_distance(p, c, s, r)
        )
    for number, item in enumerate(obstacles.get("half_spaces", [])):
        names.append(f"half_spaces[{number}]")
        solids.append(lambda p, n=np.array(item["normal"]), c=item["offset"]: half_space_distance(p, n, c))
    return names, solids
