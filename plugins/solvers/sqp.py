"""Constrained SQP: the seed's SNOPT role, by nlopt's LD_SLSQP or scipy's SLSQP."""

from __future__ import annotations

import time

import nlopt
import numpy as np
from scipy.optimize import minimize

from framework.checks import one_of, positive, positive_integer
from framework.problem import MotionProblem
from framework.registry import register
from framework.solver import SolveResult, Solver, make_result, ranking
from plugins.solvers.gauss_newton import gauss_newton_sqp

LIBRARIES = ("gauss_newton", "nlopt", "scipy")
#: What may solve again where the Gauss-Newton SQP does not converge.
FALLBACKS = ("scipy", "nlopt", "none")
_NLOPT_CONVERGED = {nlopt.SUCCESS, nlopt.STOPVAL_REACHED, nlopt.FTOL_REACHED, nlopt.XTOL_REACHED}
_NLOPT_NAMES = {
    nlopt.SUCCESS: "SUCCESS", nlopt.STOPVAL_REACHED: "STOPVAL_REACHED", nlopt.FTOL_REACHED: "FTOL_REACHED",
    nlopt.XTOL_REACHED: "XTOL_REACHED", nlopt.MAXEVAL_REACHED: "MAXEVAL_REACHED",
    nlopt.MAXTIME_REACHED: "MAXTIME_REACHED", nlopt.ROUNDOFF_LIMITED: "ROUNDOFF_LIMITED", nlopt.FAILURE: "FAILURE",
}


@register("solver", "sqp")
class SQPSolver(Solver):
    """Minimize the objectives subject to the path constraints and the joint limits by SQP.

    Parameters
    ----------
    library : str
        ``"gauss_newton"`` (default; :mod:`plugins.solvers.gauss_newton`), ``"nlopt"``
        (LD_SLSQP) or ``"scipy"`` (SLSQP).
    ftol_rel : float
        Relative tolerance on the objective.
    xtol_rel : float
        Relative tolerance on the design variables (nlopt and gauss_newton).
    max_iter : int
        Iteration limit (nlopt: evaluation limit).
    fallback : str
        Where the Gauss-Newton SQP does not converge, the library (``"scipy"``, default,
        or ``"nlopt"``) that solves again from the same start; the better result is
        kept (:func:`framework.solver.ranking`). ``"none"``: no second try.
    """

    def __init__(self, library: str = "gauss_newton", ftol_rel: float = 1e-6, xtol_rel: float = 1e-8,
                 max_iter: int = 1000, fallback: str = "scipy") -> None:
        self.library = one_of("solver.library", library, LIBRARIES)
        self.ftol_rel = positive("solver.ftol_rel", ftol_rel)
        self.xtol_rel = positive("solver.xtol_rel", xtol_rel)
        self.max_iter = positive_integer("solver.max_iter", max_iter)
        self.fallback = one_of("solver.fallback", fallback, FALLBACKS)

    def solve(self, problem: MotionProblem, z0: np.ndarray | None = None) -> SolveResult:
        start = problem.maps.z0 if z0 is None else z0
        start = np.clip(start, problem.maps.lower, problem.maps.upper)
        result = self._solve_with(self.library, problem, start)
        if self.library != "gauss_newton" or result.success or self.fallback == "none":
            return result
        second = self._solve_with(self.fallback, problem, start)
        best = second if ranking(second) < ranking(result) else result
        best.message = f"{result.message}; then {second.message}" if best is second else \
            f"{result.message} (the {self.fallback} fallback did no better: {second.message})"
        best.iterations = result.iterations + second.iterations
        best.evaluations = result.evaluations + second.evaluations
        best.solve_seconds = result.solve_seconds + second.solve_seconds
        return best

    def _solve_with(self, library: str, problem: MotionProblem, start: np.ndarray) -> SolveResult:
        began = time.perf_counter()
        if library == "gauss_newton":
            outcome = gauss_newton_sqp(problem, start, self.ftol_rel, self.xtol_rel, self.max_iter)
            z, status, converged, message = outcome.z, outcome.status, outcome.converged, outcome.message
            iterations, evaluations = outcome.iterations, outcome.evaluations
        elif library == "nlopt":
            z, status, converged, message, iterations, evaluations = self._nlopt(problem, start)
        else:
            z, status, converged, message, iterations, evaluations = self._scipy(problem, start)
        return make_result(problem, z, status, converged, message, iterations, evaluations,
                           time.perf_counter() - began)

    def _nlopt(self, problem: MotionProblem, start: np.ndarray) -> tuple:
        count = [0]
        last = [start]

        def objective(z: np.ndarray, grad: np.ndarray) -> float:
            count[0] += 1
            last[0] = z.copy()
            value, gradient = problem.objective(z)
            if grad.size:
                grad[:] = gradient
            return value

        def path(result: np.ndarray, z: np.ndarray, grad: np.ndarray) -> None:
            values, jac = problem.distance_constraints(z)
            result[:] = values
            if grad.size:
                grad[:] = jac

        opt = nlopt.opt(nlopt.LD_SLSQP, problem.n_design)
        opt.set_lower_bounds(problem.maps.lower)
        opt.set_upper_bounds(problem.maps.upper)
        opt.set_min_objective(objective)
        opt.add_inequality_mconstraint(path, np.full(problem.n_time, 1e-3 * problem.eps))
        a, b = problem.limit_constraints()
        if a.shape[0]:
            def limits(result: np.ndarray, z: np.ndarray, grad: np.ndarray) -> None:
                result[:] = a @ z - b
                if grad.size:
                    grad[:] = a

            opt.add_inequality_mconstraint(limits, np.full(a.shape[0], 1e-9))
        opt.set_ftol_rel(self.ftol_rel)
        opt.set_xtol_rel(self.xtol_rel)
        opt.set_maxeval(self.max_iter)
        try:
            z = opt.optimize(start)
            code = opt.last_optimize_result()
            message = f"nlopt LD_SLSQP stopped: {_NLOPT_NAMES.get(code, str(code))}"
        except nlopt.RoundoffLimited:
            code = nlopt.ROUNDOFF_LIMITED
            z = last[0]
            message = "nlopt LD_SLSQP stopped: round-off limited the progress"
        except (nlopt.runtime_error, RuntimeError) as error:
            code = nlopt.FAILURE
            z = last[0]
            message = f"nlopt LD_SLSQP failed: {error or 'generic failure (its QP subproblem broke down)'}"
        return z, _NLOPT_NAMES.get(code, str(code)), code in _NLOPT_CONVERGED, message, count[0], count[0]

    def _scipy(self, problem: MotionProblem, start: np.ndarray) -> tuple:
        constraints = [{
            "type": "ineq",
            "fun": lambda z: -problem.distance_constraints(z)[0],
            "jac": lambda z: -problem.distance_constraints(z)[1],
        }]
        a, b = problem.limit_constraints()
        if a.shape[0]:
            constraints.append({"type": "ineq", "fun": lambda z: b - a @ z, "jac": lambda z: -a})
        bounds = list(zip(np.where(np.isfinite(problem.maps.lower), problem.maps.lower, None),
                          np.where(np.isfinite(problem.maps.upper), problem.maps.upper, None)))
        result = minimize(problem.objective, start, jac=True, method="SLSQP", bounds=bounds,
                          constraints=constraints, options={"maxiter": self.max_iter, "ftol": self.ftol_rel})
        return (result.x, f"SLSQP_{result.status}", bool(result.success), f"scipy SLSQP: {result.message}",
                int(result.nit), int(result.nfev))
