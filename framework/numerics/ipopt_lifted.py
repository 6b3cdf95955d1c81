"""IPOPT itself (through cyipopt) on the lifted motion problem: the reference for the own interior point.

Variables ``x = (z, s)``: the design vector z (N,) and the hand offsets
``s_j`` from the path points (T, 3) cm, flattened instant by instant. Constraints
(:mod:`motionpred.framework.numerics.lifted_problem`), in this order::

    x_j(z) - p_j - s_j = 0        3 T rows, Jacobian [J_j Phi_j, -I]
    ||s_j||^2 <= eps              T rows, Jacobian 2 s_j^T
    A z <= b                      L rows (the sampled joint limits), Jacobian A
    c_r(q(t_r)) <= 0              C rows of the terms imposed as constraints (the arm's clearances),
                                  Jacobian dc_r/dq Phi_r
    lower <= z <= upper           IPOPT's variable bounds

The Hessian of the Lagrangian is exact for the kinematics:
``obj_factor H_f + sum_j Phi_j^T (sum_a y_ja d2 x_ja / dq^2) Phi_j`` in z (the
objective Hessian H_f is :meth:`LiftedProblem.objective_hessian`: exact for the
quadratic terms) and ``2 lambda_j I`` on s_j, passed as its lower triangle; the constraint terms add
``sum_r mu_r Phi_r^T K_r Phi_r`` with K_r the positive semidefinite part of their curvature that they give
(:class:`~motionpred.framework.objective.SampleInequalities`; for the clearances, their aggregate's own,
without the distances' second derivatives: IPOPT then converges on the exact constraints with an inexact
Hessian).

cyipopt is an optional dependency (``pip install 'motionpred[ipopt]'``);
:func:`require_cyipopt` checks that it imports.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.objective import SampleInequalities
from motionpred.framework.solver import Iteration, IterationCallback, SolverOutcome, SolveStatus

#: IPOPT's ApplicationReturnStatus codes (IpReturnCodes_inc.h) by value: the status names a result reports.
STATUS_NAMES = {
    0: "Solve_Succeeded",
    1: "Solved_To_Acceptable_Level",
    2: "Infeasible_Problem_Detected",
    3: "Search_Direction_Becomes_Too_Small",
    4: "Diverging_Iterates",
    5: "User_Requested_Stop",
    6: "Feasible_Point_Found",
    -1: "Maximum_Iterations_Exceeded",
    -2: "Restoration_Failed",
    -3: "Error_In_Step_Computation",
    -4: "Maximum_CpuTime_Exceeded",
    -5: "Maximum_WallTime_Exceeded",
    -10: "Not_Enough_Degrees_Of_Freedom",
    -11: "Invalid_Problem_Definition",
    -12: "Invalid_Option",
    -13: "Invalid_Number_Detected",
    -100: "Unrecoverable_Exception",
    -101: "NonIpopt_Exception_Thrown",
    -102: "Insufficient_Memory",
    -199: "Internal_Error",
}
#: IPOPT's return codes as statuses (any other: FAILED); Solve_Succeeded and Solved_To_Acceptable_Level converge.
STATUSES = {
    0: SolveStatus.CONVERGED,
    1: SolveStatus.ACCEPTABLE,
    -1: SolveStatus.MAXITER_REACHED,
    -2: SolveStatus.RESTORATION_FAILED,
    -4: SolveStatus.MAXITER_REACHED,
    -5: SolveStatus.MAXITER_REACHED,
}

INSTALL_HINT = (
    "pip install 'motionpred[ipopt]' (Linux x86_64, CPython 3.11-3.13: cyipopt-wheels, which bundles IPOPT); "
    "elsewhere install cyipopt with its own IPOPT, e.g. conda install -c conda-forge cyipopt"
)


def require_cyipopt(field: str = "solver") -> None:
    """Raise :class:`UserError` (one line naming ``field``, e.g. ``solver`` or ``strategy.fallback``, and how to install) where
    cyipopt does not import."""
    try:
        import cyipopt  # noqa: F401
    except ImportError:
        raise UserError(f"{field}=ipopt needs cyipopt, which is not installed: {INSTALL_HINT}") from None


class LiftedNLP:
    """The lifted problem in cyipopt's callback form (``objective``, ``gradient``, ``constraints``,
    ``jacobian``, ``jacobianstructure``, ``hessian``, ``hessianstructure``, ``intermediate``).

    The kinematics (hand positions, Jacobians and the chain the hand Hessian
    needs) are evaluated once per point and kept for the callbacks at the same x.

    Parameters
    ----------
    lifted : LiftedProblem

    Attributes
    ----------
    n_variables, n_constraints : int
        N + 3 T and 4 T + L + C.
    lower, upper : ndarray, shape (n_variables,)
        Variable bounds (infinite on s).
    constraint_lower, constraint_upper : ndarray, shape (n_constraints,)
    evaluations : int
        Kinematics evaluations (distinct points).
    iterations : int
        IPOPT's iteration count at its last intermediate callback.
    """

    def __init__(self, lifted: LiftedProblem, callback: IterationCallback | None = None) -> None:
        self.callback = callback
        self.lifted = lifted
        n_design, n_time, m = lifted.n_design, lifted.n_time, lifted.n_free
        limits = lifted.limit_rows.shape[0]
        problem = lifted.problem
        rows = problem.term_inequalities(problem.samples(problem.maps.z0))
        #: The instant of each row of the constraint terms (C,), the same at every point.
        self._term_instant = np.zeros(0, dtype=int) if rows is None else rows.instant
        terms = self._term_instant.size
        self.n_design, self.n_time = n_design, n_time
        self.n_variables = n_design + 3 * n_time
        self.n_constraints = 4 * n_time + limits + terms
        free = np.full(3 * n_time, np.inf)
        self.lower = np.concatenate([lifted.lower, -free])
        self.upper = np.concatenate([lifted.upper, free])
        self.constraint_lower = np.concatenate([np.zeros(3 * n_time), np.full(n_time + limits + terms, -np.inf)])
        self.constraint_upper = np.concatenate(
            [np.zeros(3 * n_time), np.full(n_time, lifted.eps), lifted.limit_bound, np.zeros(terms)]
        )
        # hand rows: entry (3 j + a, i m + k) = J[j, a, i] basis[j, k], for the coefficients k that instant j uses
        instant, coefficient = np.nonzero(lifted.basis)
        self._instant = np.repeat(instant, 3 * lifted.n_joints)
        self._axis = np.tile(np.repeat(np.arange(3), lifted.n_joints), instant.size)
        self._joint = np.tile(np.arange(lifted.n_joints), 3 * instant.size)
        self._coefficient = np.repeat(coefficient, 3 * lifted.n_joints)
        offsets = n_design + np.arange(3 * n_time)
        limit_row, limit_column = np.nonzero(lifted.limit_rows)
        self._limit_values = lifted.limit_rows[limit_row, limit_column]
        # term rows: entry (r, i m + k) = dc_r/dq_i basis[t_r, k], for the coefficients k that instant t_r uses
        term_row, term_coefficient = np.nonzero(lifted.basis[self._term_instant])
        self._term_row = np.repeat(term_row, lifted.n_joints)
        self._term_joint = np.tile(np.arange(lifted.n_joints), term_row.size)
        self._term_coefficient = np.repeat(term_coefficient, lifted.n_joints)
        self._jacobian_structure = (
            np.concatenate(
                [3 * self._instant + self._axis, np.arange(3 * n_time), 3 * n_time + np.arange(3 * n_time) // 3]
                + [4 * n_time + limit_row, 4 * n_time + limits + self._term_row]
            ),
            np.concatenate(
                [
                    self._joint * m + self._coefficient,
                    offsets,
                    offsets,
                    limit_column,
                    self._term_joint * m + self._term_coefficient,
                ]
            ),
        )
        self._tril = np.tril_indices(n_design)
        self._hessian_structure = (
            np.concatenate([self._tril[0], offsets]),
            np.concatenate([self._tril[1], offsets]),
        )
        self._key: bytes | None = None
        self._kinematics: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.evaluations = 0
        self.iterations = 0

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """z (N,) and s (T, 3) of x."""
        return x[: self.n_design], x[self.n_design :].reshape(self.n_time, 3)

    def _at(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hand (T, 3) cm, joint-space Jacobians (T, 3, n) and chain at x, evaluated once per point."""
        key = x.tobytes()
        if key != self._key or self._kinematics is None:
            self._kinematics = self.lifted.hand_jacobians(np.ascontiguousarray(x[: self.n_design]))
            self._key = key
            self.evaluations += 1
        return self._kinematics

    # ---------------------------------------------------------------- cyipopt's callbacks

    def objective(self, x: np.ndarray) -> float:
        return self.lifted.objective(np.ascontiguousarray(x[: self.n_design]))[0]

    def gradient(self, x: np.ndarray) -> np.ndarray:
        gradient = np.zeros(self.n_variables)
        gradient[: self.n_design] = self.lifted.objective(np.ascontiguousarray(x[: self.n_design]))[1]
        return gradient

    def constraints(self, x: np.ndarray) -> np.ndarray:
        z, offset = self.split(x)
        hand = self._at(x)[0]
        parts = [(hand - self.lifted.path - offset).ravel(), np.einsum("ta,ta->t", offset, offset)]
        if self._limit_values.size:
            parts.append(self.lifted.limit_rows @ z)
        if self._term_instant.size:
            parts.append(self._term_rows(x).values)
        return np.concatenate(parts)

    def _term_rows(self, x: np.ndarray, curvature: bool = False) -> SampleInequalities:
        """The constraint terms' rows at x (:meth:`MotionProblem.term_inequalities`)."""
        problem = self.lifted.problem
        rows = problem.term_inequalities(problem.samples(np.ascontiguousarray(x[: self.n_design])), curvature)
        assert rows is not None, "called only where the problem has constraint terms"
        return rows

    def jacobianstructure(self) -> tuple[np.ndarray, np.ndarray]:
        return self._jacobian_structure

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        jacobian = self._at(x)[1]
        hand = jacobian[self._instant, self._axis, self._joint] * self.lifted.basis[self._instant, self._coefficient]
        offset = self.split(x)[1]
        parts = [hand, -np.ones(3 * self.n_time), 2.0 * offset.ravel(), self._limit_values]
        if self._term_instant.size:
            gradient = self._term_rows(x).gradient
            basis = self.lifted.basis[self._term_instant[self._term_row], self._term_coefficient]
            parts.append(gradient[self._term_row, self._term_joint] * basis)
        return np.concatenate(parts)

    def hessianstructure(self) -> tuple[np.ndarray, np.ndarray]:
        return self._hessian_structure

    def hessian(self, x: np.ndarray, multipliers: np.ndarray, obj_factor: float) -> np.ndarray:
        hand, jacobian, chain = self._at(x)
        z = np.ascontiguousarray(x[: self.n_design])
        count = self.n_time
        hand_multipliers = np.ascontiguousarray(multipliers[: 3 * count].reshape(count, 3))
        curvature = self.lifted.contracted_hessians(chain, jacobian, hand_multipliers)
        if self._term_instant.size:
            rows = self._term_rows(x, curvature=True)
            assert rows.curvature is not None, "asked for"
            weights = multipliers[self.n_constraints - self._term_instant.size :]
            np.add.at(curvature, self._term_instant, weights[:, None, None] * rows.curvature)
        design = obj_factor * self.lifted.objective_hessian(z) + self.lifted.pull_back(curvature)
        ball = np.repeat(2.0 * multipliers[3 * count : 4 * count], 3)
        return np.concatenate([design[self._tril], ball])

    def intermediate(
        self,
        alg_mod: int,
        iter_count: int,
        obj_value: float,
        inf_pr: float,
        inf_du: float,
        mu: float,
        d_norm: float,
        *progress: float,
    ) -> bool:
        """IPOPT's per-iteration call: counts the iterations, and passes IPOPT's objective (unscaled), primal
        infeasibility ``inf_pr`` and step norm ``d_norm`` to the callback."""
        self.iterations = int(iter_count)
        if self.callback is not None:
            self.callback(
                Iteration(int(iter_count), float(obj_value) / self.lifted.scale, float(inf_pr), float(d_norm))
            )
        return True


def ipopt_lifted(
    lifted: LiftedProblem,
    z0: np.ndarray,
    tol: float = 1e-8,
    max_iter: int = 3000,
    options: Mapping[str, float | int | str] | None = None,
    callback: IterationCallback | None = None,
) -> SolverOutcome:
    """Minimize the lifted problem by IPOPT from ``z0`` (N,), the hand offsets starting at zero.

    IPOPT runs with its defaults but for ``tol``, ``max_iter``, the further IPOPT ``options`` given (by
    IPOPT's names, e.g. ``acceptable_tol``), the exact Hessian,
    no output (print level 0, no banner, no files) and ``bound_relax_factor`` 0:
    IPOPT relaxes each bound by that factor times ``max(1, |bound|)``, so its
    default 1e-8 moves the balls' bound eps = 1e-4 cm^2 (the seed's) by 1e-4 of
    itself, and a smaller eps by more; without it the hand ends within the tube.
    Against the default, on the seed example (objective scales 0.1, 1, 3) and 11 targets of
    ``sweep_targets`` (scales 0.1, 1): the same status on all 25 solves, at most
    18 iterations apart, the same optimum (within 0.003) on 24 and another local
    minimum on one.

    ``callback`` gets each iteration's IPOPT objective, ``inf_pr`` and ``d_norm``.

    Returns
    -------
    SolverOutcome
        ``z`` IPOPT's last point clipped into the bounds; ``status`` from IPOPT's return
        code (:data:`STATUSES`; its name, :data:`STATUS_NAMES`, in the message); converged for
        ``Solve_Succeeded`` and ``Solved_To_Acceptable_Level`` (the optimality
        error below IPOPT's ``acceptable_tol``, 1e-6, for 15 iterations in a row:
        the acceptable level of :mod:`motionpred.framework.numerics.interior_point`
        too, so that both count the same points as converged;
        :func:`motionpred.framework.solver.make_result` still requires the hand
        within the tube), not for any other;
        ``evaluations`` counts kinematics evaluations.
    """
    import cyipopt

    nlp = LiftedNLP(lifted, callback)
    solver = cyipopt.Problem(
        n=nlp.n_variables,
        m=nlp.n_constraints,
        problem_obj=nlp,
        lb=nlp.lower,
        ub=nlp.upper,
        cl=nlp.constraint_lower,
        cu=nlp.constraint_upper,
    )
    for name, value in (
        ("print_level", 0),
        ("sb", "yes"),
        ("tol", float(tol)),
        ("max_iter", int(max_iter)),
        ("hessian_approximation", "exact"),
        ("bound_relax_factor", 0.0),
        *(options or {}).items(),
    ):
        solver.add_option(name, value)
    start = np.concatenate([np.clip(z0, lifted.lower, lifted.upper), np.zeros(3 * lifted.n_time)])
    x, info = solver.solve(start)
    code = int(info["status"])
    status = STATUS_NAMES.get(code, f"status {code}")
    text = info["status_msg"].decode() if isinstance(info["status_msg"], bytes) else str(info["status_msg"])
    return SolverOutcome(
        z=np.clip(nlp.split(x)[0], lifted.lower, lifted.upper),
        status=STATUSES.get(code, SolveStatus.FAILED),
        message=f"IPOPT {status} after {nlp.iterations} iterations: {text}",
        iterations=nlp.iterations,
        evaluations=nlp.evaluations,
    )
