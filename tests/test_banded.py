"""The banded factorization of the interior point's reduced matrix against the dense one.

References: the dense pull-back (one matrix product in numpy) permuted by
numpy indexing, ``numpy.linalg.solve`` on the full matrix, and the interior
point's dense path (LAPACK dpotrf) on the same iterate and problem.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from interior_iterates import random_interior_iterate
from motionpred.framework.numerics import banded
from motionpred.framework.numerics.interior_point import InteriorPointOptions, _Solver, interior_point
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.problem import MotionProblem
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.testing import composed_config
from scipy.linalg.lapack import dpbtrf

SEED = ("+experiment=seed_21dof_sqp",)


@lru_cache(maxsize=None)
def built(overrides: tuple[str, ...]) -> MotionProblem:
    config = composed_config(list(overrides))
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def permuted(matrix: np.ndarray, order: np.ndarray) -> np.ndarray:
    return matrix[np.ix_(order, order)]


def test_layout_is_chosen_by_size_and_only_for_local_bases() -> None:
    """Cubic B-splines couple 4 coefficients: a band of 4 x 21 rows; at 8 coefficients (4 free) that is the
    whole matrix (dense), at 12 half of it (dense, the crossover), at 20 (16 free) a quarter (banded);
    poly6's basis is global (dense)."""
    assert LiftedProblem(built(SEED)).layout is None
    assert LiftedProblem(built((*SEED, "trajectory.n_coeffs=12"))).layout is None  # half the matrix: dense
    layout = LiftedProblem(built((*SEED, "trajectory.n_coeffs=20"))).layout
    assert layout is not None and layout.width == 4 * 21
    np.testing.assert_array_equal(layout.order[:3], [0, 16, 32])  # coefficient 0 of joints 0, 1, 2
    assert LiftedProblem(built((*SEED, "trajectory.n_coeffs=20")), factorization="dense").layout is None
    assert LiftedProblem(built(("+experiment=seed_poly6",))).layout is None
    with pytest.raises(ValueError, match="factorization must be one of auto, dense, banded"):
        LiftedProblem(built(SEED), factorization="sparse")


def test_banded_pull_back_holds_the_dense_pull_back_permuted() -> None:
    lifted = LiftedProblem(built((*SEED, "trajectory.n_coeffs=20")))
    layout = lifted.layout
    rng = np.random.default_rng(5)
    matrices = rng.normal(size=(lifted.n_time, lifted.n_joints, lifted.n_joints))
    matrices = matrices + matrices.transpose(0, 2, 1)
    reference = permuted(lifted.pull_back(matrices.copy()), layout.order)
    band = lifted.pull_back_band(matrices)
    assert band.shape == (layout.width, lifted.n_design) and band.flags.f_contiguous
    rows, columns = np.tril_indices(lifted.n_design)
    inside = rows - columns < layout.width
    np.testing.assert_allclose(
        band[rows[inside] - columns[inside], columns[inside]],
        reference[rows, columns][inside],
        rtol=0,
        atol=1e-12 * np.abs(reference).max(),
    )
    assert np.abs(reference[rows, columns][~inside]).max() == 0.0  # nothing outside the band
    gathered, outside = lifted.to_band(lifted.pull_back(matrices))
    np.testing.assert_array_equal(gathered, band * 0.0 + gathered)  # same shape
    np.testing.assert_allclose(gathered, band, rtol=0, atol=1e-12 * np.abs(reference).max())
    assert outside == 0.0
    _, outside = lifted.to_band(np.ones((lifted.n_design, lifted.n_design)))
    assert outside == 1.0


def test_band_cholesky_solve_equals_numpy_solve() -> None:
    rng = np.random.default_rng(2)
    size, width = 30, 7
    factor = np.tril(rng.normal(size=(size, size))) * (np.subtract.outer(np.arange(size), np.arange(size)) < width)
    matrix = factor @ factor.T + size * np.eye(size)
    order = rng.permutation(size).astype(np.int64)
    matrix_z = np.empty_like(matrix)
    matrix_z[np.ix_(order, order)] = matrix  # in z's order: permuting it by order gives the band matrix
    band = np.array([np.concatenate([np.diagonal(matrix, -d), np.zeros(d)]) for d in range(width)], order="F")
    cholesky, info = dpbtrf(band, lower=1)
    assert info == 0
    rhs = rng.normal(size=size)
    np.testing.assert_allclose(
        banded.band_cholesky_solve(cholesky, order, rhs), np.linalg.solve(matrix_z, rhs), rtol=1e-12, atol=0
    )


def sampled_limits(lifted: LiftedProblem) -> tuple[np.ndarray, np.ndarray]:
    """Upper limits on every joint's position at every instant, ``q_i(t_j) <= q_i(t_j at z0) + 1`` (rad), as rows
    on z (a B-spline's own sampled limits would look the same; its maps bound the coefficients instead)."""
    rows = np.zeros((lifted.n_time * lifted.n_joints, lifted.n_design))
    for t in range(lifted.n_time):
        for i in range(lifted.n_joints):
            rows[t * lifted.n_joints + i, i * lifted.n_free : (i + 1) * lifted.n_free] = lifted.basis[t]
    keep = np.abs(rows).sum(axis=1) > 0.0  # the instants whose postures are fixed have none
    rows = rows[keep]
    return rows, rows @ lifted.problem.maps.z0 + 1.0


@pytest.mark.parametrize(
    ("overrides", "limits"),
    [
        ((*SEED, "trajectory.n_coeffs=20"), False),
        (("+experiment=natural",), False),
        ((*SEED, "trajectory.n_coeffs=20"), True),
    ],
    ids=["20 coefficients", "natural", "sampled limits"],
)
def test_banded_newton_step_equals_the_dense_one(overrides: tuple[str, ...], limits: bool) -> None:
    """At an interior iterate with random multipliers (on the seed's objective the curvature is indefinite, so the
    inertia correction runs), the two
    factorizations give the same delta and the same step (natural: a non-quadratic objective, whose
    Hessian goes to the band at every iteration)."""
    problem = built(overrides)
    steps = {}
    for factorization in ("dense", "banded"):
        lifted = LiftedProblem(problem, 0.5, factorization=factorization)
        if limits:
            lifted.limit_rows, lifted.limit_bound = sampled_limits(lifted)
        solver = _Solver(lifted, InteriorPointOptions())
        it = random_interior_iterate(solver, problem.maps.z0)
        point = solver._evaluate(it.z)
        system = solver._factor(it, point, 0.05)
        if factorization == "dense":
            assert system.order is None
        else:
            assert system.order.size == problem.n_design
        hand_residual, ball_residual = solver._residuals(it, point)
        steps[factorization] = (system.delta, solver._direction(it, point, 0.05, system, hand_residual, ball_residual))
    (delta, dense), (band_delta, band) = steps["dense"], steps["banded"]
    assert band_delta == delta
    assert delta > 0.0 or overrides[0] == "+experiment=natural"  # the natural objective's curvature needs none here
    for name in ("z", "sigma", "w", "y", "eta", "v", "z_lower", "z_upper"):
        reference = getattr(dense, name)
        np.testing.assert_allclose(getattr(band, name), reference, rtol=0, atol=1e-9 * np.abs(reference).max())


def test_a_hessian_outside_the_band_falls_back_to_the_dense_factorization(monkeypatch) -> None:
    problem = built((*SEED, "trajectory.n_coeffs=20"))
    lifted = LiftedProblem(problem)
    monkeypatch.setattr(lifted, "objective_hessian_band", lambda z: None)
    solver = _Solver(lifted, InteriorPointOptions())
    it = solver._start(problem.maps.z0)
    system = solver._factor(it, solver._evaluate(it.z), 0.1)
    assert system.order is None and system.factor.shape == (problem.n_design, problem.n_design)


@pytest.mark.parametrize(
    "overrides", [(*SEED, "trajectory.n_coeffs=20"), ("+experiment=natural",)], ids=["20 coefficients", "natural"]
)
def test_banded_and_dense_solves_reach_the_same_point(overrides: tuple[str, ...]) -> None:
    problem = built(overrides)
    dense = interior_point(LiftedProblem(problem, factorization="dense"), problem.maps.z0)
    band = interior_point(LiftedProblem(problem, factorization="banded"), problem.maps.z0)
    assert dense.converged and band.converged and band.iterations == dense.iterations
    np.testing.assert_allclose(band.z, dense.z, rtol=0, atol=1e-8)
    assert problem.max_distance(band.z) ** 2 <= problem.eps * (1 + 1e-4)
