"""Collision avoidance: the arm's squared intrusion into a margin around the scene and the body as a penalty, or
the clearances as inequality constraints."""

from __future__ import annotations

import numpy as np
from motionpred.framework.checks import positive
from motionpred.framework.errors import UserError
from motionpred.framework.objective import (
    MotionContext,
    Objective,
    SampleGradient,
    SampleHessian,
    SampleInequalities,
    Samples,
)
from motionpred.framework.registry import register
from motionpred.framework.scene.clearance import ClearanceGeometry, Contacts
from motionpred.framework.scene.clearance_constraints import clearance_rows


@register("objective", "clearance")
class Clearance(Objective):
    """f = sum over the instants and the contacts of ``max(0, m - d)^2`` (cm^2).

    ``d`` is the signed distance (cm, negative inside) of each sphere covering the upper arm, forearm
    and hand (:mod:`motionpred.framework.scene.clearance`) to each obstacle of the scene and, where
    ``body``, to each capsule of the trunk and thighs. ``m`` is ``margin``, except for a pair that is
    nearer than that at the initial or the final posture (the forearm resting on the table at ``rest``):
    there it is that nearer distance (not below 0), so the arm may leave the table at its own pace and is
    kept from sinking into it (the end postures are fixed; their distances are no choice of the motion's).
    A penalty, not a constraint: the term is zero
    where every distance is at least ``margin`` and grows with the square of the intrusion; its
    weight against the other terms sets how far into the margin the optimum may come. The gradient
    is exact; the curvature is the Gauss-Newton one of those residuals, ``2 sum g g^T`` per instant
    (``g`` the gradient of an intruding distance in the joints). A run with obstacles gets this term
    with its defaults where its objective has none (docs/scene.md).

    With ``as_constraint`` the term is no penalty but inequality constraints of the solvers that take them
    (:attr:`~motionpred.framework.solver.Solver.term_constraints`: ``scipy_slsqp``, ``nlopt_slsqp``, ``ipopt``):
    at every instant but the two ends (the end postures are fixed) and for each solid, the
    Kreisselmeier-Steinhauser aggregate of the spheres' ``m - d`` at most 0, and for a pair nearer than ``margin``
    at an end posture its own ``m - d`` (:mod:`motionpred.framework.scene.clearance_constraints`), so every sphere
    keeps at least its margin ``m``;
    ``weight`` then plays no part.

    Parameters
    ----------
    weight : float
    margin : float
        cm, > 0: the clearance below which the term acts (as a constraint: the clearance kept).
    body : bool
        Whether the arm's clearance to the trunk and thighs counts too.
    as_constraint : bool
        Impose the clearances as inequality constraints instead of penalizing them.
    sharpness : float
        1/cm, > 0: rho of the constraints' aggregate; it overestimates the largest intrusion by at most
        ``log(1 + A) / rho`` for A spheres equally near.
    """

    needs_scene = True

    def __init__(
        self,
        weight: float = 1.0e4,
        margin: float = 1.0,
        body: bool = True,
        as_constraint: bool = False,
        sharpness: float = 50.0,
    ) -> None:
        super().__init__(weight)
        self.margin = positive("objective.clearance.margin", margin)
        for field, value in (("body", body), ("as_constraint", as_constraint)):
            if not isinstance(value, bool):
                raise UserError(f"objective.clearance.{field} must be true or false; got {value!r}")
        self.body = body
        self.as_constraint = as_constraint
        self.sharpness = positive("objective.clearance.sharpness", sharpness)
        self._last: tuple[np.ndarray, Contacts] | None = None
        self._ends: tuple[MotionContext, np.ndarray] | None = None

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        contacts = self._contacts(samples)
        margins = self._margins(samples)[contacts.sphere, contacts.solid]
        intrusion = margins - contacts.distance[contacts.instant, contacts.sphere, contacts.solid]
        grad = np.zeros_like(samples.q)
        _sum_by_instant(grad[0], contacts.instant, -2.0 * intrusion[:, None] * contacts.gradient)
        return float(np.sum(intrusion**2)), SampleGradient(q=grad)

    def hessian(self, samples: Samples) -> SampleHessian:
        contacts = self._contacts(samples)
        count, dof = samples.q.shape[1], samples.q.shape[2]
        blocks = np.zeros((count, dof, dof))
        _sum_by_instant(blocks, contacts.instant, 2.0 * contacts.gradient[:, :, None] * contacts.gradient[:, None, :])
        return SampleHessian(q=np.zeros_like(samples.q), blocks=blocks[:, None, :, None, :])

    def inequalities(self, samples: Samples, curvature: bool = False) -> SampleInequalities:
        """Per instant but the two ends (instant-major): the aggregate of ``m - d`` of each solid, then ``m - d`` of
        each pair nearer than ``margin`` at an end posture (cm)."""
        count, dof = samples.q.shape[1], samples.q.shape[2]
        margins = self._margins(samples)
        single = margins < self.margin
        if not self.body:
            single[:, _geometry(samples.context).n_obstacles :] = False
        rows = clearance_rows(
            _geometry(samples.context), samples.q[0, 1:-1], margins, self.sharpness, single, self.body, curvature
        )
        per_instant = rows.values.shape[1]
        return SampleInequalities(
            values=rows.values.ravel(),
            instant=np.repeat(np.arange(1, count - 1), per_instant),
            gradient=rows.gradient.reshape(-1, dof),
            curvature=None if rows.curvature is None else rows.curvature.reshape(-1, dof, dof),
        )

    def _contacts(self, samples: Samples) -> Contacts:
        """The contacts within the margin at the samples' postures, kept for the next call at the same postures."""
        geometry = _geometry(samples.context)
        q = samples.q[0]
        if self._last is None or not np.array_equal(self._last[0], q):
            self._last = (q.copy(), geometry.contacts(q, self._margins(samples), self.body))
        return self._last[1]

    def _margins(self, samples: Samples) -> np.ndarray:
        """The margin of each sphere and solid, (S, K) cm: ``margin``, or less where an end posture is nearer."""
        context = samples.context
        if self._ends is None or self._ends[0] is not context:
            ends = np.stack([context.q_init, context.q_final])
            nearest = _geometry(context).contacts(ends).distance.min(axis=0)
            self._ends = (context, np.clip(nearest, 0.0, self.margin))
        return self._ends[1]


def _geometry(context: MotionContext) -> ClearanceGeometry:
    """The scene geometry the run built into the problem's context."""
    if context.clearance is None:
        raise UserError("objective.clearance: the problem carries no scene geometry (it is built by the run)")
    return context.clearance


def _sum_by_instant(out: np.ndarray, instant: np.ndarray, rows: np.ndarray) -> None:
    """Add each of ``rows`` (A, ...) into ``out`` (T, ...) at its instant (A,), in place."""
    if not instant.size:
        return
    order = np.argsort(instant, kind="stable")
    present, starts = np.unique(instant[order], return_index=True)
    out[present] += np.add.reduceat(rows[order], starts, axis=0)
