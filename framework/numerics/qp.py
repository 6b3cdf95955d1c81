"""A dense convex QP solver (primal-dual interior point, Mehrotra predictor-corrector).

Used for the subproblems of the Gauss-Newton SQP: tens of general inequality
rows, bounds, and a hundred or so variables, where one dense Cholesky
factorization per iteration is cheap. Bounds cost a diagonal term, not a
matrix product, and elastic (soft) rows cost nothing extra: their elastic
variables are eliminated from the Newton system by a diagonal Schur complement.
From a warm active set (the previous SQP iteration's) it first tries up to
ACTIVE_SET_STEPS primal-dual active-set steps (at most ROWS_ADDED_PER_STEP
violated rows entering per step) on one Cholesky factor per QP; the interior
point runs only where those fail.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg.lapack import dpotrf, dpotrs, dtrtri

#: Primal-dual active-set steps tried from a warm active set before the interior point.
ACTIVE_SET_STEPS = 16
#: Violated rows an active-set step adds at most (the most violated): rows of neighbouring path
#: instants are nearly parallel, and adding every violated row at once makes the KKT system singular.
ROWS_ADDED_PER_STEP = 2
#: Once the complementarity gap is below POLISH_GAP (relative), every POLISH_EVERY iterations,
#: try to finish on the active set the iterate points to.
POLISH_GAP = 1e-5
POLISH_EVERY = 5


@dataclass(frozen=True)
class ActiveSet:
    """Which constraints a QP solution holds: a guess for the next, similar QP.

    Attributes
    ----------
    rows : ndarray of bool, shape (M,)
        Rows of A held with equality.
    relaxed : ndarray of bool, shape (M,)
        Elastic rows violated (multiplier = elastic weight).
    at_upper, at_lower : ndarray of bool, shape (N,)
        Variables at their upper or lower bound.
    """

    rows: np.ndarray
    relaxed: np.ndarray
    at_upper: np.ndarray
    at_lower: np.ndarray


@dataclass(frozen=True)
class QPResult:
    """Solution of the QP of :func:`solve_qp`.

    Attributes
    ----------
    x : ndarray, shape (N,)
    multipliers : ndarray, shape (M,)
        Non-negative multipliers of the rows of A (at most ``elastic`` for soft rows).
    violation : ndarray, shape (M,)
        The elastic variables v (zero without ``elastic``): how far each row is relaxed.
    iterations : int
        Interior-point iterations (0 when the warm active set solved it).
    converged : bool
    active_set : ActiveSet or None
        The active set of an exactly solved QP.
    """

    x: np.ndarray
    multipliers: np.ndarray
    violation: np.ndarray
    iterations: int
    converged: bool
    active_set: ActiveSet | None = None


class _Factored:
    """The Hessian's Cholesky factor ``H = L L^T`` with ``L^-1`` and ``L^-1 A^T``, computed once per QP.

    Every KKT solve of one QP (the warm active-set steps and the polish) treats
    the variables fixed at a bound as equality rows beside the active rows of A
    and solves by the Schur complement ``S = V^T V``, ``V = L^-1 C^T`` with C
    those rows: columns of the stored ``L^-1 A^T`` and ``L^-1``, so one small
    dense solve per step instead of a factorization of the whole KKT matrix.
    """

    def __init__(self, hessian: np.ndarray, a: np.ndarray) -> None:
        self.hessian, self.a = hessian, a
        factor, info = dpotrf(hessian, lower=1)
        self.definite = info == 0
        self.inverse = np.tril(dtrtri(factor, lower=1)[0]) if self.definite else np.zeros_like(hessian)
        self.solved_rows = self.inverse @ a.T

    def solve(
        self, linear: np.ndarray, active: np.ndarray, fixed: np.ndarray, rhs: np.ndarray, values: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``min 1/2 x^T H x + linear^T x  s.t.  A[active] x = rhs, x[fixed] = values``: x (N,) and A's multipliers.

        Raises
        ------
        numpy.linalg.LinAlgError
            Where H is not positive definite or the equality rows are dependent.
        """
        if not self.definite:
            raise np.linalg.LinAlgError("the Hessian is not positive definite")
        columns = np.hstack([self.solved_rows[:, active], self.inverse[:, fixed]])
        reduced = self.inverse @ linear
        multipliers = np.zeros(0)
        if columns.shape[1]:
            factor, info = dpotrf(columns.T @ columns, lower=1)
            if info != 0:
                raise np.linalg.LinAlgError("the active rows and bounds are dependent")
            multipliers = dpotrs(factor, -(np.concatenate([rhs, values]) + columns.T @ reduced), lower=1)[0]
            reduced = reduced + columns @ multipliers
        x = -(self.inverse.T @ reduced)
        x[fixed] = values
        return x, multipliers[: rhs.shape[0]]


def solve_qp(
    hessian: np.ndarray,
    gradient: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    elastic: float | None = None,
    tol: float = 1e-9,
    max_iter: int = 80,
    warm: ActiveSet | None = None,
) -> QPResult:
    """Solve ``min 1/2 x^T H x + g^T x (+ elastic * sum v)  s.t.  A x (- v) <= b, lower <= x <= upper (, v >= 0)``.

    Parameters
    ----------
    hessian : ndarray, shape (N, N)
        Symmetric; positive semi-definite on the problem's feasible directions
        (an indefinite system is shifted toward the identity until it factors).
    gradient : ndarray, shape (N,)
    a : ndarray, shape (M, N)
    b : ndarray, shape (M,)
    lower, upper : ndarray, shape (N,), optional
        Bounds on x; infinite entries are absent bounds. The start x = 0 need not satisfy them.
    elastic : float, optional
        Make the rows of A soft (SNOPT's elastic mode): each may be violated by
        v_i >= 0 at cost ``elastic * v_i``, so the QP is always feasible.
    tol : float
        Tolerance on the scaled residuals and the complementarity gap.
    max_iter : int
    warm : ActiveSet, optional
        The active set of a similar QP (the previous SQP iteration's): from it,
        up to ACTIVE_SET_STEPS primal-dual active-set steps (one KKT solve each)
        look for a primal and dual feasible point; found, it is the solution and
        no interior-point iteration runs.

    Returns
    -------
    QPResult
    """
    n, m_rows = gradient.shape[0], b.shape[0]
    lower = np.full(n, -np.inf) if lower is None else lower
    upper = np.full(n, np.inf) if upper is None else upper
    above, below = np.flatnonzero(np.isfinite(upper)), np.flatnonzero(np.isfinite(lower))
    soft = elastic is not None
    n_soft = m_rows if soft else 0
    cuts = np.cumsum([m_rows, above.size, below.size])
    bound = np.concatenate([b, upper[above], -lower[below], np.zeros(n_soft)])
    m = bound.shape[0]

    def product(x: np.ndarray, v: np.ndarray) -> np.ndarray:
        rows = a @ x - v if soft else a @ x
        return np.concatenate([rows, x[above], -x[below], -v])

    def transpose_product(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = a.T @ y[: cuts[0]]
        out[above] += y[cuts[0] : cuts[1]]
        out[below] -= y[cuts[1] : cuts[2]]
        return out, (-y[: cuts[0]] - y[cuts[2] :]) if soft else np.zeros(0)

    shifted = hessian + (1e-12 * max(1.0, float(np.trace(hessian)) / n)) * np.eye(n)
    space = _Factored(shifted, a)
    guess = warm if warm is not None and warm.rows.shape == (m_rows,) and warm.at_upper.shape == (n,) else None
    for _ in range(ACTIVE_SET_STEPS):
        if guess is None:
            break
        solved, guess = _solve_on(space, gradient, b, lower, upper, elastic, guess)
        if solved is not None:
            return solved
    if m == 0:
        factor = _factor(shifted)
        x = -dpotrs(factor, gradient, lower=1)[0] if factor is not None else np.zeros(n)
        return QPResult(x=x, multipliers=np.zeros(0), violation=np.zeros(0), iterations=1, converged=factor is not None)
    elastic_weight = float(elastic) if elastic is not None else 0.0
    cost = np.full(n_soft, elastic_weight) if soft else np.zeros(0)
    x, v = np.zeros(n), np.zeros(n_soft)
    slack = np.maximum(bound - product(x, v), 1.0)
    dual = np.ones(m)
    if soft:
        dual[: cuts[0]] = dual[cuts[2] :] = 0.5 * elastic_weight
    scale = 1.0 + max(float(np.abs(gradient).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
    elastic_scale = 1.0 + elastic_weight
    converged = False
    iteration = 0
    for iteration in range(1, max_iter + 1):
        dual_x, dual_v = transpose_product(dual)
        r_x = shifted @ x + gradient + dual_x
        r_v = cost + dual_v
        r_primal = product(x, v) + slack - bound
        gap = float(slack @ dual) / m if m else 0.0
        worst = max(np.abs(r_x).max(), np.abs(r_primal).max(initial=0.0))
        if worst <= tol * scale and np.abs(r_v).max(initial=0.0) <= tol * elastic_scale and gap <= tol * scale:
            converged = True
            break
        if gap <= POLISH_GAP * scale and iteration % POLISH_EVERY == 0:
            candidate = QPResult(
                x=x,
                multipliers=dual[: cuts[0]],
                violation=v if soft else np.zeros(m_rows),
                iterations=iteration,
                converged=False,
            )
            polished = _polish(space, gradient, b, lower, upper, elastic, candidate, slack[: cuts[0]])
            if polished is not None:
                return polished
        weight = dual / slack
        w_rows = weight[: cuts[0]]
        diagonal = np.zeros(n)
        diagonal[above] += weight[cuts[0] : cuts[1]]
        diagonal[below] += weight[cuts[1] : cuts[2]]
        if soft:
            elastic_diag = w_rows + weight[cuts[2] :]
            with np.errstate(divide="ignore"):  # a weight may overflow to inf: its reciprocal is then 0
                row_weight = 1.0 / (1.0 / w_rows + 1.0 / weight[cuts[2] :])
        else:
            row_weight = w_rows
        system = shifted + (a.T * row_weight) @ a
        system[np.diag_indices(n)] += diagonal
        factor = _factor(system)
        if factor is None:
            break

        def direction(target: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            extra_x, extra_v = transpose_product((dual * r_primal + target) / slack - dual)
            rhs_x, rhs_v = -r_x - extra_x, -r_v - extra_v
            if soft:
                dx = dpotrs(factor, rhs_x + a.T @ (w_rows * rhs_v / elastic_diag), lower=1)[0]
                dv = (rhs_v + w_rows * (a @ dx)) / elastic_diag
            else:
                dx, dv = dpotrs(factor, rhs_x, lower=1)[0], np.zeros(0)
            ds = -r_primal - product(dx, dv)
            return dx, dv, ds, (target - dual * ds) / slack - dual

        dx, dv, ds, dz = direction(np.zeros(m))
        step = _max_step(slack, dual, ds, dz)
        predicted = float((slack + step * ds) @ (dual + step * dz)) / m
        sigma = (predicted / gap) ** 3 if gap > 0 else 0.0
        dx, dv, ds, dz = direction(sigma * gap - ds * dz)
        step = 0.995 * _max_step(slack, dual, ds, dz)
        x, v = x + step * dx, v + step * dv
        slack = np.maximum(slack + step * ds, 1e-300)
        dual = np.maximum(dual + step * dz, 1e-300)
    rough = QPResult(
        x=x,
        multipliers=dual[: cuts[0]],
        violation=v if soft else np.zeros(m_rows),
        iterations=iteration,
        converged=converged,
    )
    return _polish(space, gradient, b, lower, upper, elastic, rough, slack[: cuts[0]]) or rough


def _polish(
    space: _Factored,
    gradient: np.ndarray,
    b: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    elastic: float | None,
    rough: QPResult,
    row_slack: np.ndarray,
) -> QPResult | None:
    """The exact solution on the active set the interior-point iterate points to, or None if that guess fails.

    Rows whose elastic variable is positive are relaxed (multiplier = elastic),
    rows with a small slack hold with equality, bounds within reach are fixed;
    one KKT solve then gives the solution to round-off, which an interior point
    only approaches.
    """
    edge = 1e-7 * (1.0 + np.abs(rough.x))
    at_upper = np.isfinite(upper) & (upper - rough.x <= edge)
    at_lower = np.isfinite(lower) & (rough.x - lower <= edge) & ~at_upper
    relaxed = rough.violation > 1e-9 if elastic is not None else np.zeros(b.shape[0], dtype=bool)
    active = ~relaxed & (row_slack <= 1e-7 * (1.0 + np.abs(b))) & (rough.multipliers > 1e-12)
    guess = ActiveSet(rows=active, relaxed=relaxed, at_upper=at_upper, at_lower=at_lower)
    solved, _ = _solve_on(space, gradient, b, lower, upper, elastic, guess)
    return None if solved is None else replace(solved, iterations=rough.iterations)


def _solve_on(
    space: _Factored,
    gradient: np.ndarray,
    b: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    elastic: float | None,
    guess: ActiveSet,
) -> tuple[QPResult | None, ActiveSet | None]:
    """The QP's solution if ``guess`` is its active set (one KKT solve, kept only if primal and dual feasible),
    else None and the next guess of a primal-dual active-set step (None where the KKT system is singular)."""
    hessian, a = space.hessian, space.a
    at_upper = guess.at_upper & np.isfinite(upper)
    at_lower = guess.at_lower & np.isfinite(lower) & ~at_upper
    relaxed = guess.relaxed if elastic is not None else np.zeros(b.shape[0], dtype=bool)
    active = guess.rows & ~relaxed
    fixed = at_upper | at_lower
    free = ~fixed
    pulled = gradient + (float(elastic) * a[relaxed].sum(axis=0) if elastic is not None and np.any(relaxed) else 0.0)
    try:
        x, active_multipliers = space.solve(pulled, active, fixed, b[active], np.where(at_upper, upper, lower)[fixed])
    except np.linalg.LinAlgError:
        return None, None
    multipliers = np.zeros(b.shape[0])
    multipliers[active] = active_multipliers
    if elastic is not None:
        multipliers[relaxed] = float(elastic)
    residual = a @ x - b
    violation = np.where(relaxed, np.maximum(residual, 0.0), 0.0)
    reduced = hessian @ x + gradient + a.T @ multipliers
    tolerance = 1e-9 * (1.0 + float(np.abs(gradient).max(initial=0.0)))
    feasible = (
        np.all(residual[~relaxed] <= tolerance)
        and np.all(residual[relaxed] >= -tolerance)
        and np.all(x <= upper + tolerance)
        and np.all(x >= lower - tolerance)
    )
    dual_ok = (
        np.all(multipliers[active] >= -tolerance)
        and (elastic is None or np.all(multipliers[active] <= float(elastic) + tolerance))
        and np.all(reduced[at_upper] <= tolerance)
        and np.all(reduced[at_lower] >= -tolerance)
        and np.all(np.abs(reduced[free]) <= 1e3 * tolerance)
    )
    if not (feasible and dual_ok):
        return None, _next_guess(
            active, relaxed, at_upper, at_lower, x, multipliers, residual, reduced, lower, upper, elastic, tolerance
        )
    return QPResult(
        x=x,
        multipliers=np.maximum(multipliers, 0.0),
        violation=violation,
        iterations=0,
        converged=True,
        active_set=ActiveSet(rows=active, relaxed=relaxed, at_upper=at_upper, at_lower=at_lower),
    ), None


def _next_guess(
    active: np.ndarray,
    relaxed: np.ndarray,
    at_upper: np.ndarray,
    at_lower: np.ndarray,
    x: np.ndarray,
    multipliers: np.ndarray,
    residual: np.ndarray,
    reduced: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    elastic: float | None,
    tolerance: float,
) -> ActiveSet:
    """A primal-dual active-set update: drop what has the wrong multiplier sign, add what is violated
    (of the rows, the ROWS_ADDED_PER_STEP most violated; every bound violated)."""
    entering = ~active & ~relaxed & (residual > tolerance)
    if np.count_nonzero(entering) > ROWS_ADDED_PER_STEP:
        most_violated = np.argsort(np.where(entering, -residual, np.inf))[:ROWS_ADDED_PER_STEP]
        entering = np.zeros_like(entering)
        entering[most_violated] = True
    rows = (active & (multipliers >= -tolerance)) | entering
    if elastic is not None:
        beyond = rows & (multipliers > float(elastic) + tolerance)
        rows, relaxed = rows & ~beyond, (relaxed & (residual > -tolerance)) | beyond
    free = ~(at_upper | at_lower)
    return ActiveSet(
        rows=rows,
        relaxed=relaxed,
        at_upper=(at_upper & (reduced <= tolerance)) | (free & (x > upper + tolerance)),
        at_lower=(at_lower & (reduced >= -tolerance)) | (free & (x < lower - tolerance)),
    )


def _factor(system: np.ndarray) -> np.ndarray | None:
    """Lower Cholesky factor (LAPACK layout) of ``system``, shifted toward the identity until it is positive definite."""
    shift = 0.0
    size = max(1e-12, float(np.abs(np.diag(system)).max()))
    for _ in range(30):
        factor, info = dpotrf(system + shift * np.eye(system.shape[0]) if shift else system, lower=1)
        if info == 0:
            return factor
        shift = max(10.0 * shift, 1e-10 * size)
    return None


def _max_step(slack: np.ndarray, dual: np.ndarray, slack_change: np.ndarray, dual_change: np.ndarray) -> float:
    """The largest step in [0, 1] that keeps both slacks and duals non-negative.

    Only changes with ``change < -value`` limit a step below 1; the others (a
    denormal change among them) are left out, so the ratio cannot overflow.
    """
    step = 1.0
    for values, change in ((slack, slack_change), (dual, dual_change)):
        limiting = change < -values
        if limiting.any():
            step = min(step, float(np.min(values[limiting] / -change[limiting])))
    return step
