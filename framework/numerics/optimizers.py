"""One adapter for the library optimizers the solvers and the posture prediction call: nlopt and scipy.

Every call takes the same pieces, a function ``fun(x) -> (value, gradient (N,))``,
bounds and inequality constraints ``c(x) -> (values (m,), jacobian (m, N))``
meant as ``c(x) <= 0``, and returns a :class:`~motionpred.framework.solver.SolverOutcome` with one
:class:`~motionpred.framework.solver.SolveStatus` for every library (its own result code stays in
the message): converged where the library reports that its tolerance was met.
nlopt's ROUNDOFF_LIMITED and its failures are not convergence: the outcome then
holds the last point the library evaluated (nlopt raises instead of returning
it), and callers judge that point by its distance to feasibility.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
from motionpred.framework.solver import SolverOutcome, SolveStatus

Function = Callable[[np.ndarray], tuple[float, np.ndarray]]
Inequality = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]

#: nlopt's result codes that mean its tolerance was met.
NLOPT_CONVERGED = ("SUCCESS", "STOPVAL_REACHED", "FTOL_REACHED", "XTOL_REACHED")


#: nlopt's result codes by name, as statuses.
NLOPT_STATUSES = {
    **{name: SolveStatus.CONVERGED for name in NLOPT_CONVERGED},
    "MAXEVAL_REACHED": SolveStatus.MAXITER_REACHED,
    "MAXTIME_REACHED": SolveStatus.MAXITER_REACHED,
    "ROUNDOFF_LIMITED": SolveStatus.ROUNDOFF_LIMITED,
}
#: scipy's status codes that mean its iteration or evaluation limit, by method.
SCIPY_LIMIT_CODES = {"SLSQP": (9,), "L-BFGS-B": (1,)}


def nlopt_minimize(
    algorithm: str,
    fun: Function,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    inequalities: Sequence[tuple[Inequality, float]] = (),
    ftol_rel: float | None = None,
    xtol_rel: float | None = None,
    ftol_abs: float | None = None,
    max_evaluations: int = 1000,
) -> SolverOutcome:
    """Minimize ``fun`` by nlopt's ``algorithm`` (``"LD_SLSQP"``, ``"LD_LBFGS"``) within the bounds.

    Parameters
    ----------
    algorithm : str
        An nlopt algorithm name.
    fun : callable
        ``fun(x) -> (value, gradient)``.
    x0, lower, upper : ndarray, shape (N,)
        Start (clipped to the bounds) and bounds (``-inf``/``inf`` for none).
    inequalities : sequence of (callable, float)
        Each ``c(x) -> (values (m,), jacobian (m, N))`` with its tolerance: nlopt accepts ``c(x) <= tolerance``.
    ftol_rel, xtol_rel, ftol_abs : float, optional
        nlopt's stopping tolerances; None leaves one unset.
    max_evaluations : int

    Returns
    -------
    SolverOutcome
        ``z`` the point it ended at, clipped to the bounds; ``iterations`` its evaluations (nlopt counts no
        iterations); the message ``"nlopt <algorithm>: <result code or what it said>"``.
    """
    import nlopt

    names = {
        getattr(nlopt, name): name
        for name in (
            *NLOPT_CONVERGED,
            "MAXEVAL_REACHED",
            "MAXTIME_REACHED",
            "ROUNDOFF_LIMITED",
            "FAILURE",
            "INVALID_ARGS",
            "OUT_OF_MEMORY",
            "FORCED_STOP",
        )
    }
    x0 = np.clip(np.asarray(x0, dtype=float), lower, upper)
    count, last = [0], [x0]

    def objective(x: np.ndarray, grad: np.ndarray) -> float:
        count[0] += 1
        last[0] = x.copy()
        value, gradient = fun(x)
        if grad.size:
            grad[:] = gradient
        return float(value)

    def as_nlopt(inequality: Inequality) -> Callable[[np.ndarray, np.ndarray, np.ndarray], None]:
        def constraint(result: np.ndarray, x: np.ndarray, grad: np.ndarray) -> None:
            values, jacobian = inequality(x)
            result[:] = values
            if grad.size:
                grad[:] = jacobian

        return constraint

    opt = nlopt.opt(getattr(nlopt, algorithm), x0.shape[0])
    opt.set_lower_bounds(lower)
    opt.set_upper_bounds(upper)
    opt.set_min_objective(objective)
    for inequality, tolerance in inequalities:
        rows = np.atleast_1d(inequality(x0)[0]).shape[0]
        opt.add_inequality_mconstraint(as_nlopt(inequality), np.full(rows, tolerance))
    for setter, value in ((opt.set_ftol_rel, ftol_rel), (opt.set_xtol_rel, xtol_rel), (opt.set_ftol_abs, ftol_abs)):
        if value is not None:
            setter(value)
    opt.set_maxeval(max_evaluations)
    try:
        x = opt.optimize(x0)
        status = names.get(opt.last_optimize_result(), str(opt.last_optimize_result()))
        said = status
    except nlopt.RoundoffLimited:
        x, status, said = last[0], "ROUNDOFF_LIMITED", "round-off limited the progress"
    except (nlopt.runtime_error, RuntimeError) as error:
        x, status = last[0], "FAILURE"
        said = f"failed: {error or 'generic failure'}"
    return SolverOutcome(
        z=np.clip(x, lower, upper),
        status=NLOPT_STATUSES.get(status, SolveStatus.FAILED),
        message=f"nlopt {algorithm}: {said}",
        iterations=count[0],
        evaluations=count[0],
    )


def scipy_minimize(
    method: str,
    fun: Function,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    inequalities: Sequence[Inequality] = (),
    max_iter: int = 1000,
    ftol: float = 1e-6,
    gtol: float | None = None,
    on_iterate: Callable[[np.ndarray], None] | None = None,
) -> SolverOutcome:
    """Minimize ``fun`` by ``scipy.optimize.minimize`` with ``method`` (``"SLSQP"``, ``"L-BFGS-B"``).

    Parameters
    ----------
    method : str
    fun : callable
        ``fun(x) -> (value, gradient)``.
    x0, lower, upper : ndarray, shape (N,)
        Start (clipped to the bounds) and bounds (``-inf``/``inf`` for none).
    inequalities : sequence of callable
        Each ``c(x) -> (values (m,), jacobian (m, N))``, imposed as ``c(x) <= 0`` (SLSQP only).
    max_iter : int
    ftol, gtol : float
        scipy's tolerances (``gtol`` for L-BFGS-B).
    on_iterate : callable, optional
        Called with each iterate x (N,) (scipy's ``callback``).

    Returns
    -------
    SolverOutcome
        ``z`` the point it ended at, clipped to the bounds; the message
        ``"scipy <method> (status <code>): <what it said>"``.
    """
    from scipy.optimize import minimize

    count = [0]

    def counted(x: np.ndarray) -> tuple[float, np.ndarray]:
        count[0] += 1
        return fun(x)

    constraints = [
        {"type": "ineq", "fun": (lambda x, c=c: -c(x)[0]), "jac": (lambda x, c=c: -c(x)[1])} for c in inequalities
    ]
    bounds = [
        (float(low) if np.isfinite(low) else None, float(high) if np.isfinite(high) else None)
        for low, high in zip(lower, upper)
    ]
    options: dict[str, float | int] = {"maxiter": max_iter, "ftol": ftol}
    if gtol is not None:
        options["gtol"] = gtol
    result = minimize(
        counted,
        np.clip(x0, lower, upper),
        jac=True,
        method=method,
        bounds=bounds,
        constraints=constraints,
        options=options,
        callback=on_iterate,
    )
    if result.success:
        status = SolveStatus.CONVERGED
    elif result.status in SCIPY_LIMIT_CODES.get(method, ()):
        status = SolveStatus.MAXITER_REACHED
    else:
        status = SolveStatus.FAILED
    return SolverOutcome(
        z=np.clip(result.x, lower, upper),
        status=status,
        message=f"scipy {method} (status {result.status}): {result.message}",
        iterations=int(result.nit),
        evaluations=count[0],
    )
