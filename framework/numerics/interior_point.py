"""A primal-dual interior-point method (IPOPT's, Waechter & Biegler 2006) on the lifted motion problem.

Problem (:mod:`motionpred.framework.numerics.lifted_problem`), with the hand
offsets ``sigma_j`` (cm) and a slack ``w_j`` per ball (IPOPT's form of an inequality)::

    min  f(z)
    s.t. x_j(z) - p_j - sigma_j = 0        (3 per instant, multipliers y_j)
         ||sigma_j||^2 - w_j = 0           (1 per instant, multiplier eta_j)
         w_j <= eps                        (barrier, bound multiplier v_j)
         lower <= z <= upper, A z <= b     (barriers, multipliers z_L, z_U, nu)

Each iteration takes one Newton step on the primal-dual equations of the
barrier problem with the exact Hessian of the Lagrangian,
``H = H_f + sum_j Phi_j^T (sum_a y_ja d2 x_ja / dq^2) Phi_j``. sigma, w and
their multipliers are eliminated per instant (3 x 3 blocks), which leaves one
N x N system in dz,

    (H + sum_j Phi_j^T J_j^T S_j J_j Phi_j + Sigma_bounds + delta I) dz = rhs,
    S_j = (2 eta_j + delta) I + 4 (v_j / (b - w_j) + delta) sigma_j sigma_j^T,

solved by Cholesky: dense, or banded where the B-spline basis makes the system block-banded by
coefficient (:mod:`motionpred.framework.numerics.banded`). Its factorization succeeding is the inertia test: delta
(added to every primal variable, as in IPOPT) grows until it does.
The step is accepted by a filter line search on (constraint violation,
barrier function) with second-order corrections; where the search fails at an
almost feasible point, the filter is reset and the search tried once more
(near the optimum the filter's entries can block every trial), and where it
fails otherwise, a restoration phase (Levenberg-Marquardt steps toward the tube). The barrier
parameter follows IPOPT's monotone rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np
from motionpred.framework.numerics import lifted_kernels
from motionpred.framework.numerics.lifted_kernels import BoundGaps, LiftedState, Linearization, ReducedSystem
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.solver import Iteration, IterationCallback, SolverOutcome, SolveStatus
from scipy.linalg.lapack import dpbtrf, dpotrf


@dataclass(frozen=True)
class InteriorPointOptions:
    """Settings of :func:`interior_point` (IPOPT's names and defaults where it has them).

    Attributes
    ----------
    tol : float
        Stop when the scaled optimality error (dual residual, constraint
        violation in cm, complementarity) is below it.
    max_iter : int
    mu_init : float
        Initial barrier parameter.
    bound_relax : float
        Every bound is relaxed by this times ``max(1, |bound|)`` (IPOPT's
        ``bound_relax_factor``), so that a gap that shrinks to round-off keeps the
        barrier finite; the result is clipped back into the bounds on z.
    acceptable_tol, acceptable_iter : float, int
        IPOPT's acceptable level: an iterate whose optimality error is below
        ``acceptable_tol``, with the hand within the tube at every instant, is
        acceptable. The method stops, converged, after ``acceptable_iter``
        acceptable iterations in a row; and where it would stop without
        converging (a failed line search at an almost feasible point, a failed
        restoration, the iteration limit, a stall), it ends at the last acceptable
        iterate instead, converged. Near the optimum the reduced matrix's
        barrier terms grow as 1/mu; where their round-off keeps the error above
        ``tol``, this ends the run at the optimum it has reached rather than in
        a restoration that leaves it.
    tube_margin : float
        The balls are ``||s_j||^2 <= eps (1 - tube_margin)`` (relaxed as above, relative
        to this bound), so that the hand equalities' residual left at ``tol`` keeps the
        hand within the tube.
    """

    tol: float = 1e-8
    max_iter: int = 300
    mu_init: float = 0.1
    kappa_eps: float = 10.0
    kappa_mu: float = 0.2
    theta_mu: float = 1.5
    tau_min: float = 0.99
    bound_push: float = 1e-2
    bound_relax: float = 1e-9
    tube_margin: float = 1e-5
    kappa_sigma: float = 1e10
    # IPOPT's acceptable termination: the error below acceptable_tol, with the hand within the tube, for
    # acceptable_iter iterations in a row; where the method fails later, it ends at the last such point
    acceptable_tol: float = 1e-6
    acceptable_iter: int = 15
    almost_feasible: float = 1e-6  # cm: a failed line search below this violation ends at the acceptable point
    # filter line search
    gamma_theta: float = 1e-5
    gamma_phi: float = 1e-8
    eta_phi: float = 1e-4
    s_theta: float = 1.1
    s_phi: float = 2.3
    delta_switch: float = 1.0
    alpha_min_factor: float = 0.05
    max_soc: int = 4
    kappa_soc: float = 0.99
    # inertia correction
    delta_first: float = 1e-4
    delta_grow_first: float = 100.0
    delta_grow: float = 8.0
    delta_shrink: float = 1.0 / 3.0
    delta_max: float = 1e40
    # infeasibility: stop when the violation's best value has not fallen by 1 % in this many iterations
    stall_iterations: int = 100
    stall_violation: float = 1e-6  # cm, summed over the constraints
    # restoration
    max_restoration: int = 30
    restoration_shrink: float = 0.9


class _Iterate(NamedTuple):
    """Primal and dual variables: z (N,), the offsets, slacks and their multipliers with the bound duals
    (``state``, as the kernels take them) and the sampled limits' duals nu (L,); ``gaps`` and ``slack`` (L,) are
    z's distances to its bounds and the limits' slacks (:meth:`_Solver._gaps`). This and the other records of a
    run are named tuples: a few hundred are built per solve, at a third of a frozen dataclass's cost."""

    z: np.ndarray
    state: LiftedState
    nu: np.ndarray
    gaps: BoundGaps
    slack: np.ndarray


class _Point(NamedTuple):
    """What is evaluated at a primal point: hand (T, 3) cm, Jacobian (T, 3, n), the chain the hand Hessian needs,
    objective and gradient (N,) with the basis (T, m), as the kernels take them (``linearization``)."""

    hand: np.ndarray
    jacobian: np.ndarray
    chain: np.ndarray
    value: float
    linearization: Linearization

    @property
    def gradient(self) -> np.ndarray:
        """The objective's gradient in z, shape (N,)."""
        return self.linearization.gradient


class _Step(NamedTuple):
    """A Newton direction of every variable."""

    z: np.ndarray
    sigma: np.ndarray
    w: np.ndarray
    y: np.ndarray
    eta: np.ndarray
    v: np.ndarray
    z_lower: np.ndarray
    z_upper: np.ndarray
    nu: np.ndarray


class _Filter:
    """IPOPT's filter: pairs (theta, phi) that a trial point must not be dominated by (a few, so a list)."""

    def __init__(self, theta_max: float) -> None:
        self.entries: list[tuple[float, float]] = []
        self.theta_max = theta_max

    def blocks(self, theta: float, phi: float) -> bool:
        return theta > self.theta_max or any(theta >= kept and phi >= value for kept, value in self.entries)

    def add(self, theta: float, phi: float) -> None:
        self.entries = [(kept, value) for kept, value in self.entries if not (kept >= theta and value >= phi)]
        self.entries.append((theta, phi))


def interior_point(
    lifted: LiftedProblem,
    z0: np.ndarray,
    options: InteriorPointOptions = InteriorPointOptions(),
    callback: IterationCallback | None = None,
) -> SolverOutcome:
    """Minimize the lifted problem from ``z0`` (N,); see the module docstring.

    ``callback``, where given, gets each iterate's :class:`~motionpred.framework.solver.Iteration`: the
    objective (unscaled), the violation theta of the lifted constraints (cm) and the step's max norm in z.

    Returns
    -------
    SolverOutcome
        ``z`` the last iterate; converged (``CONVERGED``) when the optimality error fell below
        ``options.tol`` (``ACCEPTABLE``: the acceptable level); ``evaluations`` counts kinematics evaluations
        at trial points.
    """
    return _Solver(lifted, options, callback).run(np.asarray(z0, dtype=float))


class _Solver:
    """One run of the method; the state lives on the instance to keep the steps' signatures short."""

    def __init__(
        self, lifted: LiftedProblem, options: InteriorPointOptions, callback: IterationCallback | None = None
    ) -> None:
        self.lifted, self.options, self.callback = lifted, options, callback
        relax = options.bound_relax
        self.bound = lifted.eps * (1.0 - options.tube_margin) * (1.0 + relax)  # w <= bound
        self.has_lower, self.has_upper = np.isfinite(lifted.lower), np.isfinite(lifted.upper)
        self.lower = lifted.lower - relax * np.maximum(1.0, np.abs(lifted.lower))
        self.upper = lifted.upper + relax * np.maximum(1.0, np.abs(lifted.upper))
        self.rows = lifted.limit_rows
        self.limits = lifted.limit_bound + relax * np.maximum(1.0, np.abs(lifted.limit_bound))
        self.no_limits = np.zeros(lifted.n_design)  # the sampled limits' terms in z where there are none (read only)
        self.no_slack = np.zeros(0)  # the slacks and duals of no sampled limits (read only)
        self.evaluations = 0
        self.delta_last = 0.0
        self.acceptable: tuple[_Iterate, int] | None = None  # the last acceptable iterate and its iteration
        self.acceptable_run = 0

    # ---------------------------------------------------------------- start

    def _start(self, z0: np.ndarray) -> _Iterate:
        lifted, o = self.lifted, self.options
        lower, upper = self.lower, self.upper
        width = np.where(self.has_lower & self.has_upper, upper - lower, np.inf)
        push_lower = np.minimum(
            o.bound_push * np.maximum(1.0, np.abs(np.where(self.has_lower, lower, 0.0))), o.bound_push * width
        )
        push_upper = np.minimum(
            o.bound_push * np.maximum(1.0, np.abs(np.where(self.has_upper, upper, 0.0))), o.bound_push * width
        )
        z = np.clip(
            z0,
            np.where(self.has_lower, lower + push_lower, -np.inf),
            np.where(self.has_upper, upper - push_upper, np.inf),
        )
        if self.rows.shape[0]:
            slack = self.limits - self.rows @ z
            if np.any(slack <= 0.0):  # pragma: no cover - the pipeline's starts meet the sampled limits
                raise ValueError("interior point: the start violates the sampled joint limits")
        count = lifted.n_time
        sigma = np.zeros((count, 3))
        w = np.full(count, min(0.0, self.bound - o.bound_push * max(1.0, self.bound)))
        state = LiftedState(
            sigma,
            w,
            np.zeros((count, 3)),
            np.ones(count),
            np.ones(count),
            np.where(self.has_lower, 1.0, 0.0),
            np.where(self.has_upper, 1.0, 0.0),
        )
        return _Iterate(z, state, np.ones(self.rows.shape[0]), *self._gaps(z))

    def _evaluate(self, z: np.ndarray) -> _Point:
        hand, jacobian, chain = self.lifted.hand_jacobians(z)
        value, gradient = self.lifted.objective(z)
        self.evaluations += 1
        return _Point(hand, jacobian, chain, value, Linearization(gradient, jacobian, self.lifted.basis))

    # ---------------------------------------------------------------- measures

    def _gaps(self, z: np.ndarray) -> tuple[BoundGaps, np.ndarray]:
        """Distances to the bounds (1 where none) and slacks of the sampled limits (L,)."""
        lower_gap, upper_gap = lifted_kernels.bound_gaps(z, self.lower, self.upper, self.has_lower, self.has_upper)
        slack = self.limits - self.rows @ z if self.rows.shape[0] else self.no_slack
        return BoundGaps(lower_gap, upper_gap, self.has_lower, self.has_upper, self.bound), slack

    def _residuals(self, it: _Iterate, point: _Point) -> tuple[np.ndarray, np.ndarray]:
        """Constraint residuals: hand equalities (T, 3) cm and ball equalities (T,)."""
        hand = point.hand - self.lifted.path - it.state.sigma
        ball = np.einsum("ta,ta->t", it.state.sigma, it.state.sigma) - it.state.w
        return hand, ball

    def _theta(self, it: _Iterate, point: _Point) -> float:
        return lifted_kernels.violation(point.hand, self.lifted.path, it.state.sigma, it.state.w)

    def _phi(self, it: _Iterate, point: _Point, mu: float) -> float:
        gaps, slack = it.gaps, it.slack
        logs = lifted_kernels.barrier_logs(
            self.bound - it.state.w, gaps.lower_gap, gaps.upper_gap, self.has_lower, self.has_upper
        )
        if slack.size:
            logs += float(np.sum(np.log(slack))) if np.all(slack > 0.0) else -np.inf
        return float(point.value - mu * logs)

    def _error(self, it: _Iterate, point: _Point) -> tuple[float, float, float, float]:
        """IPOPT's scaled optimality error, in parts: ``max(dual and primal part, |products - mu| / s_c)``.

        Returns the dual and primal part, the smallest and the largest complementarity product (``max |p - mu|``
        is the larger of ``largest - mu`` and ``mu - smallest``, for any mu) and their scale s_c;
        :func:`_barrier_error` gives the error of the barrier problem for a mu.
        """
        extra = self.rows.T @ it.nu if self.rows.shape[0] else self.no_limits
        dual, primal, multipliers, count, bound_sum, bound_count, products = lifted_kernels.optimality_parts(
            point.linearization, extra, point.hand, self.lifted.path, it.state, it.gaps
        )
        if self.rows.shape[0]:
            multipliers, bound_sum = multipliers + it.nu.sum(), bound_sum + it.nu.sum()
            count, bound_count = count + it.nu.size, bound_count + it.nu.size
            products = np.concatenate([products, it.nu * it.slack])
        s_max = 100.0
        s_dual = max(s_max, multipliers / max(count, 1)) / s_max
        s_comp = max(s_max, bound_sum / max(bound_count, 1)) / s_max
        return (
            max(dual / s_dual, primal),
            float(products.min(initial=np.inf)),
            float(products.max(initial=-np.inf)),
            s_comp,
        )

    # ---------------------------------------------------------------- the Newton step

    def _factor(self, it: _Iterate, point: _Point, mu: float) -> ReducedSystem | None:
        """Assemble and factor the reduced matrix, with the inertia correction; None where no correction up to
        ``delta_max`` makes it positive definite.

        The matrix is affine in delta: ``M(delta) = M0 + delta (P + I)``, with P the pulled-back
        ``J^T (I + 4 sigma sigma^T) J / r^2``, so each trial delta costs one Cholesky: dense, or banded
        in the coefficient-major order where the lifted problem has a band layout
        (:mod:`motionpred.framework.numerics.banded`) and the objective Hessian lies within it.
        """
        lifted, o = self.lifted, self.options
        gaps, slack = it.gaps, it.slack
        diagonal = lifted_kernels.bound_barrier_diagonal(
            it.state.z_lower, it.state.z_upper, gaps.lower_gap, gaps.upper_gap, self.has_lower, self.has_upper
        )
        limits = self.rows.T @ ((it.nu / slack)[:, None] * self.rows) if self.rows.shape[0] else None
        layout = lifted.layout
        hessian = lifted.objective_hessian_band(it.z) if layout is not None else None
        pull_back: Callable[[np.ndarray], np.ndarray]
        factorize: Callable[[np.ndarray], np.ndarray | None]
        order: np.ndarray | None  # the band's permutation, None for the dense factorization
        if layout is not None and hessian is not None:
            order = layout.order
            pull_back, factorize = lifted.pull_back_band, _band_cholesky
            base = hessian
            base[0] += diagonal[order]
            if limits is not None:
                base += lifted.to_band(limits)[0]
        else:
            order = None
            pull_back, factorize = lifted.pull_back, _dense_cholesky
            base = lifted.objective_hessian(it.z)
            _add_to_diagonal(base, diagonal)
            if limits is not None:
                base += limits
        sigma_w = it.state.v / (self.bound - it.state.w)
        count = it.state.w.shape[0]
        matrix0 = pull_back(
            lifted.joint_matrices(
                point.chain, point.jacobian, it.state.y, it.state.sigma, 2.0 * it.state.eta, 4.0 * sigma_w
            )
        )
        matrix0 += base
        regularization = None
        delta = 0.0
        while True:
            if delta:
                if regularization is None:
                    regularization = pull_back(
                        lifted.joint_matrices(
                            point.chain, point.jacobian, None, it.state.sigma, np.ones(count), np.full(count, 4.0)
                        )
                    )
                    if order is not None:
                        regularization[0] += 1.0
                    else:
                        _add_to_diagonal(regularization, 1.0)
                matrix = matrix0 + delta * regularization
            else:
                matrix = matrix0
            factor = factorize(matrix)
            if factor is not None:
                break
            if delta == 0.0:
                delta = o.delta_first if self.delta_last == 0.0 else max(1e-20, o.delta_shrink * self.delta_last)
            else:
                delta *= o.delta_grow_first if self.delta_last == 0.0 else o.delta_grow
            if delta > o.delta_max:
                return None
        if delta:
            self.delta_last = delta
        s_scalar = 2.0 * it.state.eta + delta
        s_outer = 4.0 * (sigma_w + delta)
        return ReducedSystem(factor, order, delta, s_scalar, s_outer, sigma_w)

    def _direction(
        self,
        it: _Iterate,
        point: _Point,
        mu: float,
        system: ReducedSystem,
        hand_residual: np.ndarray,
        ball_residual: np.ndarray,
    ) -> _Step:
        """The Newton direction for the given constraint residuals (the current ones, or a second-order
        correction's)."""
        slack = it.slack
        extra = -(self.rows.T @ (mu / slack)) if self.rows.shape[0] else self.no_limits
        dz, d_sigma, dw, dy, d_eta, dv, dz_lower, dz_upper = lifted_kernels.newton_direction(
            system,
            it.state,
            it.gaps,
            point.linearization,
            extra,
            mu,
            np.ascontiguousarray(hand_residual),
            np.ascontiguousarray(ball_residual),
        )
        d_nu = mu / slack - it.nu + it.nu / slack * (self.rows @ dz) if self.rows.shape[0] else self.no_slack
        return _Step(dz, d_sigma, dw, dy, d_eta, dv, dz_lower, dz_upper, d_nu)

    def _max_primal(self, it: _Iterate, step: _Step, tau: float) -> float:
        gaps = it.gaps
        alpha = lifted_kernels.primal_fraction(
            self.bound - it.state.w, step.w, gaps.lower_gap, gaps.upper_gap, step.z, self.has_lower, self.has_upper, tau
        )
        if self.rows.shape[0]:
            alpha = min(alpha, _fraction_to_boundary(it.slack, -(self.rows @ step.z), tau))
        return alpha

    def _max_dual(self, it: _Iterate, step: _Step, tau: float) -> float:
        alpha = lifted_kernels.dual_fraction(
            it.state.v,
            step.v,
            it.state.z_lower,
            step.z_lower,
            it.state.z_upper,
            step.z_upper,
            self.has_lower,
            self.has_upper,
            tau,
        )
        return min(alpha, _fraction_to_boundary(it.nu, step.nu, tau)) if it.nu.size else alpha

    # ---------------------------------------------------------------- the iteration

    def run(self, z0: np.ndarray) -> SolverOutcome:
        o = self.options
        it = self._start(z0)
        point = self._evaluate(it.z)
        mu = o.mu_init
        theta = self._theta(it, point)
        filter_ = _Filter(1e4 * max(1.0, theta))
        theta_min = 1e-4 * max(1.0, theta)
        restorations = 0
        best_theta, best_at = theta, 0
        previous = it.z
        for iteration in range(o.max_iter):
            theta = self._theta(it, point)
            if self.callback is not None:
                moved = float(np.max(np.abs(it.z - previous), initial=0.0))
                self.callback(Iteration(iteration, point.value / self.lifted.scale, theta, moved))
                previous = it.z.copy()
            if theta < 0.99 * best_theta:
                best_theta, best_at = theta, iteration
            elif best_theta > o.stall_violation and iteration - best_at >= o.stall_iterations:
                return self._failed(
                    it,
                    SolveStatus.STALLED,
                    "interior point stopped: the path constraints' violation "
                    f"has not fallen for {o.stall_iterations} iterations (hand up to "
                    f"{self._max_distance(point):.3g} cm off the path)",
                    iteration,
                )
            error = self._error(it, point)
            optimality = _barrier_error(error, 0.0)
            if optimality <= o.tol:
                return self._outcome(
                    it,
                    SolveStatus.CONVERGED,
                    "interior point converged: optimality error below tol "
                    f"({iteration} iterations, {restorations} restorations)",
                    iteration,
                )
            if self._note_acceptable(it, point, optimality, iteration):
                return self._outcome(
                    it,
                    SolveStatus.ACCEPTABLE,
                    f"interior point converged to the acceptable level: optimality error below "
                    f"{o.acceptable_tol:g} for {o.acceptable_iter} iterations ({iteration} iterations, "
                    f"{restorations} restorations)",
                    iteration,
                )
            while _barrier_error(error, mu) <= o.kappa_eps * mu and mu > o.tol / 10.0:
                mu = max(o.tol / 10.0, min(o.kappa_mu * mu, mu**o.theta_mu))
                filter_ = _Filter(filter_.theta_max)
            tau = max(o.tau_min, 1.0 - mu)
            system = self._factor(it, point, mu)
            if system is None:
                return self._failed(
                    it,
                    SolveStatus.INERTIA_FAILED,
                    "interior point stopped: the Hessian could not be regularized",
                    iteration,
                )
            hand_residual, ball_residual = self._residuals(it, point)
            step = self._direction(it, point, mu, system, hand_residual, ball_residual)
            accepted = self._line_search(it, point, mu, tau, system, step, filter_, theta_min)
            if accepted is None and theta <= o.almost_feasible and filter_.entries:
                filter_ = _Filter(filter_.theta_max)
                accepted = self._line_search(it, point, mu, tau, system, step, filter_, theta_min)
            if accepted is None:
                if self.acceptable is not None and theta <= o.almost_feasible:
                    return self._failed(it, SolveStatus.LINE_SEARCH_FAILED, "the line search failed", iteration)
                restorations += 1
                filter_.add(self._theta(it, point), self._phi(it, point, mu))
                restored = self._restore(it, point, mu, filter_)
                if restored is None:
                    return self._failed(
                        it,
                        SolveStatus.RESTORATION_FAILED,
                        "interior point stopped: the restoration "
                        "phase found no acceptable point (the path may be out of reach here)",
                        iteration,
                    )
                it, point = restored
                continue
            it, point = accepted
            it = self._safeguard(it, mu)
        return self._failed(
            it,
            SolveStatus.MAXITER_REACHED,
            f"interior point stopped: {o.max_iter} iterations without convergence",
            o.max_iter,
        )

    def _note_acceptable(self, it: _Iterate, point: _Point, optimality: float, iteration: int) -> bool:
        """Keep the iterate when it is acceptable (``options.acceptable_tol``, the hand within the tube); True
        after ``options.acceptable_iter`` acceptable iterations in a row."""
        if optimality <= self.options.acceptable_tol and self._max_squared_distance(point) <= self.lifted.eps:
            self.acceptable = (it, iteration)
            self.acceptable_run += 1
        else:
            self.acceptable_run = 0
        return self.acceptable_run >= self.options.acceptable_iter

    def _failed(self, it: _Iterate, status: SolveStatus, message: str, iterations: int) -> SolverOutcome:
        """The outcome of a run that stops without converging at ``it``: the last acceptable iterate, converged,
        where there was one."""
        if self.acceptable is None:
            return self._outcome(it, status, message, iterations)
        kept, at = self.acceptable
        reason = message.removeprefix("interior point stopped: ")
        return self._outcome(
            kept,
            SolveStatus.ACCEPTABLE,
            f"interior point converged to the acceptable level: ended at iteration {at}, the last with an "
            f"optimality error below {self.options.acceptable_tol:g}, after {reason} at iteration {iterations}",
            iterations,
        )

    def _line_search(
        self,
        it: _Iterate,
        point: _Point,
        mu: float,
        tau: float,
        system: ReducedSystem,
        step: _Step,
        filter_: _Filter,
        theta_min: float,
    ) -> tuple[_Iterate, _Point] | None:
        """The filter line search with second-order corrections; the accepted (iterate, point) or None."""
        o = self.options
        theta, phi = self._theta(it, point), self._phi(it, point, mu)
        gaps = it.gaps
        slope = lifted_kernels.barrier_slope(
            point.gradient,
            step.z,
            step.w,
            gaps.lower_gap,
            gaps.upper_gap,
            self.bound - it.state.w,
            self.has_lower,
            self.has_upper,
            mu,
        )
        if self.rows.shape[0]:
            slope += mu * float(np.sum((self.rows @ step.z) / it.slack))
        alpha_max = self._max_primal(it, step, tau)
        alpha_dual = self._max_dual(it, step, tau)
        alpha_min = o.gamma_theta
        if slope < 0.0:
            alpha_min = min(alpha_min, o.gamma_phi * theta / -slope)
            if theta <= theta_min:
                alpha_min = min(alpha_min, o.delta_switch * theta**o.s_theta / (-slope) ** o.s_phi)
        alpha_min *= o.alpha_min_factor
        alpha = alpha_max
        first = True
        while alpha >= alpha_min:
            trial = self._moved(it, step, alpha)
            trial_point = self._evaluate(trial.z)
            kind = self._acceptable(trial, trial_point, mu, theta, phi, slope, alpha, filter_, theta_min)
            if kind is not None:
                trial = self._with_duals(trial, it, step, alpha, alpha_dual)
            elif first and self._theta(trial, trial_point) >= theta:
                corrected = self._second_order(
                    it, point, mu, tau, system, step, alpha, trial, trial_point, theta, phi, slope, filter_, theta_min
                )
                if corrected is not None:
                    trial, trial_point, kind = corrected
            first = False
            if kind is not None:
                if kind == "h":
                    filter_.add((1.0 - o.gamma_theta) * theta, phi - o.gamma_phi * theta)
                return trial, trial_point
            alpha *= 0.5
        return None

    def _acceptable(
        self,
        trial: _Iterate,
        trial_point: _Point,
        mu: float,
        theta: float,
        phi: float,
        slope: float,
        alpha: float,
        filter_: _Filter,
        theta_min: float,
    ) -> str | None:
        """ "f" (an Armijo step on the barrier function), "h" (a step that reduces either measure) or None."""
        o = self.options
        trial_theta, trial_phi = self._theta(trial, trial_point), self._phi(trial, trial_point, mu)
        if not math.isfinite(trial_phi) or filter_.blocks(trial_theta, trial_phi):
            return None
        switching = slope < 0.0 and alpha * (-slope) ** o.s_phi > o.delta_switch * theta**o.s_theta
        if theta <= theta_min and switching:
            return "f" if trial_phi <= phi + o.eta_phi * alpha * slope else None
        if trial_theta <= (1.0 - o.gamma_theta) * theta or trial_phi <= phi - o.gamma_phi * theta:
            return "h"
        return None

    def _second_order(
        self,
        it: _Iterate,
        point: _Point,
        mu: float,
        tau: float,
        system: ReducedSystem,
        step: _Step,
        alpha: float,
        trial: _Iterate,
        trial_point: _Point,
        theta: float,
        phi: float,
        slope: float,
        filter_: _Filter,
        theta_min: float,
    ) -> tuple[_Iterate, _Point, str] | None:
        """Up to ``max_soc`` second-order corrections of a rejected first trial; (iterate, point, kind) or None."""
        o = self.options
        hand_soc, ball_soc = self._residuals(it, point)
        previous = theta
        for _ in range(o.max_soc):
            trial_hand, trial_ball = self._residuals(trial, trial_point)
            hand_soc, ball_soc = alpha * hand_soc + trial_hand, alpha * ball_soc + trial_ball
            corrected = self._direction(it, point, mu, system, hand_soc, ball_soc)
            alpha_soc = self._max_primal(it, corrected, tau)
            trial = self._moved(it, corrected, alpha_soc)
            trial_point = self._evaluate(trial.z)
            kind = self._acceptable(trial, trial_point, mu, theta, phi, slope, alpha, filter_, theta_min)
            if kind is not None:
                return (
                    self._with_duals(trial, it, corrected, alpha_soc, self._max_dual(it, corrected, tau)),
                    trial_point,
                    kind,
                )
            trial_theta = self._theta(trial, trial_point)
            if trial_theta > o.kappa_soc * previous:
                return None
            previous, alpha = trial_theta, alpha_soc
        return None

    def _moved(self, it: _Iterate, step: _Step, alpha: float) -> _Iterate:
        """A trial point: z, the offsets and the slacks moved by ``alpha`` along the step, the multipliers still
        those of ``it`` (what the acceptance test reads is primal); :meth:`_with_duals` moves them where the
        trial is accepted."""
        z, state = it.z + alpha * step.z, it.state
        moved = LiftedState(
            state.sigma + alpha * step.sigma,
            state.w + alpha * step.w,
            state.y,
            state.eta,
            state.v,
            state.z_lower,
            state.z_upper,
        )
        return _Iterate(z, moved, it.nu, *self._gaps(z))

    def _with_duals(self, trial: _Iterate, it: _Iterate, step: _Step, alpha: float, alpha_dual: float) -> _Iterate:
        """The accepted trial of :meth:`_moved` with the multipliers moved too: y and eta by ``alpha``, the bound
        multipliers by ``alpha_dual``."""
        state, moved = it.state, trial.state
        moved = LiftedState(
            moved.sigma,
            moved.w,
            state.y + alpha * step.y,
            state.eta + alpha * step.eta,
            state.v + alpha_dual * step.v,
            state.z_lower + alpha_dual * step.z_lower,
            state.z_upper + alpha_dual * step.z_upper,
        )
        return trial._replace(state=moved, nu=it.nu + alpha_dual * step.nu)

    def _safeguard(self, it: _Iterate, mu: float) -> _Iterate:
        """The iterate with each bound multiplier within a factor kappa_sigma of its primal-dual value mu / gap."""
        k = self.options.kappa_sigma
        gaps, slack = it.gaps, it.slack
        v, z_lower, z_upper = lifted_kernels.safeguard(
            it.state.v,
            self.bound - it.state.w,
            it.state.z_lower,
            gaps.lower_gap,
            it.state.z_upper,
            gaps.upper_gap,
            self.has_lower,
            self.has_upper,
            mu,
            k,
        )
        nu = np.clip(it.nu, mu / (k * slack), k * mu / slack) if slack.size else it.nu
        kept = it.state
        return _Iterate(it.z, LiftedState(kept.sigma, kept.w, kept.y, kept.eta, v, z_lower, z_upper), nu, gaps, slack)

    # ---------------------------------------------------------------- restoration

    def _restore(self, it: _Iterate, point: _Point, mu: float, filter_: _Filter) -> tuple[_Iterate, _Point] | None:
        """Levenberg-Marquardt steps in z on ``1/2 sum_j dist(x_j, tube)^2 - mu sum log(gaps)`` (the tube shrunk
        by ``restoration_shrink``; the barrier keeps z inside the bounds and sampled limits), the offsets set to
        the hand's offsets clipped into the tube, until the point is acceptable to the filter; (iterate, point)
        or None.

        The multipliers restart from their central values: ``v = eta = mu / (b - w)``,
        ``y = 2 eta sigma`` (stationarity in sigma), bound duals ``mu / gap``.
        """
        lifted, o = self.lifted, self.options
        radius = o.restoration_shrink * np.sqrt(self.bound)
        z, damping = it.z.copy(), 1e-3
        current = point
        value = self._restoration_value(z, current, radius, mu)
        for _ in range(o.max_restoration):
            candidate = self._restored_iterate(z, current, radius, mu)
            if not filter_.blocks(self._theta(candidate, current), self._phi(candidate, current, mu)):
                return candidate, current
            offsets = current.hand - lifted.path
            distance = np.sqrt(np.einsum("ta,ta->t", offsets, offsets))
            outside = distance > radius
            excess = np.where(outside, 1.0 - radius / np.maximum(distance, 1e-300), 0.0)[:, None] * offsets
            masked = current.jacobian * outside[:, None, None]
            gaps, slack = self._gaps(z)
            lower_gap, upper_gap = gaps.lower_gap, gaps.upper_gap
            normal = lifted.pull_back(np.einsum("tai,taj->tij", masked, masked))
            _add_to_diagonal(
                normal,
                np.where(self.has_lower, mu / lower_gap**2, 0.0) + np.where(self.has_upper, mu / upper_gap**2, 0.0),
            )
            gradient = (
                lifted.jacobian_transpose(current.jacobian, excess)
                - np.where(self.has_lower, mu / lower_gap, 0.0)
                + np.where(self.has_upper, mu / upper_gap, 0.0)
            )
            if self.rows.shape[0]:
                normal += self.rows.T @ ((mu / slack**2)[:, None] * self.rows)
                gradient += self.rows.T @ (mu / slack)
            while True:
                matrix = normal + damping * (np.trace(normal) / normal.shape[0] + 1e-12) * np.eye(normal.shape[0])
                factor, info = dpotrf(matrix, lower=1, clean=0)
                if info != 0:
                    return None
                dz = -lifted_kernels.cholesky_solve(factor, gradient)
                alpha = lifted_kernels.primal_fraction(
                    np.ones(0), np.zeros(0), lower_gap, upper_gap, dz, self.has_lower, self.has_upper, o.tau_min
                )
                if self.rows.shape[0]:
                    alpha = min(alpha, _fraction_to_boundary(slack, -(self.rows @ dz), o.tau_min))
                trial = z + alpha * dz
                trial_point = self._evaluate(trial)
                trial_value = self._restoration_value(trial, trial_point, radius, mu)
                if trial_value < value:
                    z, current, value, damping = trial, trial_point, trial_value, max(damping / 10.0, 1e-9)
                    break
                damping *= 10.0
                if damping > 1e10:
                    return None
        return None

    def _restoration_value(self, z: np.ndarray, point: _Point, radius: float, mu: float) -> float:
        """The restoration's objective: half the summed squared distances beyond the shrunk tube, less the
        barrier of the bounds and limits."""
        offsets = point.hand - self.lifted.path
        distance = np.sqrt(np.einsum("ta,ta->t", offsets, offsets))
        gaps, slack = self._gaps(z)
        logs = lifted_kernels.barrier_logs(np.ones(0), gaps.lower_gap, gaps.upper_gap, self.has_lower, self.has_upper)
        if slack.size:
            logs += float(np.sum(np.log(slack))) if np.all(slack > 0.0) else -np.inf
        return 0.5 * float(np.sum(np.maximum(distance - radius, 0.0) ** 2)) - mu * logs

    def _restored_iterate(self, z: np.ndarray, point: _Point, radius: float, mu: float) -> _Iterate:
        offsets = point.hand - self.lifted.path
        distance = np.sqrt(np.einsum("ta,ta->t", offsets, offsets))
        sigma = offsets * np.minimum(1.0, radius / np.maximum(distance, 1e-300))[:, None]
        w = np.einsum("ta,ta->t", sigma, sigma)
        v = mu / (self.bound - w)
        gaps, slack = self._gaps(z)
        state = LiftedState(
            sigma,
            w,
            2.0 * v[:, None] * sigma,
            v.copy(),
            v,
            np.where(self.has_lower, mu / gaps.lower_gap, 0.0),
            np.where(self.has_upper, mu / gaps.upper_gap, 0.0),
        )
        return _Iterate(z, state, mu / slack if slack.size else np.zeros(0), gaps, slack)

    def _max_squared_distance(self, point: _Point) -> float:
        """The largest ``||x_j - p_j||^2`` over the instants, cm^2."""
        offsets = point.hand - self.lifted.path
        return float(np.max(np.einsum("ta,ta->t", offsets, offsets)))

    def _max_distance(self, point: _Point) -> float:
        return float(np.sqrt(self._max_squared_distance(point)))

    def _outcome(self, it: _Iterate, status: SolveStatus, message: str, iterations: int) -> SolverOutcome:
        z = np.clip(it.z, self.lifted.lower, self.lifted.upper)  # within the relaxation of the bounds
        return SolverOutcome(z, status, message, iterations, self.evaluations)


def _dense_cholesky(matrix: np.ndarray) -> np.ndarray | None:
    """The lower Cholesky factor of a symmetric (N, N) matrix (LAPACK dpotrf; the upper triangle left as it
    was), None where the matrix is not positive definite."""
    factor, info = dpotrf(matrix, lower=1, clean=0, overwrite_a=0)
    return factor if info == 0 and np.isfinite(factor[-1, -1]) else None


def _band_cholesky(band: np.ndarray) -> np.ndarray | None:
    """The lower band Cholesky factor (width, N) of a symmetric band matrix in lower band storage (LAPACK
    dpbtrf), None where the matrix is not positive definite."""
    factor, info = dpbtrf(band, lower=1, overwrite_ab=0)
    return factor if info == 0 and np.isfinite(factor[0, -1]) else None


def _add_to_diagonal(matrix: np.ndarray, values: np.ndarray | float) -> None:
    """``matrix[i, i] += values[i]`` in place, for a square matrix (through a strided view of its diagonal)."""
    diagonal = np.einsum("ii->i", matrix)
    diagonal += values


def _barrier_error(error: tuple[float, float, float, float], mu: float) -> float:
    """The optimality error of the barrier problem for ``mu``, from :meth:`_Solver._error`'s parts."""
    others, smallest, largest, s_comp = error
    return max(others, max(0.0, largest - mu, mu - smallest) / s_comp)


def _fraction_to_boundary(values: np.ndarray, steps: np.ndarray, tau: float) -> float:
    """The largest alpha in (0, 1] with ``values + alpha steps >= (1 - tau) values`` (values > 0)."""
    falling = steps < 0.0
    if not np.any(falling):
        return 1.0
    return float(min(1.0, np.min(-tau * values[falling] / steps[falling])))
