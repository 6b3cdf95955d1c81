"""The straightness of a synchronous reach as a term of the end-posture prediction.

Joint-space minimum jerk moves every joint on one time profile, so the posture runs along the straight
joint-space line ``q(s) = q0 + s (qe - q0)``, ``0 <= s <= 1``, from the initial posture ``q0`` to the end
posture ``qe``, and the hand path depends on the end posture alone. This term measures how far that path
bows from the straight line through the hand's start ``p0 = x(q0)`` and the target ``g``: at the points
``s_k`` (:data:`LINE_FRACTIONS`) of the joint-space line,

    L(qe) = w / (K |g - p0|^2) sum_k |P (x(q(s_k)) - p0)|^2,    P = I - a a^T,  a = (g - p0) / |g - p0|,

the mean squared perpendicular distance over the line's length squared (the square of the linearity index
of :func:`motionpred.framework.results.realism.path_straightness`, as a mean instead of a maximum), times the
weight ``w`` against the weighted displacement ``sum_i w_i (q_i - qR_i)^2`` (rad^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from motionpred.framework.model import KinematicModel

#: Fractions s of the joint-space line from the initial to the end posture where the hand is measured.
LINE_FRACTIONS = np.linspace(0.0, 1.0, 7)[1:-1]


@dataclass(frozen=True)
class LineStraightness:
    """The hand's mean squared deviation from the start-target line along the joint-space line to ``qe``.

    Attributes
    ----------
    model : KinematicModel
    q_init : ndarray, shape (n,)
        q0, the initial posture (rad; cm for prismatic joints).
    target : ndarray, shape (3,)
        g, the hand's target, cm.
    weight : float
        w > 0, dimensionless (the term is in the units of the weighted displacement, rad^2).
    progress : float
        c >= 0: the share of the hand's lag along the line, ``c (a . d_k - s_k |g - p0|)^2``, added to each
        point's squared distance across it (``d_k = x(q(s_k)) - p0``); at c = 1 the term is the hand's mean squared
        distance from ``p0 + s_k (g - p0)``, the point of a straight path on the joints' time profile, so the hand's
        speed along the line follows the joints' (minimum-jerk) profile. 0 by default: the distance across alone.
    """

    model: KinematicModel
    q_init: np.ndarray
    target: np.ndarray
    weight: float
    progress: float = 0.0

    def _geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """The hand's start p0 (3,), the map M = P + sqrt(c) a a^T (3, 3) of the offsets (P across the line),
        the aims sqrt(c) s_k (g - p0) (K, 3) and the scale w / (K |g - p0|^2): the residuals M d_k - aims_k."""
        start = self.model.fk(self.q_init)
        line = np.asarray(self.target, dtype=float) - start
        length2 = float(line @ line)
        if length2 == 0.0:
            return start, np.zeros((3, 3)), np.zeros((LINE_FRACTIONS.size, 3)), 0.0
        along = np.outer(line, line) / length2
        root = np.sqrt(self.progress)
        mapping = np.eye(3) - along + root * along
        aims = root * LINE_FRACTIONS[:, None] * line[None, :]
        return start, mapping, aims, self.weight / (LINE_FRACTIONS.size * length2)

    def _postures(self, q: np.ndarray) -> np.ndarray:
        """The postures q(s_k) of the joint-space line, shape (K, n)."""
        return self.q_init[None, :] + LINE_FRACTIONS[:, None] * (q - self.q_init)[None, :]

    def value(self, q: np.ndarray) -> float:
        """L at end posture ``q`` (n,) (rad^2 equivalent)."""
        start, mapping, aims, scale = self._geometry()
        residuals = (self.model.fk(self._postures(q)) - start) @ mapping - aims
        return scale * float(np.sum(residuals**2))

    def value_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        """L and its gradient (n,) at ``q`` (n,): ``2 scale sum_k s_k J_k^T M r_k``, ``r_k = M d_k - aims_k``
        (:meth:`_geometry`; M symmetric)."""
        start, mapping, aims, scale = self._geometry()
        hands, jacobians = self.model.fk_jacobian(self._postures(q))
        residuals = (hands - start) @ mapping - aims
        gradient = 2.0 * scale * np.einsum("k,ka,kan->n", LINE_FRACTIONS, residuals @ mapping, jacobians)
        return scale * float(np.sum(residuals**2)), gradient

    def newton_terms(self, q: np.ndarray, exact: bool) -> tuple[float, np.ndarray, np.ndarray]:
        """L, its gradient (n,) and its Hessian (n, n) at ``q`` (n,)
        (:class:`motionpred.framework.numerics.posture_newton.PostureTerm`).

        The Hessian is ``2 scale sum_k s_k^2 (J_k^T M^2 J_k + sum_a (M r_k)_a d^2 x_a / dq^2 (q(s_k)))``; with
        ``exact`` false the first (Gauss-Newton, positive semi-definite) part alone.
        """
        start, mapping, aims, scale = self._geometry()
        postures = self._postures(q)
        if exact:
            weighed = ((self.model.fk(postures) - start) @ mapping - aims) @ mapping
            hands, jacobians, curvature = self.model.fk_derivatives(postures, weighed)
        else:
            hands, jacobians = self.model.fk_jacobian(postures)
        residuals = (hands - start) @ mapping - aims
        mapped = np.einsum("ab,kbn->kan", mapping @ mapping, jacobians)
        squared = LINE_FRACTIONS**2
        hessian = 2.0 * scale * np.einsum("k,kam,kan->mn", squared, jacobians, mapped)
        if exact:
            hessian += 2.0 * scale * np.einsum("k,kmn->mn", squared, curvature)
        gradient = 2.0 * scale * np.einsum("k,ka,kan->n", LINE_FRACTIONS, residuals @ mapping, jacobians)
        return scale * float(np.sum(residuals**2)), gradient, hessian
