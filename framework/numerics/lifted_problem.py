"""The motion problem lifted for the interior point: hand offsets from the path become variables.

With ``s_j = x_j(z) - p_j`` a variable per instant (cm), the path constraints
``||x_j - p_j||^2 <= eps`` become the equalities ``x_j(z) - p_j - s_j = 0``
(Jacobian ``[J_j Phi_j, -I]``) and the convex balls ``||s_j||^2 <= eps``. This
module gives what :mod:`motionpred.framework.numerics.interior_point` needs of
the problem, on plain arrays: postures from z, hand positions and Jacobians,
the hand Hessian contracted with multipliers, the objective (scaled) with its
Hessian, and the chain rule between joint space and z.

The kinematics are the compiled DH kernels
(:mod:`motionpred.framework.numerics.dh_numba`) for a model with a DH table,
and the model's own ``fk_jacobian``/``fk_hessian`` otherwise (a URDF model).
The objective terms with a constant Hessian (quadratic terms: displacement,
jerk, ...) are evaluated from their value, gradient and Hessian at one point,
exactly; the others (inconsistency, discomfort, ...) through
``problem.objective`` at every point.
"""

from __future__ import annotations

import numpy as np
from motionpred.framework.kinematics.dh import DHTable
from motionpred.framework.numerics import banded, lifted_kernels
from motionpred.framework.numerics.dh_numba import CompiledDHKinematics
from motionpred.framework.problem import MotionProblem

#: The accepted values of :class:`LiftedProblem`'s ``factorization``.
FACTORIZATIONS = ("auto", "dense", "banded")
#: From this many design variables a Hessian that couples no joints is applied by its m x m blocks; below it one
#: BLAS matrix-vector product is the faster (84 variables: 1.9 against 2.6 us, 168: 4.4 against 2.9 us; timeit,
#: one BLAS thread).
BLOCKS_FROM = 128


class _ModelKinematics:
    """The numpy model's kinematics, where no compiled kernel applies (the postures stand in for the axes)."""

    def __init__(self, model) -> None:
        self.model = model

    def hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hand, jacobian = self.model.fk_jacobian(q)
        return hand, jacobian, q

    def contracted_hessians(self, q: np.ndarray, jacobian: np.ndarray, weights: np.ndarray) -> np.ndarray:
        return self.model.fk_hessian(q, weights)


class LiftedProblem:
    """A :class:`MotionProblem` as arrays for the lifted interior point.

    Parameters
    ----------
    problem : MotionProblem
    objective_scale : float
        The objective (value, gradient, Hessian) is multiplied by it.
    compiled : bool
        Use the compiled DH kernels where the model has a DH table (default);
        False: the model's numpy kinematics.
    factorization : {"auto", "dense", "banded"}
        How the interior point factors its reduced matrix: "auto" (default) banded
        where the band is narrow enough to be the faster
        (:data:`motionpred.framework.numerics.banded.BAND_FRACTION`), dense otherwise;
        "dense" always; "banded" always, the band as wide as the problem needs (up to the whole matrix).

    Attributes
    ----------
    basis : ndarray, shape (T, m)
        Position basis of the parameterization (``q(t_j) = offset_j + basis_j Z^T``).
    offset : ndarray, shape (T, n)
    path : ndarray, shape (T, 3)
        Path points, cm.
    eps : float
        Squared tube radius, cm^2.
    lower, upper : ndarray, shape (N,)
        Bounds on z (infinite where none).
    limit_rows, limit_bound : ndarray, shapes (L, N), (L,)
        Sampled joint limits ``limit_rows @ z <= limit_bound`` (L = 0 when the bounds suffice).
    layout : BandLayout or None
        The band that holds the reduced matrix (:mod:`motionpred.framework.numerics.banded`), None where the
        interior point factors it dense.
    """

    def __init__(
        self, problem: MotionProblem, objective_scale: float = 1.0, compiled: bool = True, factorization: str = "auto"
    ) -> None:
        if factorization not in FACTORIZATIONS:
            raise ValueError(f"factorization must be one of {', '.join(FACTORIZATIONS)}, not {factorization!r}")
        self.problem = problem
        self.scale = float(objective_scale)
        maps = problem.maps
        self.n_joints, self.n_free = maps.n_joints, maps.n_free
        self.n_design, self.n_time = problem.n_design, problem.n_time
        self.basis = np.ascontiguousarray(maps.basis[0])
        self.offset = np.ascontiguousarray(maps.offset[0])
        self.path = np.asarray(problem.context.path, dtype=float)
        self.eps = float(problem.eps)
        self.lower, self.upper = np.asarray(maps.lower, dtype=float), np.asarray(maps.upper, dtype=float)
        self.limit_rows, self.limit_bound = problem.limit_constraints()
        table = getattr(problem.model, "table", None)
        self.compiled = bool(compiled and isinstance(table, DHTable))
        self.kinematics = (
            CompiledDHKinematics(table) if isinstance(table, DHTable) and compiled else _ModelKinematics(problem.model)
        )
        self._prismatic = np.ascontiguousarray(table.prismatic if isinstance(table, DHTable) else [], dtype=np.bool_)
        # products of basis entries per instant, (T, m * m), for pulling joint-space matrices back to z
        self._basis_pairs = np.einsum("tk,th->tkh", self.basis, self.basis).reshape(self.n_time, -1)
        active = [term for term in problem.objectives if term.minimized]
        self._constant = [term for term in active if term.constant_hessian]
        self._varying = [term for term in active if not term.constant_hessian]
        self.quadratic = not self._varying
        self._anchor: tuple[np.ndarray, float, np.ndarray, np.ndarray] | None = None
        self._anchor_blocks: np.ndarray | None = None  # the anchor's Hessian by joint where it couples no joints
        self._hessian_band: np.ndarray | None = None
        self.layout = self._band_layout(problem.maps.z0, factorization)

    def _band_layout(self, z0: np.ndarray, factorization: str) -> banded.BandLayout | None:
        """The band layout, None for the dense factorization: the basis's band widened to the coupling of the
        objective Hessian (at z0) and of the sampled limits."""
        force = {"auto": None, "dense": False, "banded": True}[factorization]
        if force is False or banded.band_layout(self.basis, self.n_joints, 0, force) is None:
            return None
        coupling = banded.coefficient_bandwidth(self.objective_hessian(z0), self.n_joints, self.n_free)
        if self.limit_rows.shape[0]:
            rows = self.limit_rows != 0.0
            coupling = max(
                coupling,
                banded.coefficient_bandwidth((rows.T.astype(float) @ rows), self.n_joints, self.n_free),
            )
        return banded.band_layout(self.basis, self.n_joints, coupling, force)

    # ---------------------------------------------------------------- kinematics

    def postures(self, z: np.ndarray) -> np.ndarray:
        """q at the instants, shape (T, n)."""
        return lifted_kernels.postures(self.offset, self.basis, np.ascontiguousarray(z, dtype=np.float64))

    def hand_jacobians(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hand positions (T, 3) cm, joint-space Jacobians (T, 3, n) and what :meth:`contracted_hessians` needs
        of the same point (the joint axes, or the postures for a numpy model) at z."""
        return self.kinematics.hand_jacobians(self.postures(z))

    def contracted_hessians(self, chain: np.ndarray, jacobian: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``sum_a w_ja d2 x_ja / dq dq``, shape (T, n, n), for weights (T, 3), from the chain and Jacobians
        that :meth:`hand_jacobians` gave at the point."""
        return self.kinematics.contracted_hessians(chain, jacobian, weights)

    # ---------------------------------------------------------------- chain rule to z

    def jacobian_transpose(self, jacobian: np.ndarray, values: np.ndarray) -> np.ndarray:
        """``sum_j (J_j Phi_j)^T v_j``, shape (N,), for joint-space Jacobians (T, 3, n) and v (T, 3)."""
        return lifted_kernels.jacobian_transpose(jacobian, np.ascontiguousarray(values), self.basis)

    def jacobian_times(self, jacobian: np.ndarray, step: np.ndarray) -> np.ndarray:
        """``J_j Phi_j dz`` at every instant, shape (T, 3), for a step dz (N,)."""
        return lifted_kernels.jacobian_times(jacobian, np.ascontiguousarray(step), self.basis)

    def joint_matrices(
        self,
        chain: np.ndarray,
        jacobian: np.ndarray,
        weights: np.ndarray | None,
        sigma: np.ndarray,
        scalar: np.ndarray,
        outer: np.ndarray,
    ) -> np.ndarray:
        """``C_j + scalar_j J_j^T J_j + outer_j (J_j^T sigma_j)(J_j^T sigma_j)^T``, shape (T, n, n), with C_j the
        hand Hessian contracted with ``weights`` (T, 3) (:meth:`contracted_hessians`), or zero where ``weights`` is
        None, from the chain and Jacobians (T, 3, n) that :meth:`hand_jacobians` gave at the point. The compiled
        DH kernels contract the Hessian in the same pass."""
        sigma = np.ascontiguousarray(sigma)
        if self.compiled:
            weights = np.zeros((self.n_time, 3)) if weights is None else np.ascontiguousarray(weights)
            return lifted_kernels.joint_matrices(None, self._prismatic, chain, weights, jacobian, sigma, scalar, outer)
        curvature = (
            np.zeros((self.n_time, self.n_joints, self.n_joints))
            if weights is None
            else self.contracted_hessians(chain, jacobian, weights)
        )
        unread = np.zeros((0, 0, 3))
        return lifted_kernels.joint_matrices(
            curvature, self._prismatic, unread, np.zeros((0, 3)), jacobian, sigma, scalar, outer
        )

    def pull_back(self, matrices: np.ndarray) -> np.ndarray:
        """``sum_j Phi_j^T M_j Phi_j``, shape (N, N), for joint-space matrices M (T, n, n).

        Entry ((i, k), (l, h)) is ``sum_j M_j[i, l] basis[j, k] basis[j, h]``: one
        matrix product of the (n n, T) and (T, m m) arrays, then a transpose.
        """
        n, m = self.n_joints, self.n_free
        flat = matrices.reshape(self.n_time, n * n).T @ self._basis_pairs  # (n n, m m)
        return flat.reshape(n, n, m, m).transpose(0, 2, 1, 3).reshape(n * m, n * m)

    def pull_back_band(self, matrices: np.ndarray) -> np.ndarray:
        """:meth:`pull_back` in the band storage of :attr:`layout`, shape (width, N)."""
        layout = self.layout
        assert layout is not None, "called only where the problem has a band layout"
        return banded.pull_back_band(matrices, self.basis, layout.first, layout.count, layout.width)

    def to_band(self, matrix: np.ndarray) -> tuple[np.ndarray, float]:
        """A symmetric (N, N) matrix in the band storage of :attr:`layout`, shape (width, N), and the largest
        ``|entry|`` the band leaves out (0 where it holds the matrix)."""
        layout = self.layout
        assert layout is not None, "called only where the problem has a band layout"
        return banded.gather_band(matrix, layout.order, layout.width)

    # ---------------------------------------------------------------- objective

    def _anchored(self, z: np.ndarray) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
        """The constant-Hessian terms' point, value, gradient (N,) and Hessian (N, N), unscaled, taken at the first
        z asked for."""
        if self._anchor is None:
            value, gradient = self.problem.objective(z, self._constant)
            hessian = self.problem.objective_hessian(z, self._constant)
            self._anchor = (z.copy(), value, gradient, hessian)
            self._anchor_blocks = _joint_blocks(hessian, self.n_joints, self.n_free)
        return self._anchor

    def _quadratic_part(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        """The constant-Hessian terms' value and gradient (N,) at z, unscaled: exact from the anchor's (the
        Hessian times the step by joint where it couples no joints, as joint displacement and jerk, and z has
        :data:`BLOCKS_FROM` entries or more: n products of m x m blocks instead of one of N x N)."""
        anchor, value, gradient, hessian = self._anchored(z)
        step = z - anchor
        blocks = self._anchor_blocks
        if blocks is None or step.shape[0] < BLOCKS_FROM:
            curvature = hessian @ step
        else:
            curvature = (blocks @ step.reshape(blocks.shape[0], -1, 1)).ravel()
        return value + gradient @ step + 0.5 * step @ curvature, gradient + curvature

    def objective(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        """Scaled objective value and gradient (N,) at z."""
        if self.quadratic:
            value, gradient = self._quadratic_part(z)
        else:
            value, gradient = self.problem.objective(z, self._varying)
            if self._constant:
                fixed_value, fixed_gradient = self._quadratic_part(z)
                value, gradient = value + fixed_value, gradient + fixed_gradient
        if self.scale == 1.0:
            return value, gradient
        return self.scale * value, self.scale * gradient

    def objective_hessian(self, z: np.ndarray) -> np.ndarray:
        """Scaled objective Hessian (N, N) at z (exact for quadratic terms, the problem's otherwise)."""
        if self.quadratic:
            return self.scale * self._anchored(z)[3]
        hessian = self.problem.objective_hessian(z)  # the constant terms' part pulled back once, as the anchor's
        hessian *= self.scale
        return hessian

    def objective_hessian_band(self, z: np.ndarray) -> np.ndarray | None:
        """:meth:`objective_hessian` in the band storage of :attr:`layout` (width, N), a new array; None where
        the Hessian at z has entries outside the band (then only the dense factorization holds it)."""
        if self.quadratic:
            if self._hessian_band is None:
                self._hessian_band, _ = self.to_band(self.objective_hessian(z))
            return self._hessian_band.copy(order="F")
        band, outside = self.to_band(self.objective_hessian(z))
        return band if outside == 0.0 else None


def _joint_blocks(matrix: np.ndarray, n_joints: int, n_free: int) -> np.ndarray | None:
    """The diagonal blocks (n, m, m) of a matrix (N, N) in the joint-major order of z, where every entry outside
    them is zero; None otherwise."""
    joints = np.arange(n_joints)
    by_joint = matrix.reshape(n_joints, n_free, n_joints, n_free)
    blocks = np.ascontiguousarray(by_joint[joints, :, joints, :])
    outside = by_joint.copy()
    outside[joints, :, joints, :] = 0.0
    return None if outside.any() else blocks
