"""Posture prediction: the least-discomfort posture that puts the hand on a target, and the end posture that
trades it against a straight hand path of a synchronous reach (:func:`straightened_posture`)."""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre
from motionpred.framework.kinematics.hand_orientation import (
    HandOrientation,
    orientation_constraint,
    orientation_error_deg,
)
from motionpred.framework.model import KinematicModel
from motionpred.framework.numerics.optimizers import Inequality, nlopt_minimize
from motionpred.framework.numerics.posture_newton import PostureTerm, newton_posture
from motionpred.framework.run.line_straightness import LineStraightness
from motionpred.framework.run.static_effort import StaticEffort

#: Newton's method puts the hand this fraction of eps (squared) inside the tolerance ball.
BALL_AIM = 0.98
#: Evaluation limit of each L-BFGS closest-posture search of ``screen_cm`` (a far target's gap settles in
#: 15-130 evaluations on santos21; the search stops earlier where it converges).
SCREEN_EVALUATIONS = 300
#: The straight-line end posture's continuation: Newton's method with the line term at these fractions of its
#: weight in turn, each from the last posture found (a posture bowing the hand's line less at each, instead of
#: the nearest local optimum of the full weight), each with the share of the hand's lag along the line it weighs
#: (:attr:`~motionpred.framework.run.line_straightness.LineStraightness.progress`): the distance across alone,
#: then the lag as much as the distance (the hand kept near the point of a straight minimum-jerk path, so that its
#: speed peaks mid-movement at about 1.875 times its mean: without that stage 2.18 at 0.41 of the movement at 95 %
#: of arm length toward (78,-30,50) on santos21, 1.96 at 0.47 with it; docs/predictive.md).
LINE_CONTINUATION = ((0.1, 0.0), (1.0, 0.0), (1.0, 1.0))
#: The straight-line end posture keeps every joint this share of its range from its limits (beyond the realism
#: criterion's 5 %), unless the least-displacement posture lies nearer already (it then moves no nearer).
LINE_LIMIT_MARGIN = 0.06
#: How near (cm) the continuation's stages before the last put the hand to the target (the last: 1e-6 sqrt(eps)).
LINE_STAGE_TOLERANCE = 1e-3
#: The straight-line end posture keeps the joints of these body parts within this much (rad) of the posture of
#: least displacement: the trunk where the displacement leans it (within arm's reach,
#: :data:`FREE_TRUNK_REACH_RATIO`; the line reshapes the arm) and the forearm's rotation within 30 deg, so that
#: the hand keeps its orientation near the predicted one (free, the forearm turns the palm up, by 53-85 deg on
#: santos21's reaches from rest; docs/predictive.md).
LINE_HELD_PARTS = {"torso": 0.0, "forearm": float(np.radians(30.0))}
#: Beyond arm's reach (the target farther from the shoulder centre at the initial posture than this many arm
#: lengths, :func:`~motionpred.framework.kinematics.body_frames.arm_length`) the trunk must move: there the
#: straight-line end posture frees its limits and anchors it to the least-displacement posture's with the weight
#: of :func:`trunk_anchor_weight` instead (held, the hand bowed by 0.319 at (78,-30,50) on santos21; freed
#: unanchored, the trunk jumped by 20 deg as the target crossed arm's length; docs/predictive.md).
FREE_TRUNK_REACH_RATIO = 1.0
#: The trunk anchor's scale A (rad^-2, in the displacement's units) and power p: each trunk joint's deviation
#: from the least-displacement posture weighs ``A / (r - 1)^p`` at reach ratio r beyond
#: :data:`FREE_TRUNK_REACH_RATIO`, so that the trunk's recruitment grows gradually with the distance beyond reach.
TRUNK_ANCHOR_SCALE = 30.0
TRUNK_ANCHOR_POWER = 1.5
#: Beyond reach the continuation runs twice, the second time from the posture a continuation finds with this share
#: of the anchor's weights: the first alone can keep a basin whose hand bows (0.22 at (78,-30,50) on santos21).
TRUNK_ANCHOR_DETOUR = 0.01


class OutOfReach(UserError):
    """No posture puts the hand within eps of the target; ``gap_cm``: the closest distance found, cm."""

    def __init__(self, message: str, gap_cm: float) -> None:
        super().__init__(message)
        self.gap_cm = gap_cm


@dataclass(frozen=True)
class PostureResult:
    """A predicted posture.

    Attributes
    ----------
    q : ndarray, shape (n,)
        The posture (rad; cm for prismatic joints).
    distance : float
        Hand-to-target distance, cm.
    objective : float
        Weighted displacement from the reference posture, sum_i w_i (q_i - qR_i)^2, plus the static
        effort where the prediction weighs it (:class:`~motionpred.framework.run.static_effort.StaticEffort`).
    evaluations : int
        Objective evaluations over all attempts.
    seconds : float
        Wall time.
    """

    q: np.ndarray
    distance: float
    objective: float
    evaluations: int
    seconds: float


def predict_posture(
    model: KinematicModel,
    target: np.ndarray,
    eps: float = 1e-4,
    start: np.ndarray | None = None,
    weights: np.ndarray | None = None,
    max_evaluations: int = 1000,
    aim: float = 1.0,
    reference: np.ndarray | None = None,
    orientation: HandOrientation | None = None,
    screen_cm: float | None = None,
    effort: StaticEffort | None = None,
) -> PostureResult:
    """The posture of least weighted displacement from ``reference`` with the hand within ``eps`` of ``target``.

    Solves ``min sum_i w_i (q_i - qR_i)^2`` subject to ``||x(q) - target||^2 <= eps``
    and ``lower <= q <= upper``. First by Newton's method from ``start`` (default:
    the reference posture and, where a reference is given, the neutral posture too,
    keeping the better; :mod:`motionpred.framework.numerics.posture_newton`): the hand on the target,
    then on the point of the tolerance ball the multipliers point to, where the
    ball's optimum lies. Where that does not converge, by Newton's method from the zero
    posture and then the middle of the limits; where none converges, by nlopt's LD_SLSQP
    with exact gradients from ``start``, then from the zero posture and the middle
    of the limits.

    Parameters
    ----------
    model : KinematicModel
    target : ndarray, shape (3,)
        Target point, cm.
    eps : float
        Tolerance on the squared distance, cm^2.
    start : ndarray, shape (n,), optional
    weights : ndarray, shape (n,), optional
        Discomfort weights; the model's by default.
    max_evaluations : int
        Evaluation limit of each attempt.
    aim : float
        Solve for ``||x - target||^2 <= aim * eps`` (0 < aim <= 1), accepting a
        posture within ``eps`` where the tighter aim is missed; the motion
        pipeline aims tighter so the path constraints at the end instants keep slack.
    reference : ndarray, shape (n,), optional
        ``qR``, the posture displacement counts from: the model's neutral posture by
        default (the seed's posture prediction); the initial posture predicts the
        final posture that moves the (weighted) joints least.
    orientation : HandOrientation, optional
        Also a hand axis within a tolerance of a direction
        (:mod:`motionpred.framework.kinematics.hand_orientation`). Where the posture without it
        misses the tolerance, nlopt's LD_SLSQP solves with both constraints, from that posture
        and then from the starts above.
    screen_cm : float, optional
        First search the posture nearest to the target (L-BFGS, at most :data:`SCREEN_EVALUATIONS`
        evaluations, a few ms) from ``start``, and where the hand stays farther than this (cm) from
        the target, from the other two starts too: where it stays farther still, report the target
        out of reach at once (the gap found is an upper bound of the closest distance) instead of
        trying Newton's method, SLSQP and L-BFGS from every start. Default None: no screening. Used by
        the reach envelope, where targets out of reach are many.
    effort : StaticEffort, optional
        Also weigh the static effort of holding the posture: solve
        ``min sum_i w_i (q_i - qR_i)^2 + effort(q)`` with the hand within eps of the target by nlopt's
        from the posture of least displacement: by Newton's method with the effort's exact gradient and
        Hessian, else by nlopt's LD_SLSQP; keeping that posture where the solve ends outside eps or higher. Default None: displacement alone (the seed's).

    Returns
    -------
    PostureResult

    Raises
    ------
    OutOfReach
        A :class:`UserError` where no attempt reaches the target; the message and ``gap_cm`` give the
        closest distance reached.
    UserError
        Where no attempt meets ``orientation`` at the target (the message gives the smallest angle found).
    """
    began = time.perf_counter()
    target = np.asarray(target, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise UserError(f"target must be 3 finite numbers (cm); got {target.tolist()!r}")
    if not eps > 0:
        raise UserError(f"eps must be a positive number (cm^2); got {eps!r}")
    w = model.weights if weights is None else np.asarray(weights, dtype=float)
    origin = model.neutral if reference is None else np.asarray(reference, dtype=float)
    starts = [
        origin if start is None else np.asarray(start, dtype=float),
        np.zeros(model.dof),
        0.5 * (model.lower + model.upper),
    ]
    tight = aim * eps
    evaluations = 0
    if screen_cm is not None:
        nearest, evaluations = _closest_posture(model, target, starts[:1], SCREEN_EVALUATIONS)
        if _squared_distance(model, nearest, target) > screen_cm**2:
            nearest, used = _closest_posture(model, target, [nearest, *starts[1:]], SCREEN_EVALUATIONS)
            evaluations += used
            gap = float(np.sqrt(_squared_distance(model, nearest, target)))
            if gap > screen_cm:
                raise _out_of_reach(model, target, gap, eps)
    best, used = _newton(model, target, tight, np.clip(starts[0], model.lower, model.upper), w, origin)
    evaluations += used
    if reference is not None and start is None:
        other, used = _newton(model, target, tight, model.neutral, w, origin)
        evaluations += used
        if other is not None and (best is None or _weighted(other, origin, w) < _weighted(best, origin, w)):
            best = other
    for guess in starts[1:] if best is None else ():
        best, used = _newton(model, target, tight, np.clip(guess, model.lower, model.upper), w, origin)
        evaluations += used
        if best is not None:
            break
    if best is None:
        best, used = _slsqp_attempts(model, target, eps, tight, starts, w, max_evaluations, origin)
        evaluations += used
    if best is None:
        closest, used = _closest_posture(model, target, starts, max_evaluations)
        evaluations += used
        gap = float(np.sqrt(_squared_distance(model, closest, target)))
        if gap**2 > eps:
            raise _out_of_reach(model, target, gap, eps)
        best, used = least_displacement(model, target, tight, closest, w, max_evaluations, origin)
        evaluations += used
        if _squared_distance(model, best, target) > eps:
            best = closest
    if effort is not None:
        best, used = _with_effort(model, target, eps, tight, best, w, max_evaluations, origin, effort)
        evaluations += used
    if orientation is not None and not _oriented(model, best, orientation):
        best, used = _oriented_posture(
            model, target, tight, [best, *starts], w, max_evaluations, origin, orientation, effort
        )
        evaluations += used
    return PostureResult(
        q=best,
        distance=float(np.sqrt(_squared_distance(model, best, target))),
        objective=_weighted(best, origin, w) + (0.0 if effort is None else effort.value(best)),
        evaluations=evaluations,
        seconds=time.perf_counter() - began,
    )


def _out_of_reach(model: KinematicModel, target: np.ndarray, gap: float, eps: float) -> OutOfReach:
    return OutOfReach(
        f"target {target.round(3).tolist()} cm is out of reach of model {model.label}: the closest the hand "
        f"gets within the joint limits is {gap:.3g} cm (eps allows {np.sqrt(eps):.3g} cm)",
        gap,
    )


def _newton(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    start: np.ndarray,
    w: np.ndarray,
    reference: np.ndarray,
    effort: StaticEffort | None = None,
) -> tuple[np.ndarray | None, int]:
    """Newton's posture within ``eps`` of ``target`` (None where it does not converge) and the evaluations used;
    with ``effort``, of least displacement plus static effort.

    The optimum of the ball constraint puts the hand on the ball's surface where
    the target's multipliers point (moving the target by ``delta`` changes the
    optimum by ``-lambda . delta``): solved first for the point, then for that
    surface point, slightly inside.
    """
    tol = 1e-6 * np.sqrt(eps)
    point = newton_posture(model, target, start, w, tol, reference=reference, term=effort)
    evaluations = point.evaluations
    if not point.converged:
        return None, evaluations
    best = point.q
    size = float(np.linalg.norm(point.multipliers))
    if size > 0.0:
        surface = target + np.sqrt(BALL_AIM * eps) * point.multipliers / size
        refined = newton_posture(model, surface, point.q, w, tol, point.multipliers, reference=reference, term=effort)
        evaluations += refined.evaluations
        if refined.converged:
            best = refined.q
    return (best if _squared_distance(model, best, target) <= eps else None), evaluations


def _slsqp_attempts(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    tight: float,
    starts: list[np.ndarray],
    w: np.ndarray,
    limit: int,
    reference: np.ndarray,
) -> tuple[np.ndarray | None, int]:
    """SLSQP from each start in turn: the first posture within ``tight``, else the first within ``eps``, else None."""
    best, evaluations = None, 0
    for guess in starts:
        q, used = least_displacement(
            model, target, tight, np.clip(guess, model.lower, model.upper), w, limit, reference
        )
        evaluations += used
        reached = _squared_distance(model, q, target)
        if reached <= tight * (1 + 1e-6):
            return q, evaluations
        if reached <= eps and best is None:
            best = q
    return best, evaluations


def _with_effort(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    tight: float,
    start: np.ndarray,
    w: np.ndarray,
    limit: int,
    reference: np.ndarray,
    effort: StaticEffort,
) -> tuple[np.ndarray, int]:
    """The posture of least displacement plus static effort from ``start`` (the least-displacement posture):
    by Newton's method (:func:`_newton`, within ``tight``), else by LD_SLSQP; the result where the hand ends within
    ``eps`` and the sum is lower, else ``start``."""
    q, evaluations = _newton(model, target, tight, start, w, reference, effort)
    if q is None:
        q, used = least_displacement(model, target, tight, start, w, limit, reference, effort=effort)
        evaluations += used

    def total(posture: np.ndarray) -> float:
        return _weighted(posture, reference, w) + effort.value(posture)

    if _squared_distance(model, q, target) <= eps and total(q) < total(start):
        return q, evaluations
    return start, evaluations


def straightened_posture(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    start: np.ndarray,
    weights: np.ndarray,
    line: LineStraightness,
    reference: np.ndarray | None = None,
    effort: StaticEffort | None = None,
    orientation: HandOrientation | None = None,
) -> PostureResult:
    """The end posture that trades the weighted displacement (plus ``effort``) against the bow of the hand's line
    (:mod:`motionpred.framework.run.line_straightness`), from ``start``, the predicted posture
    (:func:`predict_posture`).

    Newton's method with the hand on the target (:func:`~motionpred.framework.numerics.posture_newton.newton_posture`)
    and ``line`` at each weight of :data:`LINE_CONTINUATION` in turn, from the last posture found (the last stage
    to ``1e-6 sqrt(eps)`` cm, those before to :data:`LINE_STAGE_TOLERANCE`), within the limits of
    :func:`_line_bounded` about ``start``: the trunk held, the forearm's rotation within 30 deg, every joint 6 % of
    its range from its limits. Beyond arm's reach (the target's distance from the shoulder centre at ``line``'s
    initial posture over the arm's length, r, above :data:`FREE_TRUNK_REACH_RATIO`) the trunk's limits are freed and
    its deviation from ``start`` weighed by :func:`trunk_anchor_weight` (r) instead, so that it moves more the
    farther the target; the continuation then runs a second time from the posture found with
    :data:`TRUNK_ANCHOR_DETOUR` of that weight, keeping the result of lower objective (the last stage's, with the
    anchor).

    Parameters
    ----------
    model : KinematicModel
    target : ndarray, shape (3,)
        cm.
    eps : float
        cm^2: the hand's squared distance to the target allowed.
    start : ndarray, shape (n,)
        The posture of least displacement (plus effort), rad (cm for prismatic joints).
    weights : ndarray, shape (n,)
        The displacement's weights.
    line : LineStraightness
        The term, with its weight and the initial posture.
    reference : ndarray, shape (n,), optional
        The posture displacement counts from; the model's neutral posture by default.
    effort : StaticEffort, optional
        The static effort the prediction weighs, weighed here the same.
    orientation : HandOrientation, optional
        The hand axis's requirement: a posture that misses it is not taken.

    Returns
    -------
    PostureResult
        The last converged stage's posture (a stage that does not converge is skipped), ``start`` itself where
        none converges or the result misses ``orientation``; ``objective`` the displacement plus effort plus
        ``line`` (the distance across the line alone) there.
    """
    began = time.perf_counter()
    origin = model.neutral if reference is None else np.asarray(reference, dtype=float)
    reach = np.linalg.norm(np.asarray(target, dtype=float) - shoulder_centre(model, line.q_init)) / arm_length(model)
    anchor = trunk_anchor_weight(float(reach))
    trunk = None
    if np.isfinite(anchor):
        trunk = _Anchored(start, np.where(np.array(model.parts) == "torso", anchor, 0.0))
    bounded = _line_bounded(model, start, free_trunk=trunk is not None)
    best, evaluations = _continued(bounded, target, eps, start, weights, origin, line, effort, trunk)
    if trunk is not None:
        loose = trunk.scaled(TRUNK_ANCHOR_DETOUR)
        detour, used = _continued(bounded, target, eps, start, weights, origin, line, effort, loose)
        other, more = _continued(bounded, target, eps, detour, weights, origin, line, effort, trunk)
        evaluations += used + more
        last = LineStraightness(line.model, line.q_init, line.target, line.weight, LINE_CONTINUATION[-1][1])
        full = _Summed((last, trunk) if effort is None else (last, effort, trunk))
        best = min((best, other), key=lambda q: _weighted(q, origin, weights) + full.value(q))
    if orientation is not None and not _oriented(model, best, orientation):
        best = start
    held = line.value(best) + (0.0 if effort is None else effort.value(best))
    return PostureResult(
        q=best,
        distance=float(np.sqrt(_squared_distance(model, best, target))),
        objective=_weighted(best, origin, weights) + held,
        evaluations=evaluations,
        seconds=time.perf_counter() - began,
    )


def _continued(
    bounded: KinematicModel,
    target: np.ndarray,
    eps: float,
    start: np.ndarray,
    weights: np.ndarray,
    origin: np.ndarray,
    line: LineStraightness,
    effort: StaticEffort | None,
    trunk: _Anchored | None,
) -> tuple[np.ndarray, int]:
    """The continuation of :data:`LINE_CONTINUATION` from ``start`` (n,) within ``bounded``'s limits: the last
    converged stage's posture (``start`` where none converges) and the evaluations. Each stage weighs ``line`` at
    its fraction of the weight (and its share of the lag), plus ``effort`` and the ``trunk`` anchor, whole at every
    stage (scaled with the line, the detour's continuation too settled where the hand bows: 0.227 at 1.08 arm
    lengths toward (78,-30,50) on santos21)."""
    best, evaluations = start, 0
    for stage, (fraction, progress) in enumerate(LINE_CONTINUATION, 1):
        weighed = LineStraightness(line.model, line.q_init, line.target, fraction * line.weight, progress)
        extra = (() if effort is None else (effort,)) + (() if trunk is None else (trunk,))
        term: PostureTerm = _Summed((weighed, *extra)) if extra else weighed
        tolerance = 1e-6 * np.sqrt(eps) if stage == len(LINE_CONTINUATION) else LINE_STAGE_TOLERANCE
        point = newton_posture(bounded, target, best, weights, tolerance, reference=origin, term=term)
        evaluations += point.evaluations
        if point.converged:
            best = point.q
    return best, evaluations


def trunk_anchor_weight(reach: float) -> float:
    """The weight (rad^-2, each trunk joint's) of the trunk's deviation from the least-displacement posture in the
    straight-line end posture at reach ratio ``reach`` (the target's distance from the shoulder centre over the arm's
    length): ``A / (r - r0)^p`` beyond ``r0`` = :data:`FREE_TRUNK_REACH_RATIO` (``A``, ``p``:
    :data:`TRUNK_ANCHOR_SCALE`, :data:`TRUNK_ANCHOR_POWER`), falling from infinity (the trunk held) as the target
    moves beyond reach; ``inf`` (the trunk held by its limits) within ``r0``."""
    if reach <= FREE_TRUNK_REACH_RATIO:
        return float("inf")
    return TRUNK_ANCHOR_SCALE / (reach - FREE_TRUNK_REACH_RATIO) ** TRUNK_ANCHOR_POWER


@dataclass(frozen=True)
class _Anchored:
    """``sum_i w_i (q_i - a_i)^2``: the weighted deviation of posture q (n,) from ``anchor`` (n,), weights
    ``weights`` (n,) (rad^-2), as a posture term (:class:`motionpred.framework.numerics.posture_newton.PostureTerm`)."""

    anchor: np.ndarray
    weights: np.ndarray

    def scaled(self, factor: float) -> _Anchored:
        """The same anchor with its weights times ``factor``."""
        return _Anchored(self.anchor, factor * self.weights)

    def value(self, q: np.ndarray) -> float:
        return _weighted(q, self.anchor, self.weights)

    def newton_terms(self, q: np.ndarray, exact: bool) -> tuple[float, np.ndarray, np.ndarray]:
        return self.value(q), 2.0 * self.weights * (q - self.anchor), np.diag(2.0 * self.weights)


def _line_bounded(model: KinematicModel, q: np.ndarray, free_trunk: bool = False) -> KinematicModel:
    """A copy of ``model`` whose limits keep a straight-line end posture human about posture ``q`` (n,): every
    joint :data:`LINE_LIMIT_MARGIN` of its range from the limits, or no nearer than ``q`` where it lies nearer,
    and those of :data:`LINE_HELD_PARTS` within their freedom of ``q`` (the trunk's not, with ``free_trunk``)."""
    span = model.upper - model.lower
    lower = np.minimum(model.lower + LINE_LIMIT_MARGIN * span, q)
    upper = np.maximum(model.upper - LINE_LIMIT_MARGIN * span, q)
    held = {part: freedom for part, freedom in LINE_HELD_PARTS.items() if not (free_trunk and part == "torso")}
    freedom = np.array([held.get(part, np.inf) for part in model.parts])
    bounded = copy.copy(model)
    bounded.lower = np.maximum(lower, q - freedom)
    bounded.upper = np.minimum(upper, q + freedom)
    return bounded


@dataclass(frozen=True)
class _Summed:
    """The sum of posture terms (:class:`motionpred.framework.numerics.posture_newton.PostureTerm`)."""

    terms: tuple[StaticEffort | LineStraightness | _Anchored, ...]

    def value(self, q: np.ndarray) -> float:
        return sum(term.value(q) for term in self.terms)

    def newton_terms(self, q: np.ndarray, exact: bool) -> tuple[float, np.ndarray, np.ndarray]:
        values, gradients, hessians = zip(*(term.newton_terms(q, exact) for term in self.terms))
        return float(sum(values)), np.sum(gradients, axis=0), np.sum(hessians, axis=0)


def _oriented(model: KinematicModel, q: np.ndarray, orientation: HandOrientation) -> bool:
    """Whether the hand axis at ``q`` is within the tolerance (to 1e-9 in cosine)."""
    return float(orientation_constraint(model, q, orientation)[0][0]) <= 1e-9


def _oriented_posture(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    starts: list[np.ndarray],
    w: np.ndarray,
    limit: int,
    reference: np.ndarray,
    orientation: HandOrientation,
    effort: StaticEffort | None = None,
) -> tuple[np.ndarray, int]:
    """SLSQP with the hand within ``eps`` of ``target`` and the hand axis within the tolerance, from each start
    in turn: the first posture that meets both (least displacement, plus ``effort`` where given).

    Raises
    ------
    UserError
        Where no start gives one; the message gives the smallest angle reached within eps.
    """
    evaluations, closest = 0, np.inf

    def aligned(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return orientation_constraint(model, q, orientation)

    for guess in starts:
        q, used = least_displacement(
            model,
            target,
            eps,
            np.clip(guess, model.lower, model.upper),
            w,
            limit,
            reference,
            [(aligned, 1e-10)],
            effort,
        )
        evaluations += used
        if _squared_distance(model, q, target) <= eps:
            if _oriented(model, q, orientation):
                return q, evaluations
            closest = min(closest, orientation_error_deg(model, q, orientation))
    raise UserError(
        f"path.orientation: no posture within the joint limits of model {model.label} puts the hand on target "
        f"{target.round(3).tolist()} cm with its {orientation.axis} axis within {orientation.tolerance_deg:g} deg of "
        f"{orientation.direction.round(3).tolist()} (the closest found: {closest:.3g} deg); widen tolerance_deg "
        f"or change direction"
    )


def _weighted(q: np.ndarray, reference: np.ndarray, w: np.ndarray) -> float:
    """The weighted displacement sum_i w_i (q_i - qR_i)^2."""
    return float(np.sum(w * (q - reference) ** 2))


def _squared_distance(model: KinematicModel, q: np.ndarray, target: np.ndarray) -> float:
    return float(np.sum((model.fk(q) - target) ** 2))


def least_displacement(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    start: np.ndarray,
    w: np.ndarray,
    limit: int,
    reference: np.ndarray,
    inequalities: Sequence[tuple[Inequality, float]] = (),
    effort: StaticEffort | None = None,
) -> tuple[np.ndarray, int]:
    """nlopt's LD_SLSQP on ``min sum_i w_i (q_i - reference_i)^2`` (plus ``effort(q)`` where given) with the
    hand within ``eps`` of ``target`` (and any further ``inequalities``, each ``c(q) -> (values, jacobian)``
    with its tolerance: ``c <= tolerance``)."""

    def objective(q: np.ndarray) -> tuple[float, np.ndarray]:
        diff = q - reference
        value, gradient = float(np.sum(w * diff * diff)), 2.0 * w * diff
        if effort is None:
            return value, gradient
        held, held_gradient = effort.value_gradient(q)
        return value + held, gradient + held_gradient

    def reach(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, jac = model.fk_jacobian(q)
        gap = x - target
        # Aim 1% inside eps: nlopt may end up to its tolerance (0.01 eps) outside the bound,
        # and the result must still pass the ||x - target||^2 <= eps check of predict_posture.
        return np.array([gap @ gap - 0.99 * eps]), (2.0 * gap @ jac)[None, :]

    outcome = nlopt_minimize(
        "LD_SLSQP",
        objective,
        start,
        model.lower,
        model.upper,
        [(reach, 0.01 * eps), *inequalities],
        ftol_rel=1e-12,
        xtol_rel=1e-10,
        max_evaluations=limit,
    )
    return outcome.z, outcome.evaluations


def _closest_posture(
    model: KinematicModel, target: np.ndarray, starts: list[np.ndarray], limit: int
) -> tuple[np.ndarray, int]:
    """The posture nearest to ``target`` within the limits: nlopt's LD_LBFGS from each start, the best kept."""

    def gap_squared(q: np.ndarray) -> tuple[float, np.ndarray]:
        x, jac = model.fk_jacobian(q)
        gap = x - target
        return float(gap @ gap), 2.0 * gap @ jac

    best, best_value, evaluations = starts[0], np.inf, 0
    for guess in starts:
        outcome = nlopt_minimize(
            "LD_LBFGS", gap_squared, guess, model.lower, model.upper, ftol_abs=1e-14, max_evaluations=limit
        )
        evaluations += outcome.evaluations
        value = _squared_distance(model, outcome.z, target)
        if value < best_value:
            best, best_value = outcome.z, value
    return best, evaluations
