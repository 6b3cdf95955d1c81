"""Constrained optimization (the seed's SNOPT role): the lifted interior point (default) or the Gauss-Newton SQP,
with seeded retries, an SLSQP fallback and a least-squares path fit where nothing converges, or IPOPT on the lifted
problem, nlopt's LD_SLSQP or scipy's SLSQP alone."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from motionpred.framework.checks import non_negative_integer, one_of, positive, positive_integer
from motionpred.framework.errors import UserError
from motionpred.framework.measures import SquaredPathDistance
from motionpred.framework.numerics.optimizers import LibraryOutcome, nlopt_minimize, scipy_minimize
from motionpred.framework.numerics.restarts import perturbed_starts
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import register
from motionpred.framework.solver import Solver, SolveResult, SolverOutcome, make_result, ranking

LIBRARIES = ("interior_point", "gauss_newton", "ipopt", "nlopt", "scipy")
#: The libraries that solve the lifted problem (:mod:`motionpred.framework.numerics.lifted_problem`), once per
#: objective scale.
LIFTED_LIBRARIES = ("interior_point", "ipopt")
#: The libraries with retries, fallback and path fit where they do not converge.
FAST_LIBRARIES = ("interior_point", "gauss_newton")
#: What may solve again where the fast library does not converge.
FALLBACKS = ("scipy", "nlopt", "ipopt", "none")
#: The libraries that hold the hand to the path at every instant (their lifted or norm forms), not only where
#: ``context.constrained`` says: a free path needs another.
EVERY_INSTANT_LIBRARIES = ("interior_point", "gauss_newton", "ipopt")
#: Seed of the retries' perturbations: not the seed of ``restarts`` (0) or of the benchmarks (1), so that a
#: retry never repeats the start of another restart.
RETRY_SEED = 2004


@register("solver", "sqp")
class SQPSolver(Solver):
    """Minimize the objectives subject to the path constraints and the joint limits by SQP.

    Parameters
    ----------
    library : str
        ``"interior_point"`` (default; the primal-dual interior point on the lifted
        problem, :mod:`motionpred.framework.numerics.interior_point`, with compiled
        kinematics), ``"gauss_newton"`` (:mod:`motionpred.plugins.solvers.gauss_newton`),
        ``"ipopt"`` (IPOPT itself on the same lifted problem,
        :mod:`motionpred.framework.numerics.ipopt_lifted`; needs the optional
        cyipopt, ``pip install 'motionpred[ipopt]'``, checked here), ``"nlopt"``
        (LD_SLSQP) or ``"scipy"`` (SLSQP). ipopt, nlopt and scipy solve once (per
        objective scale for ipopt): no retries, fallback or path fit, so that
        ipopt's result is IPOPT's own, the reference the interior point is
        measured against.
    ftol_rel : float
        Relative tolerance on the objective (all but interior_point and ipopt).
    xtol_rel : float
        Relative tolerance on the design variables (nlopt and gauss_newton).
    max_iter : int
        Iteration limit (nlopt: evaluation limit; interior_point and ipopt: per objective scale).
    tol : float
        interior_point and ipopt: tolerance on the scaled optimality error (IPOPT's ``tol``; default 1e-8).
    objective_scales : list of float
        interior_point and ipopt: solve with the objective multiplied by each of these (the
        barrier's path, and so the local minimum reached, depends on the scale;
        docs/performance.md) and keep the best (:func:`motionpred.framework.solver.ranking`).
        Default ``[1.0]``.
    retries : int
        Where the fast library (interior_point, gauss_newton) does not converge, it solves again from up to this
        many copies of the start perturbed by ``retry_scale`` (default 2; the first
        that converges is kept). Its motion problems have close local minima, and a
        run that crawls along the path's tube to its iteration limit from one start
        usually converges from a start a hair away (docs/performance.md, Local minima).
    retry_scale : float
        Standard deviation of those perturbations (rad for joint-angle coefficients;
        default 1e-4). The perturbations are seeded: a run repeats exactly.
    fallback : str
        Where the fast library and its retries do not converge, the library
        (``"scipy"``, default, ``"nlopt"`` or ``"ipopt"``, with every objective scale) that solves again
        from the start; the best of all attempts is kept (:func:`motionpred.framework.solver.ranking`). ``"none"``:
        no such try.
    path_fit : bool
        Where no attempt succeeds, also fit the hand to the path by least squares
        within the bounds and joint limits, the objectives left out
        (:func:`path_fit`), from the attempt nearest to feasible. Where the fit
        meets the path, the fast library solves again from it (a start on the
        path); otherwise the fit is kept when it is nearer to feasible than every
        attempt, reported not converged: a path the trajectory cannot follow (the
        polynomial of ``+experiment=seed_poly6``) ends as close to it as the
        parameterization allows. Default true.
    """

    def __init__(
        self,
        library: str = "interior_point",
        ftol_rel: float = 1e-6,
        xtol_rel: float = 1e-8,
        max_iter: int = 1000,
        retries: int = 2,
        retry_scale: float = 1e-4,
        fallback: str = "scipy",
        path_fit: bool = True,
        tol: float = 1e-8,
        objective_scales: Sequence[float] = (1.0,),
    ) -> None:
        self.library = one_of("solver.library", library, LIBRARIES)
        self.fallback = one_of("solver.fallback", fallback, FALLBACKS)
        for field, choice in (("solver.library", self.library), ("solver.fallback", self.fallback)):
            if choice == "ipopt":
                from motionpred.framework.numerics.ipopt_lifted import require_cyipopt

                require_cyipopt(field)
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.xtol_rel = positive("solver.xtol_rel", xtol_rel)
        self.max_iter = positive_integer("solver.max_iter", max_iter)
        self.tol = positive("solver.tol", tol)
        self.objective_scales = _scales(objective_scales)
        self.retries = non_negative_integer("solver.retries", retries)
        self.retry_scale = positive("solver.retry_scale", retry_scale)
        self.path_fit = path_fit

    def solve(self, problem: MotionProblem, z0: np.ndarray | None = None) -> SolveResult:
        if problem.context.constrained is not None and self.library in EVERY_INSTANT_LIBRARIES:
            raise UserError(
                f"solver.library {self.library!r} holds the hand to the path at every instant; a free path "
                f"(path=free) needs solver.library=scipy or nlopt"
            )
        start = problem.maps.z0 if z0 is None else z0
        start = np.clip(start, problem.maps.lower, problem.maps.upper)
        attempts = [self._solve_with(self.library, problem, start)]
        if self.library not in FAST_LIBRARIES:
            return attempts[0]
        retry_starts = perturbed_starts(start, self.retries, self.retry_scale, RETRY_SEED)
        for retry, perturbed in enumerate(retry_starts, start=1):
            if attempts[-1].success:
                break
            attempts.append(
                self._solve_with(
                    self.library, problem, perturbed, f"retry {retry} (start perturbed by {self.retry_scale:g} rad): "
                )
            )
        if not attempts[-1].success and self.fallback != "none":
            attempts.append(self._solve_with(self.fallback, problem, start))
        if self.path_fit and not attempts[-1].success:
            attempts.append(path_fit(problem, min(attempts, key=ranking).z))
            if problem.max_distance(attempts[-1].z) ** 2 <= problem.eps:  # a start on the path: solve from there
                attempts.append(self._solve_with(self.library, problem, attempts[-1].z, "from the path fit: "))
        return _best_of(attempts)

    def _solve_with(self, library: str, problem: MotionProblem, start: np.ndarray, label: str = "") -> SolveResult:
        """One attempt by ``library`` from ``start``; ``label`` goes before its message."""
        if library in LIFTED_LIBRARIES:
            return self._lifted(library, problem, start, label)
        began = time.perf_counter()
        if library == "gauss_newton":
            from motionpred.plugins.solvers.gauss_newton import gauss_newton_sqp

            outcome = gauss_newton_sqp(problem, start, self.ftol_rel, self.xtol_rel, self.max_iter)
            z, status, converged, message = outcome.z, outcome.status, outcome.converged, outcome.message
            iterations, evaluations = outcome.iterations, outcome.evaluations
        else:
            library_outcome = self._library(library, problem, start)
            z, status, converged = library_outcome.x, library_outcome.status, library_outcome.converged
            message, iterations = library_outcome.message, library_outcome.iterations
            evaluations = library_outcome.evaluations
        return make_result(
            problem, z, status, converged, label + message, iterations, evaluations, time.perf_counter() - began
        )

    def _lifted(self, library: str, problem: MotionProblem, start: np.ndarray, label: str) -> SolveResult:
        """The lifted interior point or IPOPT from ``start`` with each objective scale; the best, with the counts
        and time of all."""
        from motionpred.framework.numerics.lifted_problem import LiftedProblem

        if library == "ipopt":
            from motionpred.framework.numerics.ipopt_lifted import ipopt_lifted

            def method(lifted: LiftedProblem) -> SolverOutcome:
                return ipopt_lifted(lifted, start, self.tol, self.max_iter)
        else:
            from motionpred.framework.numerics.interior_point import InteriorPointOptions, interior_point

            options = InteriorPointOptions(tol=self.tol, max_iter=self.max_iter)

            def method(lifted: LiftedProblem) -> SolverOutcome:
                return interior_point(lifted, start, options)

        results = []
        for scale in self.objective_scales:
            began = time.perf_counter()
            outcome = method(LiftedProblem(problem, scale))
            prefix = f"{label}objective scale {scale:g}: " if len(self.objective_scales) > 1 else label
            results.append(
                make_result(
                    problem,
                    outcome.z,
                    outcome.status,
                    outcome.converged,
                    prefix + outcome.message,
                    outcome.iterations,
                    outcome.evaluations,
                    time.perf_counter() - began,
                )
            )
        return _best_of(results)

    def _library(self, library: str, problem: MotionProblem, start: np.ndarray) -> LibraryOutcome:
        """nlopt's LD_SLSQP or scipy's SLSQP on the problem: the path constraints and the sampled limits as
        inequalities (nlopt tolerates 1e-3 eps on the path and 1e-9 on the limits)."""
        inequalities = [problem.distance_constraints]
        a, b = problem.limit_constraints()
        if a.shape[0]:
            inequalities.append(lambda z: (a @ z - b, a))
        lower, upper = problem.maps.lower, problem.maps.upper
        if library == "nlopt":
            tolerances = (1e-3 * problem.eps, 1e-9)
            return nlopt_minimize(
                "LD_SLSQP",
                problem.objective,
                start,
                lower,
                upper,
                list(zip(inequalities, tolerances)),
                ftol_rel=self.ftol_rel,
                xtol_rel=self.xtol_rel,
                max_evaluations=self.max_iter,
            )
        return scipy_minimize(
            "SLSQP", problem.objective, start, lower, upper, inequalities, max_iter=self.max_iter, ftol=self.ftol_rel
        )


def _scales(value: Any) -> tuple[float, ...]:
    """``solver.objective_scales``: a non-empty list of positive numbers."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or not value:
        raise UserError(f"solver.objective_scales must be a non-empty list of numbers > 0; got {value!r}")
    return tuple(positive("solver.objective_scales", item) for item in value)


def _best_of(attempts: list[SolveResult]) -> SolveResult:
    """The best attempt (:func:`motionpred.framework.solver.ranking`), its message naming every attempt in turn and its
    counts and solve time those of all attempts together."""
    kept = min(range(len(attempts)), key=lambda index: ranking(attempts[index]))
    best = attempts[kept]
    if len(attempts) > 1:
        message = "; then ".join(attempt.message for attempt in attempts)
        if kept != len(attempts) - 1:
            message += f"; kept attempt {kept + 1} of {len(attempts)}, the best"
        best.message = message
        best.iterations = sum(attempt.iterations for attempt in attempts)
        best.evaluations = sum(attempt.evaluations for attempt in attempts)
        best.solve_seconds = sum(attempt.solve_seconds for attempt in attempts)
    return best


def path_fit(problem: MotionProblem, start: np.ndarray, max_iter: int = 100) -> SolveResult:
    """The least-squares fit of the hand to the path, ``min sum_j ||x_j - p_j||^2``, within the bounds and the
    sampled joint limits, by Levenberg-Marquardt from ``start`` (N,); the objectives are left out.

    The result is never a success (status ``PATH_FIT``): it is what to report where the
    path constraints cannot be met, the trajectory nearest to the path.
    """
    from motionpred.plugins.solvers.levenberg_marquardt import levenberg_marquardt

    began = time.perf_counter()
    outcome = levenberg_marquardt(
        problem, [SquaredPathDistance()], start, max_iter=max_iter, rows=problem.limit_constraints()
    )
    message = (
        f"least-squares fit of the hand to the path within the joint limits: hand up to "
        f"{10.0 * problem.max_distance(outcome.z):.3g} mm off the path"
    )
    return make_result(
        problem,
        outcome.z,
        "PATH_FIT",
        False,
        message,
        outcome.iterations,
        outcome.evaluations,
        time.perf_counter() - began,
    )
