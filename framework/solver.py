"""The solver interface, its statuses, its one outcome type and its one result type, whatever the solver."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Callable, ClassVar

import numpy as np
from motionpred.framework.problem import MotionProblem


class SolveStatus(StrEnum):
    """Where a solver stopped, one name per reason whatever the algorithm (the library's own words stay in the
    message: ``"nlopt LD_SLSQP: FTOL_REACHED"``, ``"IPOPT Solve_Succeeded after 30 iterations: ..."``)."""

    #: The method met its tolerance (nlopt's SUCCESS, FTOL_REACHED, XTOL_REACHED; scipy's success; IPOPT's
    #: Solve_Succeeded).
    CONVERGED = "CONVERGED"
    #: The method met its acceptable level (IPOPT's Solved_To_Acceptable_Level and the interior point's).
    ACCEPTABLE = "ACCEPTABLE"
    #: The iteration or evaluation limit.
    MAXITER_REACHED = "MAXITER_REACHED"
    #: No progress towards the path for a while (interior point, Gauss-Newton SQP).
    STALLED = "STALLED"
    #: Gauss-Newton SQP: the merit penalty reached its cap.
    PENALTY_LIMIT = "PENALTY_LIMIT"
    #: Gauss-Newton SQP: the QP subproblem failed.
    QP_FAILED = "QP_FAILED"
    #: Interior point: the Hessian could not be regularized.
    INERTIA_FAILED = "INERTIA_FAILED"
    #: Interior point: the line search failed near feasibility.
    LINE_SEARCH_FAILED = "LINE_SEARCH_FAILED"
    #: Interior point or IPOPT: the restoration phase found no acceptable point.
    RESTORATION_FAILED = "RESTORATION_FAILED"
    #: nlopt: round-off limited the progress.
    ROUNDOFF_LIMITED = "ROUNDOFF_LIMITED"
    #: Any other failure a library reports (its words in the message).
    FAILED = "FAILED"
    #: The least-squares fit of the hand to the path that the solve strategy reports where nothing converged.
    PATH_FIT = "PATH_FIT"

    @property
    def converged(self) -> bool:
        """Whether the method met its tolerance or its acceptable level."""
        return self in (SolveStatus.CONVERGED, SolveStatus.ACCEPTABLE)


class Formulation(StrEnum):
    """How a solver treats the path: as constraints (``||x_j - p_j||^2 <= eps``) or as a penalty on the objective."""

    CONSTRAINED = "constrained"
    PENALTY = "penalty"


@dataclass(frozen=True)
class Iteration:
    """One iteration of a solver, for the convergence trace (result.json's ``convergence``).

    Attributes
    ----------
    iteration : int
        Its number, from 0 (the start) or 1 (after the first step), as the method counts.
    objective : float
        The objective the method minimizes at the iterate (the penalty formulation's includes the penalty).
    infeasibility : float
        The method's own measure of constraint violation (e.g. IPOPT's ``inf_pr``, the interior point's theta,
        the largest ``||x_j - p_j||^2 - eps`` in cm^2 otherwise).
    step : float
        Max norm of the step to this iterate (0 at the start).
    """

    iteration: int
    objective: float
    infeasibility: float
    step: float


#: Called by a solver with each :class:`Iteration`.
IterationCallback = Callable[[Iteration], None]


@dataclass(frozen=True)
class SolverOutcome:
    """Where an iterative method stopped, before :func:`make_result` turns it into a :class:`SolveResult`.

    Attributes
    ----------
    z : ndarray, shape (N,)
    status : SolveStatus
    message : str
    iterations, evaluations : int
        Iterations (the evaluation count where the method counts none) and objective evaluations.
    """

    z: np.ndarray
    status: SolveStatus
    message: str
    iterations: int
    evaluations: int

    @property
    def converged(self) -> bool:
        """True when the method met its own tolerance (:attr:`SolveStatus.converged`)."""
        return self.status.converged


@dataclass(frozen=True)
class SolveResult:
    """What any solver returns; immutable (a later stage makes a new one with :func:`dataclasses.replace`).

    Attributes
    ----------
    z : ndarray, shape (N,)
        The design vector reached.
    q : ndarray, shape (T, n)
        Joint trajectory at the instants.
    status : SolveStatus
    success : bool
        True when the solver met its tolerance and the constraints it handles hold within tolerance.
    message : str
    iterations : int
        Major iterations (the evaluation count where the solver reports none).
    evaluations : int
        Objective evaluations.
    objective : float
        Objective value at z (the problem's objectives, penalty excluded).
    max_violation : float
        Largest constraint violation at z (cm^2 for the path distances).
    solve_seconds : float
        Wall time of the solve (of every attempt, after :class:`~motionpred.framework.solve_strategy.SolveStrategy`),
        without the loading and compiling of compiled kernels.
    posture_seconds, kernel_seconds, total_seconds : float
        Posture prediction, the loading and compiling of numba kernels
        (:mod:`motionpred.framework.numerics.kernel_timing`) and the whole run (s; set by the run that made the
        result, 0 for a bare solve).
    starts : tuple of dict
        With restarts: every start's ``objective``, ``success``, ``iterations`` and ``solve_seconds``; empty for
        one start.
    trace : tuple of Iteration
        The convergence trace of the attempt kept (empty where the solver reports no iterations).
    """

    z: np.ndarray
    q: np.ndarray
    status: SolveStatus
    success: bool
    message: str
    iterations: int
    evaluations: int
    objective: float
    max_violation: float
    solve_seconds: float
    posture_seconds: float = 0.0
    kernel_seconds: float = 0.0
    total_seconds: float = 0.0
    starts: tuple[dict, ...] = ()
    trace: tuple[Iteration, ...] = field(default=(), repr=False)


class Solver(ABC):
    """Solves a :class:`MotionProblem` from ``problem.maps.z0`` (or a given start), once.

    Restarts, retries, a fallback solver, objective scales and the path fit are not a solver's business:
    :class:`motionpred.framework.solve_strategy.SolveStrategy` wraps any solver with them.

    Attributes
    ----------
    formulation : Formulation
        Whether the solver imposes the path constraints or folds the path into the objective.
    objective_scaling : bool
        Whether :meth:`solve` takes ``objective_scale`` (the strategy's ``objective_scales``).
    every_instant : bool
        Whether the solver holds the hand to the path at every instant (its lifted or norm form), not only at
        the instants ``problem.context.constrained`` names; such a solver cannot solve a free path.
    term_constraints : bool
        Whether the solver imposes the rows of the terms given as constraints
        (:meth:`MotionProblem.term_constraints`, e.g. ``objective.clearance.as_constraint=true``).
    """

    plugin_name: str
    formulation: ClassVar[Formulation] = Formulation.CONSTRAINED
    objective_scaling: ClassVar[bool] = False
    every_instant: ClassVar[bool] = False
    term_constraints: ClassVar[bool] = False

    @abstractmethod
    def solve(
        self, problem: MotionProblem, z0: np.ndarray | None = None, callback: IterationCallback | None = None
    ) -> SolveResult:
        """Solve ``problem`` from ``z0`` (default ``problem.maps.z0``), calling ``callback`` with each iteration
        where the method reports them."""


def start_of(problem: MotionProblem, z0: np.ndarray | None) -> np.ndarray:
    """``z0`` (default ``problem.maps.z0``), shape (N,), clipped to the design bounds."""
    start = problem.maps.z0 if z0 is None else z0
    return np.clip(start, problem.maps.lower, problem.maps.upper)


def iterate_reporter(
    problem: MotionProblem,
    start: np.ndarray,
    callback: IterationCallback,
    objective: Callable[[np.ndarray], float] | None = None,
) -> Callable[[np.ndarray], None]:
    """A per-iterate callback ``x (N,) -> None`` (scipy's ``callback``) that passes each iterate's
    :class:`Iteration` to ``callback``: ``objective(x)`` (default the problem's objectives), the problem's largest
    constraint violation (``max_violation``) and the max norm of the step from the previous iterate (from
    ``start`` (N,) for the first)."""
    value_of = objective or (lambda x: problem.objective(x)[0])
    last, count = [np.array(start, copy=True)], [0]

    def report(x: np.ndarray) -> None:
        count[0] += 1
        step = float(np.max(np.abs(x - last[0])))
        last[0] = np.array(x, copy=True)
        callback(Iteration(count[0], float(value_of(x)), problem.max_violation(x), step))

    return report


def ranking(result: SolveResult) -> tuple[bool, float, float]:
    """Sort key of results of one problem, best first: successful ones by objective, then the others by violation.

    Of two unsuccessful results the one nearer to meeting the constraints is
    preferred, whatever its objective: a motion off the path is no answer.
    """
    return (not result.success, 0.0 if result.success else result.max_violation, result.objective)


#: Relative slack on eps within which a path constraint counts as met.
FEASIBILITY_SLACK = 1e-2


def make_result(problem: MotionProblem, outcome: SolverOutcome, solve_seconds: float) -> SolveResult:
    """The :class:`SolveResult` of ``outcome``; success needs convergence and every constraint met.

    The path constraints count as met when ``||x_j - p_j||^2 <= eps (1 + FEASIBILITY_SLACK)``.
    """
    z = outcome.z
    violation = problem.max_violation(z)
    feasible = violation <= FEASIBILITY_SLACK * problem.eps
    message = outcome.message
    if outcome.converged and not feasible:
        path_excess = max(0.0, float(np.max(problem.distance_constraints(z)[0])))
        term_excess = float(np.max(problem.term_constraints(z)[0], initial=0.0))
        if path_excess >= violation:
            unit = "cm^2 (||hand - path||^2 above eps)"
        elif term_excess >= violation:
            unit = f"in the unit of a constraint term ({', '.join(t.plugin_name for t in problem.constraint_terms)})"
        else:
            unit = "rad or cm (a joint limit; cm for a prismatic joint)"
        message = f"{message}; but a constraint is violated by {violation:.3g} {unit}"
    return SolveResult(
        z=np.array(z, copy=True),
        q=problem.maps.sample(z, 0),
        status=SolveStatus(outcome.status),
        success=bool(outcome.converged and feasible),
        message=message,
        iterations=int(outcome.iterations),
        evaluations=int(outcome.evaluations),
        objective=problem.objective(z)[0],
        max_violation=violation,
        solve_seconds=float(solve_seconds),
    )
