"""The lifted problem's objective where some terms have a constant Hessian and others do not (the natural one).

References: the problem's own sum of the terms at each point (``MotionProblem.objective``), central differences
of the gradient, the sample-separable pull-back written out with ``einsum``, and the model's ``fk_jacobian``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from motionpred.framework.numerics.interior_point import interior_point
from motionpred.framework.numerics.lifted_problem import LiftedProblem, _joint_blocks
from motionpred.framework.objective import Samples
from motionpred.framework.problem import MotionProblem
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.solve_strategy import StrategySettings
from motionpred.framework.testing import composed_config

NATURAL = ("+experiment=natural",)


@lru_cache(maxsize=None)
def built(overrides: tuple[str, ...]) -> MotionProblem:
    config = composed_config(list(overrides))
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def points(problem: MotionProblem, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(11)
    return [problem.maps.z0 + 0.05 * rng.standard_normal(problem.n_design) for _ in range(count)]


def test_jerk_is_anchored_and_inconsistency_evaluated_at_every_point() -> None:
    """Jerk (quadratic) is pulled back once, at the first point, inconsistency (piecewise quadratic) at each
    point; their sum, scaled, equals the problem's at points away from the first, with a Hessian that is the
    problem's and the derivative of the gradient."""
    problem = built(NATURAL)
    lifted = LiftedProblem(problem, objective_scale=0.3)
    assert not lifted.quadratic
    first, *others = points(problem, 4)
    lifted.objective(first)
    for z in others:
        value, gradient = lifted.objective(z)
        reference_value, reference_gradient = problem.objective(z)
        assert abs(value / (0.3 * reference_value) - 1) < 1e-12
        np.testing.assert_allclose(gradient, 0.3 * reference_gradient, rtol=1e-11, atol=1e-9)
        hessian = lifted.objective_hessian(z)
        np.testing.assert_allclose(hessian, 0.3 * problem.objective_hessian(z), rtol=1e-12, atol=1e-9)
    z = others[0]
    hessian = lifted.objective_hessian(z)
    step = 1e-7
    for index in (0, 17, 90, problem.n_design - 1):
        shift = np.zeros(problem.n_design)
        shift[index] = step
        column = (lifted.objective(z + shift)[1] - lifted.objective(z - shift)[1]) / (2 * step)
        np.testing.assert_allclose(hessian[:, index], column, rtol=1e-5, atol=1e-5 * np.abs(hessian).max())


def test_separable_curvature_pulled_back_per_iteration_equals_the_sum_over_samples() -> None:
    """The per-iteration pull-back (one matrix product) against ``sum_kj c_kji b_kj b_kj^T`` by einsum."""
    problem = built(NATURAL)
    curvature = np.random.default_rng(3).random(problem.maps.basis.shape[:2] + (problem.maps.n_joints,))
    basis = problem.maps.basis
    reference = np.einsum("ktm,kti,ktp->imp", basis, curvature, basis)
    np.testing.assert_allclose(problem._pulled_back_separable(curvature, once=False), reference, rtol=1e-13)


def test_samples_compute_the_hand_only_where_a_term_asks() -> None:
    """The natural objective's terms read the joint samples alone: no forward kinematics for them; the hand
    and its Jacobian, asked for, are the model's, computed once."""
    problem = built(NATURAL)
    z = points(problem, 1)[0]
    calls = []

    def kinematics(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        calls.append(q)
        return problem.model.fk_jacobian(q)

    samples = Samples(problem.maps.sample_all(z), None, None, problem.context, kinematics)
    value, _ = problem.objective_at(samples)
    assert value == problem.objective(z)[0] and not calls
    hand, jacobian = problem.model.fk_jacobian(problem.maps.sample(z))
    np.testing.assert_array_equal(samples.hand, hand)
    np.testing.assert_array_equal(samples.jacobian, jacobian)
    assert len(calls) == 1
    with pytest.raises(ValueError, match="the kinematics that give them"):
        Samples(samples.q, hand, None, problem.context)


def test_natural_objective_scale_reaches_the_optimum_of_scale_1_in_fewer_iterations() -> None:
    """``+experiment=natural`` solves its objective scaled by 0.1: the optimum of the unscaled solve (within 1e-8
    relative), the hand within the tube, in fewer iterations."""
    config = composed_config(list(NATURAL))
    assert StrategySettings.from_config(config).objective_scales == (0.1,)
    problem = built(NATURAL)
    plain, scaled = (interior_point(LiftedProblem(problem, scale), problem.maps.z0) for scale in (1.0, 0.1))
    assert plain.converged and scaled.converged
    assert problem.max_distance(scaled.z) ** 2 <= problem.eps * (1 + 1e-4)  # bounds relaxed by 1e-9
    value, reference = problem.objective(scaled.z)[0], problem.objective(plain.z)[0]
    assert abs(value / reference - 1) < 1e-8
    assert scaled.iterations < plain.iterations


def test_a_hessian_that_couples_no_joints_is_applied_by_joint() -> None:
    """Displacement's and jerk's Hessians couple no joints: the lifted problem keeps their m x m blocks and
    extrapolates with them, as the dense Hessian does; a matrix with an entry between two joints has no blocks."""
    for overrides in (("+experiment=seed_21dof_sqp", "trajectory.n_coeffs=20"), NATURAL):
        problem = built(overrides)
        lifted = LiftedProblem(problem)
        (z,) = points(problem, 1)
        lifted._quadratic_part(z)
        m = problem.maps.n_free
        assert lifted._anchor_blocks is not None and lifted._anchor_blocks.shape == (21, m, m)
        anchor, value, gradient, hessian = lifted._anchor
        step = z - anchor
        reference = (value + gradient @ step + 0.5 * step @ hessian @ step, gradient + hessian @ step)
        fixed_value, fixed_gradient = lifted._quadratic_part(z)
        assert abs(fixed_value / reference[0] - 1) < 1e-13
        np.testing.assert_allclose(fixed_gradient, reference[1], rtol=1e-13, atol=1e-12)
    coupled = np.eye(6)
    coupled[0, 5] = coupled[5, 0] = 0.5
    assert _joint_blocks(coupled, 2, 3) is None
    np.testing.assert_array_equal(_joint_blocks(np.eye(6), 2, 3), np.broadcast_to(np.eye(3), (2, 3, 3)))
