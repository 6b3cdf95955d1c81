"""The arm's clearances as smooth inequality constraints: one row per instant and solid, ``KS(m - d) <= 0`` (cm).

A row aggregates the intrusions ``g_i = m_i - d_i`` of the arm's spheres into one solid at one instant by the
Kreisselmeier-Steinhauser function (Kreisselmeier & Steinhauser 1979; the aggregate of structural optimization,
e.g. Martins & Poon 2005)::

    KS = g_0 + (1 / rho) log(1 + sum_i exp(rho (g_i - g_0)))

with a floor ``g_0 = -REACH / rho`` (a virtual pair that never moves). KS is smooth in the joints wherever the
distances are, and never below ``max(g_0, max_i g_i)``: a row at or below 0 keeps every sphere of that instant at
least its margin from that solid. It exceeds the largest intrusion by at most ``log(1 + A) / rho`` for A pairs
near their largest (0.07 cm for 31 spheres of a forearm lying flat at the default rho = 50 / cm), so the constraint is that
much conservative where many spheres are equally near. Pairs further than ``2 REACH / rho`` beyond their margin
are left out before their distances are computed (their weight in KS is below ``exp(-REACH)`` of the floor's, a
change below 1e-12 cm), so a row of a solid far from the arm costs nothing and is the floor, with zero gradient.

A pair of a sphere and a solid nearer than its margin at an end posture (the forearm lying on the table at
``rest``) gets a row of its own at each instant instead: the aggregate of its ``m - d`` (m the nearer end's
distance) and the floor alone, ``m - d`` itself within 1e-11 cm wherever it is near 0. The aggregate of many
equally near spheres would ask more than the margin at the motion's first and last instants, where a movement
that starts and ends at rest has hardly moved.

The gradient is exact: ``sum_i w_i dg_i/dq`` with ``w_i = exp(rho (g_i - KS))``. The curvature handed to the
solvers that form the Lagrangian's Hessian is KS's own, ``rho (sum_i w_i G_i G_i^T - G G^T)`` (``G_i = dg_i/dq``,
``G`` the row's gradient; positive semidefinite), without the distances' second derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.scene.clearance import ClearanceGeometry

#: The floor of a row lies this many ``1 / rho`` below 0, and the pairs left out twice as far beyond their margin.
REACH = 25.0


@dataclass(frozen=True)
class ClearanceRows:
    """The rows of :func:`clearance_rows` at T' instants: K' aggregates, then P pairs of their own.

    Attributes
    ----------
    values : ndarray, shape (T', K' + P)
        cm (<= 0: clear by the margin): KS of each solid, then KS of each pair of ``single`` with the floor.
    gradient : ndarray, shape (T', K' + P, n)
        d value / d q at the instant (cm/rad).
    curvature : ndarray, shape (T', K' + P, n, n) or None
        The positive semidefinite part of the aggregates' second derivatives in q (see the module); None where
        not asked for.
    """

    values: np.ndarray
    gradient: np.ndarray
    curvature: np.ndarray | None


def clearance_rows(
    geometry: ClearanceGeometry,
    q: np.ndarray,
    margins: np.ndarray,
    sharpness: float,
    single: np.ndarray,
    body: bool = True,
    curvature: bool = False,
) -> ClearanceRows:
    """The rows (see the module) of postures ``q`` (T', n) for margins (S, K) cm and ``sharpness`` rho (1/cm).

    ``single`` (S, K) of bool marks the P pairs that get a row of their own at each instant, the aggregate of
    ``m - d`` and the floor alone, and are left out of the solids' aggregates (the pairs that touch at an end posture, where an aggregate of many equally near
    spheres would ask more than the margin of the motion's first and last instants). ``body`` False leaves the
    body's capsules out: K' is then the obstacles' count, else all K solids. ``curvature`` True also gives the
    aggregates' curvature.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    count, dof = q.shape
    solids = len(geometry.solids) + (len(geometry.body.body) if body else 0)
    pairs = np.flatnonzero(single.ravel())
    rows = solids + pairs.size
    floor = -REACH / sharpness
    contacts = geometry.contacts(q, margins - 2.0 * floor, body)
    instant, sphere, solid = contacts.instant, contacts.sphere, contacts.solid
    intrusion = margins[sphere, solid] - contacts.distance[instant, sphere, solid]  # (A,): g_i
    slope = -contacts.gradient  # (A, n): d g_i / d q
    own = single[sphere, solid]
    row = solid.copy()  # each contact's row: its solid's aggregate, or its pair's own
    row[own] = solids + np.searchsorted(pairs, sphere[own] * single.shape[1] + solid[own])
    top = np.full((count, rows), floor)
    np.maximum.at(top, (instant, row), intrusion)
    lifted = np.exp(sharpness * (intrusion - top[instant, row]))  # (A,)
    total = np.exp(sharpness * (floor - top))
    np.add.at(total, (instant, row), lifted)
    values = top + np.log(total) / sharpness
    weight = lifted / total[instant, row]  # (A,): each pair's share, the floor's the rest
    gradient = np.zeros((count, rows, dof))
    np.add.at(gradient, (instant, row), weight[:, None] * slope)
    if not curvature:
        return ClearanceRows(values, gradient, None)
    second = np.zeros((count, rows, dof, dof))
    np.add.at(second, (instant, row), weight[:, None, None] * slope[:, :, None] * slope[:, None, :])
    second -= gradient[..., :, None] * gradient[..., None, :]
    return ClearanceRows(values, gradient, sharpness * second)
