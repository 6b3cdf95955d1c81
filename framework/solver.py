"""The solver interface and its one result type, whatever the solver."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from motionpred.framework.problem import MotionProblem


@dataclass
class SolveResult:
    """What any solver returns.

    Attributes
    ----------
    z : ndarray, shape (N,)
        The design vector reached.
    q : ndarray, shape (T, n)
        Joint trajectory at the instants.
    status : str
        The solver's own status name (e.g. ``"XTOL_REACHED"``).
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
        Wall time of the solve (the pipeline takes the loading of compiled kernels out of it).
    posture_seconds, kernel_seconds, total_seconds : float
        Filled by the pipeline: posture prediction, the loading and compiling of numba kernels
        (:mod:`motionpred.framework.numerics.kernel_timing`) and the whole run.
    starts : list of dict
        With restarts (:mod:`motionpred.framework.numerics.restarts`): every start's ``objective``,
        ``success``, ``iterations`` and ``solve_seconds``; empty for one start.
    """

    z: np.ndarray
    q: np.ndarray
    status: str
    success: bool
    message: str
    iterations: int
    evaluations: int
    objective: float
    max_violation: float
    solve_seconds: float
    posture_seconds: float = field(default=0.0)
    kernel_seconds: float = field(default=0.0)
    total_seconds: float = field(default=0.0)
    starts: list[dict] = field(default_factory=list)


@dataclass(frozen=True)
class SolverOutcome:
    """Where an iterative method stopped, before :func:`make_result` turns it into a :class:`SolveResult`.

    Attributes
    ----------
    z : ndarray, shape (N,)
    status : str
    converged : bool
        True when the method met its own tolerance.
    message : str
    iterations, evaluations : int
    """

    z: np.ndarray
    status: str
    converged: bool
    message: str
    iterations: int
    evaluations: int


class Solver(ABC):
    """Solves a :class:`MotionProblem` from ``problem.maps.z0``."""

    plugin_name: str

    @abstractmethod
    def solve(self, problem: MotionProblem, z0: np.ndarray | None = None) -> SolveResult:
        """Solve ``problem`` from ``z0`` (default ``problem.maps.z0``)."""


def ranking(result: SolveResult) -> tuple[bool, float, float]:
    """Sort key of results of one problem, best first: successful ones by objective, then the others by violation.

    Of two unsuccessful results the one nearer to meeting the constraints is
    preferred, whatever its objective: a motion off the path is no answer.
    """
    return (not result.success, 0.0 if result.success else result.max_violation, result.objective)


#: Relative slack on eps within which a path constraint counts as met.
FEASIBILITY_SLACK = 1e-2


def make_result(
    problem: MotionProblem,
    z: np.ndarray,
    status: str,
    converged: bool,
    message: str,
    iterations: int,
    evaluations: int,
    solve_seconds: float,
) -> SolveResult:
    """A :class:`SolveResult` for z; success needs convergence and every constraint met.

    The path constraints count as met when ``||x_j - p_j||^2 <= eps (1 + FEASIBILITY_SLACK)``.
    """
    violation = problem.max_violation(z)
    feasible = violation <= FEASIBILITY_SLACK * problem.eps
    if converged and not feasible:
        path_excess = max(0.0, float(np.max(problem.distance_constraints(z)[0])))
        unit = (
            "cm^2 (||hand - path||^2 above eps)"
            if path_excess >= violation
            else "rad or cm (a joint limit; cm for a prismatic joint)"
        )
        message = f"{message}; but a constraint is violated by {violation:.3g} {unit}"
    return SolveResult(
        z=np.array(z, copy=True),
        q=problem.maps.sample(z, 0),
        status=status,
        success=bool(converged and feasible),
        message=message,
        iterations=int(iterations),
        evaluations=int(evaluations),
        objective=problem.objective(z)[0],
        max_violation=violation,
        solve_seconds=solve_seconds,
    )
