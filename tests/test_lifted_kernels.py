"""The lifted interior point's small kernels against numpy: the same formulas written with numpy's operations.

Each compares to numpy's elementwise operations and reductions; maxima and minima are exact, so those
compare to the bit, sums to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest
from interior_iterates import random_interior_iterate
from motionpred.framework.numerics import lifted_kernels
from motionpred.framework.numerics.interior_point import InteriorPointOptions, _Solver
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.testing import small_problem


def bounds(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A point z (n,) inside random bounds, about a third of them infinite, and which are finite."""
    z = rng.normal(size=n)
    lower = np.where(rng.random(n) < 0.3, -np.inf, z - rng.uniform(0.1, 2.0, n))
    upper = np.where(rng.random(n) < 0.3, np.inf, z + rng.uniform(0.1, 2.0, n))
    return z, lower, upper, np.isfinite(lower), np.isfinite(upper)


def test_bound_gaps_and_the_barrier_diagonal_are_numpy_s() -> None:
    rng = np.random.default_rng(3)
    z, lower, upper, has_lower, has_upper = bounds(rng, 40)
    lower_gap, upper_gap = lifted_kernels.bound_gaps(z, lower, upper, has_lower, has_upper)
    np.testing.assert_array_equal(lower_gap, np.where(has_lower, z - lower, 1.0))
    np.testing.assert_array_equal(upper_gap, np.where(has_upper, upper - z, 1.0))
    z_lower, z_upper = rng.random(40) * has_lower, rng.random(40) * has_upper
    diagonal = lifted_kernels.bound_barrier_diagonal(z_lower, z_upper, lower_gap, upper_gap, has_lower, has_upper)
    np.testing.assert_array_equal(diagonal, np.where(has_lower, z_lower / lower_gap, 0.0) + z_upper / upper_gap)


def test_safeguard_clips_each_multiplier_as_numpy_clips() -> None:
    rng = np.random.default_rng(5)
    z, lower, upper, has_lower, has_upper = bounds(rng, 30)
    lower_gap, upper_gap = np.where(has_lower, z - lower, 1.0), np.where(has_upper, upper - z, 1.0)
    ball_gap = rng.uniform(1e-3, 1.0, 12)
    mu, kappa = 0.01, 10.0
    # multipliers spread over decades, so that both ends of the interval clip some of them
    v, z_lower, z_upper = (10.0 ** rng.uniform(-5, 2, size) for size in (12, 30, 30))
    clipped = lifted_kernels.safeguard(
        v, ball_gap, z_lower, lower_gap, z_upper, upper_gap, has_lower, has_upper, mu, kappa
    )

    def reference(values: np.ndarray, gap: np.ndarray) -> np.ndarray:
        return np.clip(values, mu / (kappa * gap), kappa * mu / gap)

    np.testing.assert_array_equal(clipped[0], reference(v, ball_gap))
    np.testing.assert_array_equal(clipped[1], np.where(has_lower, reference(z_lower, lower_gap), 0.0))
    np.testing.assert_array_equal(clipped[2], np.where(has_upper, reference(z_upper, upper_gap), 0.0))
    assert 0 < np.count_nonzero(clipped[0] != v) < v.size  # some clipped, some kept


def test_fractions_to_the_boundary_are_the_smallest_ratio() -> None:
    rng = np.random.default_rng(7)
    z, lower, upper, has_lower, has_upper = bounds(rng, 25)
    lower_gap, upper_gap = np.where(has_lower, z - lower, 1.0), np.where(has_upper, upper - z, 1.0)
    ball_gap, dw, dz = rng.uniform(0.1, 1.0, 9), rng.normal(size=9), 3.0 * rng.normal(size=25)
    tau = 0.99
    ratios = np.concatenate(
        [
            -tau * ball_gap[dw > 0] / -dw[dw > 0],
            -tau * lower_gap[has_lower & (dz < 0)] / dz[has_lower & (dz < 0)],
            -tau * upper_gap[has_upper & (dz > 0)] / -dz[has_upper & (dz > 0)],
        ]
    )
    alpha = lifted_kernels.primal_fraction(ball_gap, dw, lower_gap, upper_gap, dz, has_lower, has_upper, tau)
    assert alpha == min(1.0, ratios.min()) < 1.0
    assert (
        lifted_kernels.primal_fraction(ball_gap, 0 * dw, lower_gap, upper_gap, 0 * dz, has_lower, has_upper, tau) == 1
    )


def test_optimality_parts_are_numpy_s_maxima_and_sums() -> None:
    problem = small_problem(seed=None)
    solver = _Solver(LiftedProblem(problem), InteriorPointOptions())
    it = random_interior_iterate(solver, problem.maps.z0)
    point = solver._evaluate(it.z)
    state, gaps = it.state, it.gaps
    extra = np.random.default_rng(9).normal(size=it.z.shape)
    parts = lifted_kernels.optimality_parts(point.linearization, extra, point.hand, problem.context.path, state, gaps)
    basis = solver.lifted.basis
    explicit = np.einsum("tan,tk->tank", point.jacobian, basis).reshape(*point.jacobian.shape[:2], -1)
    dual_z = point.gradient + extra + np.einsum("tan,ta->n", explicit, state.y)
    dual_z = dual_z - np.where(gaps.has_lower, state.z_lower, 0.0) + np.where(gaps.has_upper, state.z_upper, 0.0)
    dual_rest = max(np.abs(-state.y + 2.0 * state.eta[:, None] * state.sigma).max(), np.abs(state.v - state.eta).max())
    assert parts.dual == pytest.approx(max(np.abs(dual_z).max(), dual_rest), rel=1e-12)
    offsets = np.abs(point.hand - problem.context.path - state.sigma).max()
    balls = np.abs(np.sum(state.sigma**2, axis=1) - state.w).max()
    assert parts.primal == max(offsets, balls)
    # the products at the finite bounds, lower then upper for each z, then the balls'
    bound_products = np.column_stack([state.z_lower * gaps.lower_gap, state.z_upper * gaps.upper_gap])
    finite = np.column_stack([gaps.has_lower, gaps.has_upper])
    expected = np.concatenate([bound_products[finite], state.v * (gaps.bound - state.w)])
    np.testing.assert_array_equal(parts.products, expected)
    assert parts.bound_count == expected.size
    bound_sum = state.z_lower[gaps.has_lower].sum() + state.z_upper[gaps.has_upper].sum() + state.v.sum()
    assert parts.bound_sum == pytest.approx(bound_sum, rel=1e-12)
    multipliers = np.abs(state.y).sum() + np.abs(state.eta).sum() + bound_sum
    assert parts.multipliers == pytest.approx(multipliers, rel=1e-12)
    assert parts.multiplier_count == 4 * state.w.size + expected.size


def test_the_python_callable_cholesky_solve_solves() -> None:
    rng = np.random.default_rng(13)
    root = rng.normal(size=(9, 9))
    matrix = root @ root.T + 9.0 * np.eye(9)
    factor = np.asfortranarray(np.linalg.cholesky(matrix))
    rhs = rng.normal(size=9)
    np.testing.assert_allclose(lifted_kernels.cholesky_solve(factor, rhs), np.linalg.solve(matrix, rhs), rtol=1e-12)


@pytest.mark.parametrize("compiled", [True, False])
def test_joint_matrices_add_the_contracted_hand_hessian_to_the_gauss_newton_terms(compiled: bool) -> None:
    """``C_j + s_j J^T J + o_j u u^T`` with u = J^T sigma and C_j the numpy model's hand Hessian (``fk_hessian``)
    contracted with the weights: in one pass from the DH chain's joint axes (compiled) or from the numpy model's
    Hessian; zero curvature where no weights are given."""
    problem = small_problem(n_time=7, eps=1e-2, seed=None)
    lifted = LiftedProblem(problem, compiled=compiled)
    rng = np.random.default_rng(11)
    z = problem.maps.z0 + 0.05 * rng.standard_normal(problem.n_design)
    _, jacobian, chain = lifted.hand_jacobians(z)
    count = problem.n_time
    weights, sigma = rng.normal(size=(count, 3)), rng.normal(size=(count, 3))
    scalar, outer = rng.random(count), rng.random(count)
    u = np.einsum("tai,ta->ti", jacobian, sigma)
    gauss_newton = scalar[:, None, None] * np.einsum("tai,taj->tij", jacobian, jacobian) + outer[:, None, None] * (
        u[:, :, None] * u[:, None, :]
    )
    hessian = problem.model.fk_hessian(lifted.postures(z), weights)
    np.testing.assert_allclose(
        lifted.joint_matrices(chain, jacobian, weights, sigma, scalar, outer), hessian + gauss_newton, atol=1e-6
    )
    np.testing.assert_allclose(
        lifted.joint_matrices(chain, jacobian, None, sigma, scalar, outer), gauss_newton, rtol=1e-13, atol=1e-12
    )
