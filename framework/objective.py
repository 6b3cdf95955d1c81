"""The objective interface: terms written against the sampled trajectory.

An objective sees the trajectory at the instants (:class:`Samples`) and returns
its value and its gradient with respect to those samples (:class:`SampleGradient`);
the problem applies the chain rule to the design variables, so an objective never
knows which parameterization is in use.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np
from motionpred.framework.errors import UserError

if TYPE_CHECKING:
    from motionpred.framework.dynamics.inverse import InverseDynamics
    from motionpred.framework.model import KinematicModel
    from motionpred.framework.scene.clearance import ClearanceGeometry


@dataclass(frozen=True)
class MotionContext:
    """What stays fixed over one motion problem.

    Attributes
    ----------
    times : ndarray, shape (T,)
        Normalized instants.
    path : ndarray, shape (T, 3)
        Path points, cm.
    q_init, q_final, neutral, lower, upper, weights : ndarray, shape (n,)
        End postures, neutral posture, joint limits and the model's discomfort weights.
    parts : tuple of str, length n
        Body part of each joint.
    dynamics : InverseDynamics or None
        The subject's body, the load and the movement's duration, where a term or the outputs need
        joint torques (:attr:`Objective.needs_dynamics`); None otherwise.
    constrained : ndarray of bool, shape (T,), or None
        The instants at which the hand must stay within eps of its path point; None: every
        instant (a ``free`` path constrains its ends only).
    clearance : ClearanceGeometry or None
        The arm's collision shapes, the body's and the scene's obstacles, where a term needs them
        (:attr:`Objective.needs_scene`); None otherwise.
    """

    times: np.ndarray
    path: np.ndarray
    q_init: np.ndarray
    q_final: np.ndarray
    neutral: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    weights: np.ndarray
    parts: tuple[str, ...]
    dynamics: InverseDynamics | None = None
    constrained: np.ndarray | None = None
    clearance: ClearanceGeometry | None = None

    @property
    def path_rows(self) -> np.ndarray | slice:
        """Index of the constrained instants into the (T, ...) arrays: every instant where ``constrained`` is None."""
        return slice(None) if self.constrained is None else np.flatnonzero(self.constrained)

    @classmethod
    def of_model(
        cls,
        model: KinematicModel,
        times: np.ndarray,
        path: np.ndarray,
        q_init: np.ndarray,
        q_final: np.ndarray,
        dynamics: InverseDynamics | None = None,
        constrained: np.ndarray | None = None,
        clearance: ClearanceGeometry | None = None,
    ) -> MotionContext:
        """The context of a motion of ``model`` from ``q_init`` to ``q_final`` along ``path`` (T, 3) at ``times`` (T,),
        the hand held to it at the ``constrained`` instants (T,) bool (None: at every instant), with the scene's
        ``clearance`` geometry where a term needs it."""
        return cls(
            times=times,
            path=path,
            q_init=q_init,
            q_final=q_final,
            neutral=model.neutral,
            lower=model.lower,
            upper=model.upper,
            weights=model.weights,
            parts=tuple(model.parts),
            dynamics=dynamics,
            constrained=None if constrained is None or np.all(constrained) else np.asarray(constrained, dtype=bool),
            clearance=clearance,
        )


class Samples:
    """The trajectory sampled at the instants.

    The hand positions and Jacobians are computed on first use where ``kinematics`` stands in for them, so that
    a term of the joint samples alone (jerk, inconsistency, ...) costs no forward kinematics.

    Parameters
    ----------
    q : ndarray, shape (4, T, n)
        Position, velocity, acceleration and jerk of every joint (rad, rad/s, ... per unit normalized time).
    hand : ndarray, shape (T, 3), or None
        Hand positions, cm; None: from ``kinematics``.
    jacobian : ndarray, shape (T, 3, n), or None
        Hand position Jacobians (cm/rad); None: from ``kinematics``.
    context : MotionContext
    kinematics : callable, optional
        ``kinematics(q[0]) -> (hand, jacobian)`` for postures (T, n); needed where ``hand`` or ``jacobian`` is None.
    """

    def __init__(
        self,
        q: np.ndarray,
        hand: np.ndarray | None,
        jacobian: np.ndarray | None,
        context: MotionContext,
        kinematics: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
    ) -> None:
        if (hand is None or jacobian is None) and kinematics is None:
            raise ValueError("Samples needs the hand and its Jacobian, or the kinematics that give them")
        self.q = q
        self.context = context
        self._hand = hand
        self._jacobian = jacobian
        self._kinematics = kinematics

    def _forward_kinematics(self) -> None:
        assert self._kinematics is not None, "checked in __init__"
        self._hand, self._jacobian = self._kinematics(self.q[0])

    @property
    def hand(self) -> np.ndarray:
        """Hand positions, shape (T, 3), cm."""
        if self._hand is None:
            self._forward_kinematics()
        assert self._hand is not None, "set by the kinematics"
        return self._hand

    @property
    def jacobian(self) -> np.ndarray:
        """Hand position Jacobians, shape (T, 3, n)."""
        if self._jacobian is None:
            self._forward_kinematics()
        assert self._jacobian is not None, "set by the kinematics"
        return self._jacobian


@dataclass
class SampleGradient:
    """Gradient of a term with respect to the samples.

    Attributes
    ----------
    q : ndarray, shape (4, T, n)
        d f / d q^(k)(t_j).
    hand : ndarray, shape (T, 3) or None
        d f / d x(t_j), for terms that depend on the hand position.
    """

    q: np.ndarray
    hand: np.ndarray | None = field(default=None)


@dataclass
class SampleHessian:
    """Second derivatives of a term with respect to the samples, for terms separable by sample.

    Attributes
    ----------
    q : ndarray, shape (4, T, n)
        d^2 f / d q^(k)(t_j)_i^2 (the mixed second derivatives are zero).
    hand : ndarray, shape (T,) or None
        ``h_j`` where d^2 f / d x(t_j)^2 = h_j I (3 x 3); the problem forms the
        Gauss-Newton term J^T h_j J with the hand Jacobian.
    gauss_newton : ndarray, shape (T, r, 4, n), or None
        For a term that is (about) a sum of squared residuals coupling the joints: ``G_j``, the
        Jacobian of r residuals of instant j with respect to that instant's samples (all 4 orders);
        the curvature is ``sum_j G_j^T G_j`` (with ``gauss_newton_mix``: of the mixed residuals).
    gauss_newton_mix : ndarray, shape (R, T), or None
        Residuals that mix the instants: residual set k is ``sum_j mix[k, j] g_j`` for the
        per-instant residuals g_j whose Jacobians are ``gauss_newton`` (e.g. differences in time).
    blocks : ndarray, shape (T, K, n, K, n), or None
        Second derivatives within each instant that couple the joints and the first K orders:
        ``blocks[j, k, i, l, p] = d^2 f / d q^(k)_i(t_j) d q^(l)_p(t_j)`` (symmetric), added to the rest.
    """

    q: np.ndarray
    hand: np.ndarray | None = field(default=None)
    gauss_newton: np.ndarray | None = field(default=None)
    gauss_newton_mix: np.ndarray | None = field(default=None)
    blocks: np.ndarray | None = field(default=None)


@dataclass(frozen=True)
class SampleInequalities:
    """Inequality constraints ``c_r <= 0`` that a term imposes instead of being minimized, each on one instant.

    Attributes
    ----------
    values : ndarray, shape (C,)
        ``c_r``, in the term's unit (cm for a clearance).
    instant : ndarray of int, shape (C,)
        The instant of each row; the same rows in the same order at every point of one problem.
    gradient : ndarray, shape (C, n)
        d c_r / d q(t_r), the positions of the row's instant.
    curvature : ndarray, shape (C, n, n), or None
        A positive semidefinite part of d^2 c_r / d q(t_r)^2, for the solvers that form the Lagrangian's Hessian;
        None where not asked for.
    """

    values: np.ndarray
    instant: np.ndarray
    gradient: np.ndarray
    curvature: np.ndarray | None


class Objective(ABC):
    """One term of the objective, ``weight * value(samples)``.

    Parameters
    ----------
    weight : float
        Non-negative multiplier of the term in the weighted sum.
    """

    plugin_name: str
    #: True where :meth:`hessian` does not depend on the samples (a term quadratic in the joint
    #: samples): the problem then pulls it back to the design variables once.
    constant_hessian: bool = False
    #: k > 1 for a term whose Hessian is dear to compute: the problem then pulls it back afresh at every
    #: k-th request only and reuses the last one in between (Shamanskii's lagged Newton method).
    hessian_every: int = 1
    #: True for a term of the joint torques: the problem's context then carries the body's dynamics.
    needs_dynamics: bool = False
    #: True for a term of the arm's clearance: the problem's context then carries the scene's geometry.
    needs_scene: bool = False
    #: True for a term imposed as inequality constraints (:meth:`inequalities`) rather than minimized: the
    #: problem leaves it out of the objective, and only a solver that takes such constraints
    #: (:attr:`~motionpred.framework.solver.Solver.term_constraints`) may solve the problem.
    as_constraint: bool = False

    def __init__(self, weight: float = 1.0) -> None:
        if not isinstance(weight, (int, float)) or not np.isfinite(weight) or weight < 0:
            raise UserError(f"objective.{self.plugin_name}.weight must be a number >= 0; got {weight!r}")
        self.weight = float(weight)

    @abstractmethod
    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        """The term's value (without ``weight``) and its gradient with respect to the samples."""

    def hessian(self, samples: Samples) -> SampleHessian | None:
        """The term's (Gauss-Newton) second derivatives with respect to the samples, or None if not given.

        Solvers that use curvature (the Gauss-Newton SQP) take the Hessian of a
        term that gives none from finite differences of its gradient.
        """
        return None

    @property
    def minimized(self) -> bool:
        """Whether the term is part of the objective: a weight above 0 and not imposed as constraints."""
        return self.weight != 0.0 and not self.as_constraint

    def inequalities(self, samples: Samples, curvature: bool = False) -> SampleInequalities:
        """The term's constraints at the samples (``curvature`` True: with their curvature), where
        :attr:`as_constraint`; a term that never is one has none."""
        raise NotImplementedError(f"objective {self.plugin_name} is not imposed as constraints")
