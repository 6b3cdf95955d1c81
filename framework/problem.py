"""The motion problem: objectives and constraints as functions of the design vector z."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from motionpred.framework.model import KinematicModel
from motionpred.framework.objective import MotionContext, Objective, SampleGradient, SampleInequalities, Samples
from motionpred.framework.trajectory import TrajectoryMaps


@dataclass
class MotionProblem:
    """Find z minimizing ``sum_k w_k f_k(samples(z))`` subject to the path and the joint limits.

    Constraints: ``||x(q(t_j)) - p_j||^2 - eps <= 0`` at every constrained instant
    (``context.constrained``; every instant unless the path is ``free``) (cm^2), the
    bounds ``maps.lower <= z <= maps.upper`` and, when ``maps.sampled_limits``,
    ``lower <= q(t_j) <= upper`` as linear inequalities, and the rows ``c_r <= 0`` of the terms imposed as
    constraints (:attr:`Objective.as_constraint`, e.g. the arm's clearances; :meth:`term_constraints`).

    Attributes
    ----------
    model : KinematicModel
    maps : TrajectoryMaps
    context : MotionContext
    objectives : list of Objective
    eps : float
        Tolerance on the squared hand-to-path distance, cm^2.
    """

    model: KinematicModel
    maps: TrajectoryMaps
    context: MotionContext
    objectives: list[Objective]
    eps: float
    _last: tuple[np.ndarray, Samples] | None = field(default=None, init=False, repr=False)
    _constant_hessians: dict[tuple, np.ndarray] = field(default_factory=dict, init=False, repr=False)
    #: Per lagged term (:attr:`Objective.hessian_every` > 1): its requests so far and its last pulled-back Hessian.
    _lagged_hessians: dict[tuple, tuple[int, np.ndarray]] = field(default_factory=dict, init=False, repr=False)
    #: Per number of orders K: the products of basis entries (T K K, m m) that :meth:`_pulled_back_blocks` takes.
    _block_basis_pairs: dict[int, np.ndarray] = field(default_factory=dict, init=False, repr=False)
    #: The outer products of each order's basis (4, T, m m) that :meth:`_pulled_back_separable` takes.
    _basis_pairs: np.ndarray | None = field(default=None, init=False, repr=False)
    _limits: tuple[np.ndarray, np.ndarray] | None = field(default=None, init=False, repr=False)

    @property
    def n_design(self) -> int:
        return self.maps.n_design

    @property
    def n_time(self) -> int:
        return int(self.context.times.shape[0])

    def samples(self, z: np.ndarray) -> Samples:
        """The trajectory, hand positions and Jacobians at the instants for design vector z.

        The hand and its Jacobians are computed where a term or constraint first asks for them. The last result
        is kept, since solvers ask for the objective and the constraints at the same point one after the other.
        """
        last = self._last
        if last is not None and last[0].shape == np.shape(z) and bool((last[0] == z).all()):
            return last[1]
        samples = Samples(
            q=self.maps.sample_all(z), hand=None, jacobian=None, context=self.context, kinematics=self.model.fk_jacobian
        )
        self._last = (np.array(z, copy=True), samples)
        return samples

    def objective(self, z: np.ndarray, terms: list[Objective] | None = None) -> tuple[float, np.ndarray]:
        """Weighted sum of the terms (default: the problem's objectives) and its gradient, shape (N,)."""
        return self.objective_at(self.samples(z), terms)

    def objective_at(self, samples: Samples, terms: list[Objective] | None = None) -> tuple[float, np.ndarray]:
        """As :meth:`objective`, for samples already computed."""
        total = 0.0
        grads: np.ndarray | None = None
        for term in self.objectives if terms is None else terms:
            if not term.minimized:
                continue
            value, grad = term.evaluate(samples)
            total += term.weight * value
            weighted = term.weight * self._sample_gradient(samples, grad)
            if grads is None:
                grads = weighted
            else:
                grads += weighted
        return total, self.maps.pull_back(np.zeros_like(samples.q) if grads is None else grads)

    def objective_hessian(self, z: np.ndarray, terms: list[Objective] | None = None) -> np.ndarray:
        """The (Gauss-Newton) Hessian of the weighted objective in z, shape (N, N).

        Terms give their second derivatives in sample space (:meth:`Objective.hessian`);
        sample-separable curvature pulls back to one (m, m) block per joint and
        hand curvature to ``J_z^T h J_z``. A term that gives none is differentiated
        by central differences of its gradient in z. The terms with a constant
        Hessian (:attr:`Objective.constant_hessian`) are pulled back once per
        problem and kept; a term with :attr:`Objective.hessian_every` = k > 1 at its
        1st, (k+1)-th, (2k+1)-th ... request, its last Hessian reused in between.
        """
        samples = self.samples(z)
        active = [term for term in (self.objectives if terms is None else terms) if term.minimized]
        constant = [term for term in active if term.constant_hessian]
        lagged = [term for term in active if not term.constant_hessian and term.hessian_every > 1]
        varying = [term for term in active if not term.constant_hessian and term.hessian_every <= 1]
        total: np.ndarray | None = None
        if constant:
            key = tuple((id(term), term.weight) for term in constant)
            if key not in self._constant_hessians:
                self._constant_hessians[key] = self._pulled_back_hessian(z, samples, constant)
            total = self._constant_hessians[key].copy()
        if varying or total is None:
            total = self._pulled_back_hessian(z, samples, varying, total)
        for term in lagged:
            total += self._lagged_hessian(z, samples, term)
        return total

    def _lagged_hessian(self, z: np.ndarray, samples: Samples, term: Objective) -> np.ndarray:
        """The weighted Hessian (N, N) of a term with ``hessian_every`` = k > 1: computed at every k-th request,
        the last one otherwise."""
        key = (id(term), term.weight)
        requests, kept = self._lagged_hessians.get(key, (0, None))
        if kept is None or requests % term.hessian_every == 0:
            kept = self._pulled_back_hessian(z, samples, [term])
        self._lagged_hessians[key] = (requests + 1, kept)
        return kept

    def _pulled_back_hessian(
        self, z: np.ndarray, samples: Samples, terms: list[Objective], total: np.ndarray | None = None
    ) -> np.ndarray:
        """The weighted terms' Hessian in z, shape (N, N) (see :meth:`objective_hessian`), added to ``total``
        (N, N) where given (and returned), to zeros otherwise."""
        n, m = self.maps.n_joints, self.maps.n_free
        blocks = np.zeros((n, m, m))
        hand: np.ndarray | None = None
        if total is None:
            total = np.zeros((self.n_design, self.n_design))
        for term in terms:
            curvature = term.hessian(samples)
            if curvature is None:
                total += term.weight * self._finite_difference_hessian(z, term)
                continue
            blocks += term.weight * self._pulled_back_separable(curvature.q, term.constant_hessian)
            if curvature.hand is not None:
                hand = term.weight * curvature.hand if hand is None else hand + term.weight * curvature.hand
            if curvature.gauss_newton is not None:
                total += term.weight * self._gauss_newton(curvature.gauss_newton, curvature.gauss_newton_mix)
            if curvature.blocks is not None:
                total += term.weight * self._pulled_back_blocks(curvature.blocks)
        joints = np.arange(n)
        total.reshape(n, m, n, m)[joints, :, joints, :] += blocks
        if hand is not None and np.any(hand):
            jz = self.hand_jacobian_z(samples) * np.sqrt(np.maximum(hand, 0.0))[:, None, None]
            flat = jz.reshape(-1, self.n_design)
            total += flat.T @ flat
        return total

    def _pulled_back_separable(self, curvature: np.ndarray, once: bool) -> np.ndarray:
        """``sum_k sum_j c[k, j, i] b_kj b_kj^T`` per joint i, shape (n, m, m), for sample-separable curvature
        c (4, T, n) of :class:`SampleHessian`, b_kj the k-th order basis at instant j (m,).

        A Hessian pulled back ``once`` per problem (a constant one) is summed by ``einsum``, as the optima quoted
        for the quadratic objectives were computed; one pulled back at every iteration by a matrix product with
        the basis's outer products (4, T, m m, kept) for each order whose curvature is not zero, several times
        faster and equal to it to rounding.
        """
        if once:
            return np.einsum("ktm,kti,ktp->imp", self.maps.basis, curvature, self.maps.basis)
        m = self.maps.n_free
        if self._basis_pairs is None:
            basis = self.maps.basis
            self._basis_pairs = (basis[:, :, :, None] * basis[:, :, None, :]).reshape(basis.shape[0], -1, m * m)
        blocks = np.zeros((curvature.shape[2], m * m))
        for order, values in enumerate(curvature):
            if values.any():
                blocks += values.T @ self._basis_pairs[order]
        return blocks.reshape(-1, m, m)

    def _pulled_back_blocks(self, blocks: np.ndarray) -> np.ndarray:
        """``sum_j B_j^T H_j B_j`` (N, N) for per-instant blocks (T, K, n, K, n) of :class:`SampleHessian`, B_j the
        samples' (K orders) basis at instant j (joint i's samples depend on its own m coefficients only).

        Entry ((i, a), (p, b)) is ``sum_j sum_k,l H_j[k, i, l, p] basis[k, j, a] basis[l, j, b]``: one matrix
        product of the (T K K, n n) blocks and the (T K K, m m) products of basis entries, then a transpose.
        """
        count, orders, n = blocks.shape[:3]
        m = self.maps.n_free
        pairs = self._block_basis_pairs.get(orders)
        if pairs is None:
            basis = self.maps.basis[:orders]
            pairs = np.einsum("kta,lth->tklah", basis, basis).reshape(count * orders * orders, m * m)
            self._block_basis_pairs[orders] = pairs
        flat = blocks.transpose(0, 1, 3, 2, 4).reshape(count * orders * orders, n * n)
        return (flat.T @ pairs).reshape(n, n, m, m).transpose(0, 2, 1, 3).reshape(self.n_design, self.n_design)

    def _gauss_newton(self, residuals: np.ndarray, mix: np.ndarray | None) -> np.ndarray:
        """``J^T J`` (N, N) for residual Jacobians in sample space (T, r, 4, n), mixed over instants by ``mix`` (R, T)."""
        orders = residuals.shape[2]
        jz = np.einsum("trki,ktm->trim", residuals, self.maps.basis[:orders]).reshape(
            self.n_time, residuals.shape[1], self.n_design
        )
        if mix is not None:
            jz = np.einsum("kt,trn->krn", mix, jz)
        flat = jz.reshape(-1, self.n_design)
        return flat.T @ flat

    def hand_jacobian_z(self, samples: Samples) -> np.ndarray:
        """d x(t_j) / d z, shape (T, 3, N)."""
        basis = self.maps.basis[0]
        return (samples.jacobian[:, :, :, None] * basis[:, None, None, :]).reshape(self.n_time, 3, self.n_design)

    def _finite_difference_hessian(self, z: np.ndarray, term: Objective) -> np.ndarray:
        step = 1e-6 * (1.0 + np.abs(z))
        columns = []
        for index in range(self.n_design):
            shift = np.zeros(self.n_design)
            shift[index] = step[index]
            columns.append(
                (self.objective(z + shift, [term])[1] - self.objective(z - shift, [term])[1]) / (2 * step[index])
            )
        self.samples(z)
        hessian = np.array(columns) / term.weight
        return 0.5 * (hessian + hessian.T)

    def term_values(self, z: np.ndarray) -> dict[str, float]:
        """Each objective's unweighted value at z, by name."""
        samples = self.samples(z)
        return {term.plugin_name: term.evaluate(samples)[0] for term in self.objectives}

    def distance_constraints(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Path constraints ``c_j = ||x_j - p_j||^2 - eps`` (C,) and their Jacobian (C, N), at the C constrained
        instants (C = T unless the path is ``free``)."""
        return self.distance_constraints_at(self.samples(z))

    def distance_constraints_at(self, samples: Samples) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`distance_constraints`, for samples already computed."""
        rows = self.context.path_rows
        gap = samples.hand[rows] - self.context.path[rows]
        values = np.einsum("tk,tk->t", gap, gap) - self.eps
        per_joint = 2.0 * np.einsum("tk,tkn->tn", gap, samples.jacobian[rows])
        jac = (per_joint[:, :, None] * self.maps.basis[0][rows][:, None, :]).reshape(len(values), -1)
        return values, jac

    @property
    def constraint_terms(self) -> list[Objective]:
        """The terms imposed as inequality constraints (:attr:`Objective.as_constraint`), not minimized."""
        return [term for term in self.objectives if term.as_constraint]

    def term_constraints(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The constraint terms' rows ``c_r <= 0`` (C,) and their Jacobian in z (C, N); C = 0 without such terms."""
        rows = self.term_inequalities(self.samples(z))
        if rows is None:
            return np.zeros(0), np.zeros((0, self.n_design))
        basis = self.maps.basis[0][rows.instant]  # (C, m)
        return rows.values, (rows.gradient[:, :, None] * basis[:, None, :]).reshape(len(rows.values), -1)

    def term_inequalities(self, samples: Samples, curvature: bool = False) -> SampleInequalities | None:
        """The rows of every constraint term at the samples, stacked (``curvature`` True: with their curvature);
        None without such terms."""
        parts = [term.inequalities(samples, curvature) for term in self.constraint_terms]
        if not parts:
            return None
        return SampleInequalities(
            values=np.concatenate([part.values for part in parts]),
            instant=np.concatenate([part.instant for part in parts]),
            gradient=np.concatenate([part.gradient for part in parts]),
            curvature=np.concatenate([part.curvature for part in parts]) if curvature else None,
        )

    def limit_constraints(self) -> tuple[np.ndarray, np.ndarray]:
        """Sampled joint limits as ``A z <= b``: A (2 T n, N), b (2 T n,); empty when bounds suffice. Built once
        per problem and shared, read-only."""
        if self._limits is None:
            self._limits = self._sampled_limits()
            for array in self._limits:
                array.setflags(write=False)
        return self._limits

    def _sampled_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`limit_constraints`, built."""
        if not self.maps.sampled_limits:
            return np.zeros((0, self.n_design)), np.zeros(0)
        n, m = self.maps.n_joints, self.maps.n_free
        basis = self.maps.basis[0]
        rows: np.ndarray = np.zeros((self.n_time, n, n, m))
        rows[:, np.arange(n), np.arange(n), :] = basis[:, None, :]
        rows = rows.reshape(self.n_time * n, n * m)
        offset = self.maps.offset[0].reshape(-1)
        upper = np.tile(self.context.upper, self.n_time) - offset
        lower = offset - np.tile(self.context.lower, self.n_time)
        return np.vstack([rows, -rows]), np.concatenate([upper, lower])

    def max_distance(self, z: np.ndarray) -> float:
        """Largest hand-to-path distance at the constrained instants, cm."""
        rows = self.context.path_rows
        gap = self.samples(z).hand[rows] - self.context.path[rows]
        return float(np.sqrt(np.max(np.einsum("tk,tk->t", gap, gap))))

    def max_violation(self, z: np.ndarray) -> float:
        """Largest violation of any constraint at z (cm^2 for the path, rad or cm for the limits, the terms' units for
        the constraint terms: cm for a clearance)."""
        values, _ = self.distance_constraints(z)
        worst = max(0.0, float(np.max(values)))
        worst = max(
            worst, float(np.max(self.maps.lower - z, initial=0.0)), float(np.max(z - self.maps.upper, initial=0.0))
        )
        a, b = self.limit_constraints()
        if a.shape[0]:
            worst = max(worst, float(np.max(a @ z - b)))
        if self.constraint_terms:
            worst = max(worst, float(np.max(self.term_constraints(z)[0], initial=0.0)))
        return worst

    def _sample_gradient(self, samples: Samples, grad: SampleGradient) -> np.ndarray:
        q_grad = grad.q
        if grad.hand is not None:
            q_grad = q_grad.copy()
            q_grad[0] += np.einsum("tk,tkn->tn", grad.hand, samples.jacobian)
        return q_grad
