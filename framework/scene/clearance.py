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
from functools import partial
from typing import Any, Callable, Mapping

import numpy as np
from motionpred.framework.kinematics.dh import frame_poses
from motionpred.framework.model import KinematicModel
from motionpred.framework.scene.collision_body import CollisionBody, collision_body
from motionpred.framework.scene.obstacles import checked_obstacles
from motionpred.framework.scene.segment_bounds import (
    segment_box_bound,
    segment_half_space_distance,
    segment_segment_closest,
    segment_segment_distance,
)
from motionpred.framework.scene.signed_distance import (
    box_distance,
    capsule_distance,
    half_space_distance,
    sphere_distance,
)

#: Distance between the centres of a chain's spheres, a share of the capsule's radius.
SPHERE_SPACING = 0.25
#: The bounds of :meth:`ClearanceGeometry._segment_bounds` are lowered by this (cm) against rounding: a pair is
#: skipped only where its segment's bound is clearly beyond the margin.
BOUND_SLACK = 1e-6
#: The first margin (cm) of the search for the smallest clearance, and its growth from one try to the next.
SEARCH_START_CM = 4.0
SEARCH_GROWTH = 4.0
#: A clearance below minus this (cm) is a collision: the square root of the default eps (1e-4 cm^2), 0.1 mm.
COLLISION_TOLERANCE_CM = 0.01

#: A solid of the scene as a function of points (..., 3) to signed distances (...,) and gradients (..., 3).
Solid = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
#: A lower bound of a solid's distance to segments (their ends (..., 3) each), shape (...,).
Bound = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Contacts:
    """Signed distances of the arm's spheres to each solid at T postures, and the gradients of those within a margin.

    Attributes
    ----------
    distance : ndarray, shape (T, S, K)
        cm, for the S spheres of the chain and the K solids: the O obstacles, then the body's capsules;
        ``inf`` for a pair left out as beyond the margin asked for.
    instant, sphere, solid : ndarray of int, shape (A,)
        The A contacts whose distance is below the margin asked for (none where none was asked for).
    gradient : ndarray, shape (A, n) or (0, n)
        d distance / d q of each of them at its instant (cm/rad; per cm for prismatic joints); empty where
        no gradients were asked for.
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
        Checked obstacle lists (:func:`~motionpred.framework.scene.obstacles.checked_obstacles`).
    """

    def __init__(self, body: CollisionBody, obstacles: Mapping[str, list[dict[str, Any]]]) -> None:
        self.body = body
        self.obstacle_names, self.solids, self._bounds = _solids(obstacles)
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
        self._body_radius = np.array([capsule.radius for capsule in body.body])
        counts = np.bincount(self.segment, minlength=len(body.arm))
        #: Per arm segment: its first sphere, its count of spheres and their radius (cm).
        self._first, self._count = np.concatenate([[0], np.cumsum(counts)[:-1]]), counts
        self._segment_radius = self.radius[self._first]
        self._arm_radius = np.array([capsule.radius for capsule in body.arm])

    @classmethod
    def of_model(cls, model: KinematicModel, obstacles: Mapping[str, Any] | None) -> ClearanceGeometry:
        """The geometry of ``model`` (see :func:`collision_body`) and the obstacles of a config node (checked)."""
        return cls(collision_body(model), checked_obstacles(obstacles))

    @property
    def n_obstacles(self) -> int:
        """O: the solids of the scene, which come first among the K solids of :class:`Contacts`."""
        return len(self.solids)

    def contacts(
        self, q: np.ndarray, margin: float | np.ndarray | None = None, body: bool = True, gradient: bool = True
    ) -> Contacts:
        """The distances at postures ``q`` (T, n) and the gradients of those below ``margin`` (cm; None: none).

        ``margin`` is one number or one per sphere and solid, shape (S, K); ``body`` False leaves the body's
        capsules out of the contacts; ``gradient`` False leaves their gradients out (an empty (0, n) array).
        With a margin, the distances of the spheres of an arm segment that a
        lower bound of the segment's distance (:mod:`motionpred.framework.scene.segment_bounds`) puts beyond
        it are not computed: ``inf`` in :attr:`Contacts.distance`.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        poses = frame_poses(self.body.table, q)
        position = self.body.positions(poses, self._ends)

        def jacobians(at: np.ndarray) -> np.ndarray:
            return self.body.jacobians(poses[at], position[at], self._ends)

        return self._contacts_at(
            position, jacobians if gradient and margin is not None else None, q.shape[1], margin, body
        )

    def _contacts_at(
        self,
        position: np.ndarray,
        jacobians: Callable[[np.ndarray], np.ndarray] | None,
        dof: int,
        margin: float | np.ndarray | None,
        body: bool = True,
    ) -> Contacts:
        """:meth:`contacts` from the positions (T, P, 3) of the capsules' ends and what gives their Jacobians
        (U, P, 3, n) at U given instants (U,), called only where a contact needs them, for the instants that hold
        one (None: no gradients)."""
        arm, obstacles = 2 * len(self.body.arm), self.n_obstacles
        count, spheres = position.shape[0], len(self.segment)
        solids = obstacles + len(self.body.body)
        arm_ends = position[:, :arm].reshape(count, -1, 2, 3)  # (T, A, 2, 3)
        body_ends = position[:, arm:].reshape(count, -1, 2, 3)  # (T, B, 2, 3)
        if margin is None:
            instant, sphere, solid = (index.ravel() for index in np.indices((count, spheres, solids)))
        else:
            limit = np.array(np.broadcast_to(margin, (spheres, solids)), dtype=float)
            if not body:
                limit[:, obstacles:] = -np.inf
            reach = np.maximum.reduceat(limit, self._first, axis=0)  # (A, K): the largest margin of each segment
            at, segment, solid = np.nonzero(self._segment_bounds(arm_ends, body_ends) < reach[None])
            runs = self._count[segment]
            instant, solid = np.repeat(at, runs), np.repeat(solid, runs)
            within = np.arange(runs.sum()) - np.repeat(np.cumsum(runs) - runs, runs)
            sphere = np.repeat(self._first[segment], runs) + within
        s = self.fraction[sphere][:, None]
        first, last = 2 * self.segment[sphere], 2 * self.segment[sphere] + 1
        centre = (1.0 - s) * position[instant, first] + s * position[instant, last]  # (E, 3)
        found, grad_centre, grad_ends = self._distances(centre, body_ends, instant, solid)
        found -= self.radius[sphere]
        distance = np.full((count, spheres, solids), np.inf)
        distance[instant, sphere, solid] = found
        if margin is None:
            none = np.zeros(0, dtype=int)
            return Contacts(distance, none, none, none, np.zeros((0, dof)))
        near = np.flatnonzero(found < limit[sphere, solid])
        instant, sphere, solid, first, last = instant[near], sphere[near], solid[near], first[near], last[near]
        if jacobians is None:
            return Contacts(distance, instant, sphere, solid, np.zeros((0, dof)))
        if not near.size:
            return Contacts(distance, instant, sphere, solid, np.zeros((0, dof)))
        present, local = np.unique(instant, return_inverse=True)
        jacobian = jacobians(present)  # (U, P, 3, n)
        s = s[near][:, :, None]
        centre_jac = (1.0 - s) * jacobian[local, first] + s * jacobian[local, last]  # (A', 3, n)
        gradient = np.einsum("ac,acn->an", grad_centre[near], centre_jac)
        on_body = np.flatnonzero(solid >= obstacles)
        if on_body.size:
            capsule = solid[on_body] - obstacles
            ends_jac = jacobian[local[on_body, None], arm + 2 * capsule[:, None] + np.arange(2)]  # (B', 2, 3, n)
            gradient[on_body] += np.einsum("aec,aecn->an", grad_ends[near[on_body]], ends_jac)
        return Contacts(distance, instant, sphere, solid, gradient)

    def _distances(
        self, centre: np.ndarray, body_ends: np.ndarray, instant: np.ndarray, solid: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Signed distances (E,) of spheres at ``centre`` (E, 3) to their solids (E,), gradients in the centres
        (E, 3) and in the body capsules' ends (E, 2, 3; zero for an obstacle). The spheres' radii are not yet
        subtracted."""
        distance = np.empty(len(solid))
        grad_centre = np.empty((len(solid), 3))
        grad_ends = np.zeros((len(solid), 2, 3))
        for k, shape in enumerate(self.solids):
            picked = solid == k
            distance[picked], grad_centre[picked] = shape(centre[picked])
        picked = np.flatnonzero(solid >= self.n_obstacles)
        capsule = solid[picked] - self.n_obstacles
        ends = body_ends[instant[picked], capsule]  # (E', 2, 3)
        found = capsule_distance(centre[picked], ends[:, 0], ends[:, 1], self._body_radius[capsule])
        distance[picked], grad_centre[picked] = found[:2]
        grad_ends[picked, 0], grad_ends[picked, 1] = found[2:]
        return distance, grad_centre, grad_ends

    def _segment_bounds(self, arm_ends: np.ndarray, body_ends: np.ndarray) -> np.ndarray:
        """Lower bounds (T, A, K) of the distances of each arm segment's spheres to each solid, cm."""
        a, b = arm_ends[:, :, 0], arm_ends[:, :, 1]  # (T, A, 3)
        bounds = np.empty(a.shape[:2] + (self.n_obstacles + body_ends.shape[1],))
        for k, bound in enumerate(self._bounds):
            bounds[:, :, k] = bound(a, b)
        axis = segment_segment_distance(
            a[:, :, None], b[:, :, None], body_ends[:, None, :, 0], body_ends[:, None, :, 1]
        )
        bounds[:, :, self.n_obstacles :] = axis - self._body_radius
        return bounds - self._segment_radius[None, :, None] - BOUND_SLACK

    def smallest(self, q: np.ndarray) -> dict[str, Any]:
        """The smallest clearances over postures ``q`` (T, n) and where they are.

        To the scene, searched with margins 4, 16, 64, ... cm until one holds a pair: the smallest distance
        found below a margin is the smallest of all, every pair left out being beyond it. To the body, from
        the two spheres around each arm segment's closest point to each capsule (:meth:`_smallest_to_body`).

        Returns
        -------
        dict
            ``clearance_scene_cm`` (NaN without obstacles), ``clearance_scene_at`` (``"<arm segment> -
            <obstacle>"``), ``clearance_body_cm``, ``clearance_body_at`` (``"<arm segment> - <body capsule>"``).
        """
        names = [capsule.name for capsule in self.body.arm]
        solids = [*self.obstacle_names, *(capsule.name for capsule in self.body.body)]
        spheres, obstacles = len(self.segment), self.n_obstacles
        q = np.atleast_2d(np.asarray(q, dtype=float))
        position = self.body.point_positions(q, self._ends)
        dof = q.shape[1]
        result: dict[str, float | str] = {}
        for key, columns in (("scene", slice(0, obstacles)), ("body", slice(obstacles, len(solids)))):
            result[f"clearance_{key}_cm"], result[f"clearance_{key}_at"] = float("nan"), ""
            if columns.start == columns.stop:
                continue
            if key == "body":
                distance, sphere, solid = self._smallest_to_body(position)
                result["clearance_body_cm"] = distance
                result["clearance_body_at"] = f"{names[self.segment[sphere]]} - {solids[solid]}"
                continue
            reach = SEARCH_START_CM
            while True:
                limit = np.full((spheres, len(solids)), -np.inf)
                limit[:, columns] = reach
                found = self._contacts_at(position, None, dof, limit)
                if found.instant.size:
                    break
                reach *= SEARCH_GROWTH
            near = found.distance[found.instant, found.sphere, found.solid]
            best = int(np.argmin(near))
            result[f"clearance_{key}_cm"] = float(near[best])
            where = f"{names[self.segment[found.sphere[best]]]} - {solids[found.solid[best]]}"
            result[f"clearance_{key}_at"] = where
        return result

    def _smallest_to_body(self, position: np.ndarray) -> tuple[float, int, int]:
        """The smallest distance (cm) of the arm's spheres to the body's capsules at the postures whose capsule ends
        are ``position`` (T, P, 3), its sphere and its solid (an index of the K solids of :class:`Contacts`).

        Along an arm segment's chain of equal spheres, a sphere's distance to a capsule is its centre's distance
        to the capsule's axis (a convex function of the place on the segment) less the two radii, so the chain's
        smallest is at one of the two spheres around the segment's closest point to the axis. The chain lies at
        most its spheres' excess radius over the segment's (0.8 % of it) closer than its capsule, so only the
        pairs of segment and capsule whose capsule distance is within that excess of the smallest are computed.
        Those distances are computed only for the pairs that a lower bound (the distance of the segments'
        midpoints less their half lengths) does not put beyond that excess of the pair with the smallest bound.
        """
        count, arm = position.shape[0], 2 * len(self.body.arm)
        arm_ends = position[:, :arm].reshape(count, -1, 2, 3)  # (T, A, 2, 3)
        body_ends = position[:, arm:].reshape(count, -1, 2, 3)  # (T, B, 2, 3)
        radii = self._body_radius + self._arm_radius[:, None]  # (A, B)
        excess = self._segment_radius - self._arm_radius  # (A,)
        bound = _midpoint_bound(arm_ends, body_ends) - radii  # (T, A, B), at most each pair's capsule distance
        first = np.unravel_index(int(np.argmin(bound)), bound.shape)
        upper = segment_segment_closest(*arm_ends[first[:2]], *body_ends[first[0], first[2]])[0] - radii[first[1:]]
        at, segment, capsule = np.nonzero(bound - excess[:, None] <= upper + BOUND_SLACK)
        axis, place = segment_segment_closest(
            arm_ends[at, segment, 0], arm_ends[at, segment, 1], body_ends[at, capsule, 0], body_ends[at, capsule, 1]
        )  # (E,): the pairs the bound keeps
        gap = axis - radii[segment, capsule]
        near = np.flatnonzero(gap - excess[segment] <= gap.min() + BOUND_SLACK)
        at, segment, capsule = at[near], segment[near], capsule[near]
        steps = self._count[segment] - 1
        low = np.minimum(np.floor(place[near] * steps).astype(int), steps - 1)
        sphere = (self._first[segment] + low)[:, None] + np.arange(2)  # (E, 2): the spheres around the place
        instant, sphere, solid = np.repeat(at, 2), sphere.ravel(), np.repeat(capsule, 2) + self.n_obstacles
        s = self.fraction[sphere][:, None]
        first, last = 2 * self.segment[sphere], 2 * self.segment[sphere] + 1
        centre = (1.0 - s) * position[instant, first] + s * position[instant, last]
        found = self._distances(centre, body_ends, instant, solid)[0] - self.radius[sphere]
        best = int(np.argmin(found))
        return float(found[best]), int(sphere[best]), int(solid[best])


def _midpoint_bound(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Lower bounds (T, A, B) of the distances between segments ``first`` (T, A, 2, 3) and ``second`` (T, B, 2, 3),
    cm: the distance of their midpoints less both half lengths (every point lies that near its midpoint)."""
    middle_first, middle_second = first.mean(axis=2), second.mean(axis=2)
    half_first = 0.5 * np.linalg.norm(first[:, :, 1] - first[:, :, 0], axis=-1)
    half_second = 0.5 * np.linalg.norm(second[:, :, 1] - second[:, :, 0], axis=-1)
    apart = np.linalg.norm(middle_first[:, :, None] - middle_second[:, None], axis=-1)
    return apart - half_first[:, :, None] - half_second[:, None]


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


def _solids(obstacles: Mapping[str, list[dict[str, Any]]]) -> tuple[list[str], list[Solid], list[Bound]]:
    """The names (``"boxes[0]"``), distance functions and segment bounds of checked obstacles."""
    names: list[str] = []
    solids: list[Solid] = []
    bounds: list[Bound] = []
    for number, item in enumerate(obstacles.get("spheres", [])):
        shape = {"center": np.array(item["center"]), "radius": item["radius"]}
        names.append(f"spheres[{number}]")
        solids.append(partial(sphere_distance, **shape))
        bounds.append(partial(_sphere_bound, **shape))
    for number, item in enumerate(obstacles.get("capsules", [])):
        shape = {"c": np.array(item["a"]), "d": np.array(item["b"]), "radius": item["radius"]}
        names.append(f"capsules[{number}]")
        solids.append(partial(_capsule_solid, **shape))
        bounds.append(partial(_capsule_bound, **shape))
    for number, item in enumerate(obstacles.get("boxes", [])):
        shape = {"center": np.array(item["center"]), "size": np.array(item["size"]), "rotation": item.get("rotation")}
        names.append(f"boxes[{number}]")
        solids.append(partial(box_distance, **shape))
        bounds.append(partial(segment_box_bound, **shape))
    for number, item in enumerate(obstacles.get("half_spaces", [])):
        shape = {"normal": np.array(item["normal"]), "offset": item["offset"]}
        names.append(f"half_spaces[{number}]")
        solids.append(partial(half_space_distance, **shape))
        bounds.append(partial(segment_half_space_distance, **shape))
    return names, solids, bounds


def _sphere_bound(a: np.ndarray, b: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """The distance of segments ``a b`` to a sphere (exact: the centre's distance to the segment, less the radius)."""
    return capsule_distance(center, a, b, radius)[0]


def _capsule_solid(p: np.ndarray, c: np.ndarray, d: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """A fixed capsule's signed distance and gradient at points ``p``."""
    return capsule_distance(p, c, d, radius)[:2]


def _capsule_bound(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, radius: float) -> np.ndarray:
    """The distance of segments ``a b`` to a capsule about ``c d`` (exact)."""
    return segment_segment_distance(a, b, c, d) - radius
