"""The lifted interior point: compiled kernels against numpy, the Newton step against finite differences, optima.

References are independent of the code under test: the numpy model's
``fk_jacobian``/``fk_hessian``, explicit design-space Jacobians built with
``einsum``, central differences of the Lagrangian's gradient, and the
Gauss-Newton SQP's optima (the plain numpy path).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from interior_iterates import random_interior_iterate
from motionpred.framework.config.loading import load_model
from motionpred.framework.numerics import numba_cache
from motionpred.framework.numerics.dh_numba import CompiledDHKinematics
from motionpred.framework.numerics.interior_point import InteriorPointOptions, _Solver, interior_point
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.numerics.optimizers import scipy_minimize
from motionpred.framework.problem import MotionProblem
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.solver import SolveStatus
from motionpred.framework.testing import composed_config, small_problem
from motionpred.plugins.solvers.gauss_newton import gauss_newton_sqp

#: At most this much above the plain path's optimum.
ABOVE = 1.01
SEED = ["+experiment=seed_21dof_sqp"]
#: Three targets of +experiment=sweep_targets where the Gauss-Newton SQP (the plain reference) converges from the
#: initial guess (on (20, -65, 25) it stops off the path).
TARGETS = [(20, -65, 0), (35, -65, 0), (35, -65, 25)]


@lru_cache(maxsize=None)
def built(overrides: tuple[str, ...]) -> MotionProblem:
    config = composed_config(list(overrides))
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def sweep(target: tuple[int, int, int]) -> tuple[str, ...]:
    return ("+experiment=sweep_targets", *(f"grid.{axis}={value}" for axis, value in zip("xyz", target)))


# ------------------------------------------------------------------ compiled kinematics


@pytest.mark.parametrize("name", ["santos21", "santos15"])
def test_compiled_kinematics_equal_the_numpy_model(name: str) -> None:
    model = load_model(name)
    rng = np.random.default_rng(7)
    q = rng.uniform(model.lower, model.upper, size=(40, model.dof))
    kernels = CompiledDHKinematics(model.table)
    hand, jacobian, axes = kernels.hand_jacobians(q)
    reference_hand, reference_jacobian = model.fk_jacobian(q)
    np.testing.assert_allclose(hand, reference_hand, rtol=0, atol=1e-10)
    np.testing.assert_allclose(jacobian, reference_jacobian, rtol=0, atol=1e-10)
    full = model.fk_hessian(q)  # (T, 3, n, n)
    for axis in range(3):  # unit weights pick out each coordinate's Hessian
        weights = np.zeros((len(q), 3))
        weights[:, axis] = 1.0
        np.testing.assert_allclose(
            kernels.contracted_hessians(axes, jacobian, weights), full[:, axis], rtol=0, atol=1e-10
        )
    weights = rng.normal(size=(len(q), 3))
    np.testing.assert_allclose(
        kernels.contracted_hessians(axes, jacobian, weights), model.fk_hessian(q, weights), rtol=0, atol=1e-10
    )


def test_lifted_chain_rule_matches_explicit_design_jacobians() -> None:
    problem = built(tuple(SEED))
    lifted = LiftedProblem(problem)
    rng = np.random.default_rng(3)
    z = problem.maps.z0 + 0.1 * rng.standard_normal(problem.n_design)
    np.testing.assert_allclose(lifted.postures(z), problem.maps.sample(z, 0), rtol=0, atol=1e-13)
    _, jacobian, _ = lifted.hand_jacobians(z)
    explicit = problem.hand_jacobian_z(problem.samples(z))  # (T, 3, N)
    values, step = rng.normal(size=(problem.n_time, 3)), rng.normal(size=problem.n_design)
    np.testing.assert_allclose(
        lifted.jacobian_transpose(jacobian, values), np.einsum("tan,ta->n", explicit, values), rtol=1e-12, atol=1e-10
    )
    np.testing.assert_allclose(lifted.jacobian_times(jacobian, step), explicit @ step, rtol=1e-12, atol=1e-10)
    matrices = rng.normal(size=(problem.n_time, problem.maps.n_joints, problem.maps.n_joints))
    per_joint = np.zeros((problem.n_time, problem.maps.n_joints, problem.n_design))
    for joint in range(problem.maps.n_joints):  # d q_joint(t_j) / d z
        per_joint[:, joint, joint * problem.maps.n_free : (joint + 1) * problem.maps.n_free] = problem.maps.basis[0]
    expected = np.einsum("tin,til,tlm->nm", per_joint, matrices, per_joint)
    np.testing.assert_allclose(lifted.pull_back(matrices), expected, rtol=1e-12, atol=1e-10)


# ------------------------------------------------------------------ the Newton step


def lagrangian_gradient(problem: MotionProblem, z: np.ndarray, y: np.ndarray, scale: float) -> np.ndarray:
    """``scale grad f(z) + sum_j (dx_j/dz)^T y_j`` from the numpy model (the plain path's own functions)."""
    samples = problem.samples(z)
    return scale * problem.objective(z)[1] + np.einsum("tan,ta->n", problem.hand_jacobian_z(samples), y)


def test_newton_step_solves_the_linearized_kkt_equations() -> None:
    """At an interior iterate the step meets every linearized equation, with the inertia correction delta added
    to every primal variable's Hessian (the multipliers' hand curvature makes it indefinite here). The z-row's
    Hessian of the Lagrangian is central differences of its gradient."""
    problem = built(tuple(SEED))
    scale, mu = 0.5, 0.05
    lifted = LiftedProblem(problem, scale)
    solver = _Solver(lifted, InteriorPointOptions())
    it = random_interior_iterate(solver, problem.maps.z0)
    point = solver._evaluate(it.z)
    system = solver._factor(it, point, mu)
    delta = system.delta
    assert delta > 0.0
    hand_residual, ball_residual = solver._residuals(it, point)
    step = solver._direction(it, point, mu, system, hand_residual, ball_residual)
    # constraints: J dz - d sigma = -c_hand and 2 sigma . d sigma - dw = -c_ball (offset unit 1 cm)
    explicit = problem.hand_jacobian_z(problem.samples(it.z))
    np.testing.assert_allclose(explicit @ step.z - step.sigma, -hand_residual, rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        2 * np.einsum("ta,ta->t", it.state.sigma, step.sigma) - step.w, -ball_residual, rtol=0, atol=1e-12
    )
    # z-row: grad L + H dz + J^T dy - d z_L + d z_U = 0, H by central differences of grad L
    h = 1e-6
    hessian = np.empty((problem.n_design, problem.n_design))
    for k in range(problem.n_design):
        shift = np.zeros(problem.n_design)
        shift[k] = h
        hessian[:, k] = (
            lagrangian_gradient(problem, it.z + shift, it.state.y, scale)
            - lagrangian_gradient(problem, it.z - shift, it.state.y, scale)
        ) / (2 * h)
    assert np.linalg.eigvalsh(hessian)[0] < 0.0
    row = (
        lagrangian_gradient(problem, it.z, it.state.y + step.y, scale)
        + hessian @ step.z
        + delta * step.z
        - (it.state.z_lower + step.z_lower)
        + (it.state.z_upper + step.z_upper)
    )
    assert np.abs(row).max() <= 1e-6 * np.abs(hessian @ step.z).max()
    # sigma-row: (2 eta + delta) d sigma - dy + 2 sigma d eta = y - 2 eta sigma; w-row: -d eta + delta dw + dv = eta - v
    sigma_row = -step.y + (2 * it.state.eta + delta)[:, None] * step.sigma + 2 * it.state.sigma * step.eta[:, None]
    np.testing.assert_allclose(sigma_row, it.state.y - 2 * it.state.eta[:, None] * it.state.sigma, rtol=0, atol=1e-8)
    np.testing.assert_allclose(-step.eta + delta * step.w + step.v, it.state.eta - it.state.v, rtol=0, atol=1e-8)
    # complementarity: (b - w) dv - v dw = mu - v (b - w)
    gap = solver.bound - it.state.w
    np.testing.assert_allclose(gap * step.v - it.state.v * step.w, mu - it.state.v * gap, rtol=0, atol=1e-10)


# ------------------------------------------------------------------ optima


@lru_cache(maxsize=None)
def plain_optimum(overrides: tuple[str, ...]) -> float:
    """The Gauss-Newton SQP's optimum (the plain numpy path), from the initial guess."""
    problem = built(overrides)
    outcome = gauss_newton_sqp(problem, problem.maps.z0, 1e-6, 1e-8, 1000)
    assert outcome.converged and problem.max_distance(outcome.z) ** 2 <= 1.01 * problem.eps
    return problem.objective(outcome.z)[0]


@pytest.mark.parametrize(
    "overrides",
    [tuple(SEED), *(sweep(target) for target in TARGETS)],
    ids=["seed", *(str(target) for target in TARGETS)],
)
def test_compiled_and_plain_paths_reach_the_same_optimum(overrides: tuple[str, ...]) -> None:
    """The interior point with compiled kinematics, with the model's numpy kinematics, and the Gauss-Newton SQP:
    eps met at every instant, and within 1 % of each other."""
    problem = built(overrides)
    compiled = interior_point(LiftedProblem(problem), problem.maps.z0)
    numpy_kinematics = interior_point(LiftedProblem(problem, compiled=False), problem.maps.z0)
    for outcome in (compiled, numpy_kinematics):
        assert outcome.converged, outcome.message
        assert problem.max_distance(outcome.z) ** 2 <= problem.eps * (1 + 1e-4)  # bounds relaxed by 1e-9
    value, numpy_value = problem.objective(compiled.z)[0], problem.objective(numpy_kinematics.z)[0]
    assert value == pytest.approx(numpy_value, rel=1e-6)
    assert value <= ABOVE * plain_optimum(overrides)


def test_seed_example_reaches_the_best_known_optimum_with_objective_scale_0_3() -> None:
    """With the objective scaled by 0.3 the barrier's path leads to the best optimum known (109.903), from the
    initial guess and from two perturbed starts."""
    problem = built(tuple(SEED))
    lifted = LiftedProblem(problem, 0.3)
    rng = np.random.default_rng(1)
    for start in [problem.maps.z0, *(problem.maps.z0 + 1e-4 * rng.standard_normal(problem.n_design) for _ in range(2))]:
        outcome = interior_point(lifted, start)
        assert outcome.converged, outcome.message
        assert problem.objective(outcome.z)[0] == pytest.approx(109.903, abs=5e-3)


def test_acceptable_iterations_in_a_row_end_the_run() -> None:
    """Three iterations in a row below acceptable_tol = 1e-2 (the hand in the tube) end the seed's run before tol
    is met, converged, on the path and at the optimum the run to tol reaches (within 1e-8)."""
    problem = built(tuple(SEED))
    reference = interior_point(LiftedProblem(problem), problem.maps.z0)
    assert reference.status is SolveStatus.CONVERGED
    options = InteriorPointOptions(acceptable_tol=1e-2, acceptable_iter=3)
    outcome = interior_point(LiftedProblem(problem), problem.maps.z0, options)
    assert outcome.status is SolveStatus.ACCEPTABLE and "for 3 iterations" in outcome.message, outcome.message
    assert outcome.converged and outcome.iterations < reference.iterations
    assert problem.max_distance(outcome.z) ** 2 <= problem.eps * (1 + 1e-4)
    assert problem.objective(outcome.z)[0] == pytest.approx(problem.objective(reference.z)[0], rel=1e-8)


def test_a_run_that_fails_after_an_acceptable_iterate_ends_there() -> None:
    """A run stopped by its iteration limit (40, where tol needs 46) after acceptable iterates (acceptable_tol =
    1e-2, never 1000 in a row) ends at the last one, converged, on the path, at a point SLSQP started there does
    not improve on by 0.01 %; without the acceptable level (acceptable_tol = 0) it ends not converged."""
    problem = built(tuple(SEED))
    options = InteriorPointOptions(max_iter=40, acceptable_tol=1e-2, acceptable_iter=1000)
    outcome = interior_point(LiftedProblem(problem), problem.maps.z0, options)
    assert outcome.converged and outcome.status is SolveStatus.ACCEPTABLE, outcome.message
    assert "after 40 iterations without convergence at iteration 40" in outcome.message
    assert problem.max_distance(outcome.z) ** 2 <= problem.eps * (1 + 1e-4)
    value = problem.objective(outcome.z)[0]
    rows, bound = problem.limit_constraints()
    limits = [lambda z: (rows @ z - bound, rows)] if rows.shape[0] else []
    polished = scipy_minimize(
        "SLSQP",
        problem.objective,
        outcome.z,
        problem.maps.lower,
        problem.maps.upper,
        [problem.distance_constraints, *limits],
        max_iter=200,
        ftol=1e-10,
    )
    assert problem.max_violation(polished.z) <= 1e-2 * problem.eps
    assert problem.objective(polished.z)[0] >= value * (1 - 1e-4)
    strict = InteriorPointOptions(max_iter=40, acceptable_tol=0.0)
    assert interior_point(LiftedProblem(problem), problem.maps.z0, strict).status is SolveStatus.MAXITER_REACHED


def test_a_line_search_the_filter_blocks_at_an_almost_feasible_point_goes_on_after_a_filter_reset() -> None:
    """On (48, -30, 35) the filter blocks every trial near the optimum (the hand 1e-12 cm from feasible, the error
    not yet at tol): without the reset a restoration left the optimum and failed; with it the run converges to
    tol without a restoration, on the path."""
    problem = built(sweep((48, -30, 35)))
    outcome = interior_point(LiftedProblem(problem), problem.maps.z0, InteriorPointOptions(max_iter=1000))
    assert outcome.status is SolveStatus.CONVERGED and "0 restorations" in outcome.message, outcome.message
    assert problem.max_distance(outcome.z) ** 2 <= problem.eps * (1 + 1e-4)


def test_a_path_the_trajectory_cannot_follow_stops_unconverged() -> None:
    """The polynomial (one free coefficient per joint) cannot keep the small arm's hand within 0.1 cm."""
    problem = small_problem(trajectory="poly6", n_time=21, eps=1e-2, seed=None)
    outcome = interior_point(LiftedProblem(problem), problem.maps.z0)
    assert not outcome.converged and outcome.status is SolveStatus.STALLED
    assert problem.max_distance(outcome.z) ** 2 > problem.eps
    a, b = problem.limit_constraints()
    assert np.all(a @ outcome.z - b <= 1e-8)  # the sampled limits hold throughout


def test_non_quadratic_objective_goes_through_the_problem() -> None:
    """Discomfort has no constant Hessian: the lifted problem evaluates it through problem.objective."""
    problem = built((*SEED, "objective=[discomfort]"))
    lifted = LiftedProblem(problem)
    assert not lifted.quadratic
    z = problem.maps.z0 + 0.01
    value, gradient = lifted.objective(z)
    reference_value, reference_gradient = problem.objective(z)
    assert value == reference_value
    np.testing.assert_array_equal(gradient, reference_gradient)
    outcome = interior_point(lifted, problem.maps.z0)
    assert outcome.converged, outcome.message
    assert problem.max_distance(outcome.z) ** 2 <= problem.eps * (1 + 1e-4)  # bounds relaxed by 1e-9


# ------------------------------------------------------------------ the compile cache


def test_cache_folder_is_the_user_cache_unless_numba_cache_dir_is_set(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert numba_cache.cache_folder() == tmp_path / "xdg" / "motionpred" / "numba"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert numba_cache.cache_folder() == tmp_path / "home" / ".cache" / "motionpred" / "numba"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "chosen"))
    assert numba_cache.cache_folder() == tmp_path / "chosen"


#: Solves the seed example with the interior point in a fresh process; prints numba's optimization level and
#: the optimum's design vector, to the last bit.
OPT_LEVEL_RUN = """
import numba
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
result = run(composed_config(["n_time=11"])).result
print(int(numba.config.OPT), result.iterations, [value.hex() for value in result.z])
"""


def run_at_opt_level(tmp_path: Path, level: str | None) -> tuple[int, int, list[str]]:
    """numba's level, the iterations and the optimum of :data:`OPT_LEVEL_RUN` with ``NUMBA_OPT=level`` (unset
    for None), compiled into a cache folder of its own."""
    environment = {key: value for key, value in os.environ.items() if key != "NUMBA_OPT"}
    environment["NUMBA_CACHE_DIR"] = str(tmp_path / f"cache-{level}")
    if level is not None:
        environment["NUMBA_OPT"] = level
    completed = subprocess.run(
        [sys.executable, "-c", OPT_LEVEL_RUN], capture_output=True, text=True, env=environment, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    opt, iterations, z = completed.stdout.strip().split("\n")[-1].split(" ", 2)
    return int(opt), int(iterations), ast.literal_eval(z)


@pytest.mark.slow
def test_the_kernels_compile_at_level_1_unless_numba_opt_is_set_with_the_same_optimum(tmp_path: Path) -> None:
    ours = run_at_opt_level(tmp_path, None)
    numba_default = run_at_opt_level(tmp_path, "3")
    assert ours[0] == int(numba_cache.KERNEL_OPT_LEVEL) == 1 and numba_default[0] == 3
    assert ours[1] == numba_default[1] > 5
    assert ours[2] == numba_default[2]  # the same design vector to the last bit


def test_a_model_without_a_dh_table_uses_its_own_kinematics() -> None:
    """The URDF model has no DH table: the lifted problem calls its fk_jacobian / fk_hessian."""
    problem = built(("model=urdf_example", "target=[30,-40,10]", "n_time=11"))
    lifted = LiftedProblem(problem)
    assert not lifted.compiled
    z = problem.maps.z0 + 0.01
    hand, jacobian, chain = lifted.hand_jacobians(z)
    reference_hand, reference_jacobian = problem.model.fk_jacobian(problem.maps.sample(z, 0))
    np.testing.assert_allclose(hand, reference_hand, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jacobian, reference_jacobian, rtol=0, atol=1e-12)
    weights = np.random.default_rng(5).normal(size=(problem.n_time, 3))
    np.testing.assert_allclose(
        lifted.contracted_hessians(chain, jacobian, weights),
        problem.model.fk_hessian(problem.maps.sample(z, 0), weights),
        rtol=0,
        atol=1e-6,
    )  # the URDF model's Hessian is by differences: round-off of q matters


@pytest.mark.parametrize(
    "value, message",
    [
        ([], r"strategy\.objective_scales must be a non-empty list of numbers > 0; got \[\]"),
        ("fast", r"strategy\.objective_scales must be a non-empty list of numbers > 0; got 'fast'"),
        ([1.0, -0.3], r"strategy\.objective_scales must be a number > 0; got -0\.3"),
    ],
)
def test_bad_objective_scales_raise_user_error(value, message: str) -> None:
    from motionpred.framework.errors import UserError
    from motionpred.framework.solve_strategy import StrategySettings

    with pytest.raises(UserError, match=message):
        StrategySettings.from_config({"strategy": {"objective_scales": value}})


@pytest.mark.parametrize(
    "field, value, message",
    [
        (
            "mu_linear_decrease_factor",
            1.0,
            r"^solver\.mu_linear_decrease_factor must be a number between 0 and 1 \(exclusive\); got 1\.0$",
        ),
        (
            "mu_linear_decrease_factor",
            0,
            r"^solver\.mu_linear_decrease_factor must be a number between 0 and 1 \(exclusive\); got 0$",
        ),
        ("barrier_tol_factor", -10.0, r"^solver\.barrier_tol_factor must be a number > 0; got -10\.0$"),
    ],
)
def test_bad_barrier_update_options_raise_user_error(field: str, value: float, message: str) -> None:
    from motionpred.framework.errors import UserError
    from motionpred.framework.registry import REGISTRY

    with pytest.raises(UserError, match=message):
        REGISTRY.create("solver", {"name": "interior_point", field: value})


def test_barrier_update_options_reach_the_method() -> None:
    from motionpred.framework.registry import REGISTRY

    solver = REGISTRY.create(
        "solver", {"name": "interior_point", "mu_linear_decrease_factor": 0.1, "barrier_tol_factor": 100.0}
    )
    assert (solver.options.kappa_mu, solver.options.kappa_eps) == (0.1, 100.0)
    defaults = REGISTRY.create("solver", {"name": "interior_point"}).options
    assert (defaults.kappa_mu, defaults.kappa_eps) == (
        InteriorPointOptions().kappa_mu,
        InteriorPointOptions().kappa_eps,
    )
