"""``solver=ipopt``: IPOPT on the lifted problem, its derivatives, and the interior point measured against it.

The motion problems have close local minima, and which one a solver reaches
depends on its barrier path (docs/performance.md, Local minima): IPOPT and the
interior point reach the same one on some problems and different ones on others,
so the comparisons assert what holds on each: at objective scale 1 the interior
point ends at most 1 % above IPOPT on the seed example and the three sweep targets
here (below it on all four; not on every target: docs/performance.md), and at
scale 0.1 on the seed example and on (20, -65, 25) both end in the same local
minimum.
"""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from app_runner import run_app
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.interior_point import InteriorPointOptions, interior_point
from motionpred.framework.numerics.ipopt_lifted import LiftedNLP, ipopt_lifted
from motionpred.framework.numerics.lifted_problem import LiftedProblem
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.solve_strategy import SolveStrategy, StrategySettings
from motionpred.framework.solver import SolveStatus
from motionpred.framework.testing import composed_config, small_problem

pytest.importorskip("cyipopt")

#: At most this much above IPOPT's optimum (the fast path's quality criterion: 1 %).
ABOVE = 1.01
#: Targets of ``+experiment=sweep_targets`` besides the seed example.
TARGETS = [(20, -65, 25), (35, -65, 25), (50, -40, 25)]


@lru_cache(maxsize=None)
def problem_of(target: tuple[int, int, int] | None = None, objective: str = "displacement") -> MotionProblem:
    """The seed 21-DOF example (default config) or a sweep target's problem, with the objective terms given."""
    overrides = [] if target is None else ["+experiment=sweep_targets", "target=[{},{},{}]".format(*target)]
    config = composed_config([*overrides, f"objective=[{objective}]"])
    problem, _, _ = build_problem(config, build_plugins(config))
    return problem


def objectives(problem: MotionProblem, scale: float) -> tuple[float, float]:
    """Displacement reached by IPOPT and by the interior point at one objective scale; both must succeed."""
    reached = []
    for outcome in (
        ipopt_lifted(LiftedProblem(problem, scale), problem.maps.z0, tol=1e-8, max_iter=1000),
        interior_point(LiftedProblem(problem, scale), problem.maps.z0, InteriorPointOptions(max_iter=1000)),
    ):
        assert outcome.converged, outcome.message
        assert problem.max_distance(outcome.z) ** 2 <= problem.eps * 1.01
        reached.append(problem.objective(outcome.z)[0])
    return reached[0], reached[1]


def test_seed_example_converges_with_eps_met_at_every_instant() -> None:
    """Through the solve strategy with two objective scales: IPOPT succeeds at each, the hand within the tube at
    the 43 instants, and the better scale is kept."""
    problem = problem_of()
    solver = REGISTRY.create("solver", {"name": "ipopt"})
    result = SolveStrategy(solver, StrategySettings(objective_scales=(1.0, 0.1))).solve(problem)
    assert result.success, result.message
    assert result.status is SolveStatus.CONVERGED
    assert "objective scale 1: IPOPT Solve_Succeeded" in result.message
    assert "objective scale 0.1: IPOPT Solve_Succeeded" in result.message
    hand = problem.model.fk(problem.maps.sample(result.z))
    squared = np.sum((hand - problem.context.path) ** 2, axis=1)
    assert squared.shape == (43,)
    assert np.all(squared <= problem.eps * (1.0 + 1e-6))
    single = REGISTRY.create("solver", {"name": "ipopt"}).solve(problem)
    assert single.success, single.message
    assert result.objective <= single.objective
    assert 0 < single.iterations < result.iterations


@pytest.mark.slow
def test_interior_point_within_1_percent_of_ipopt_at_scale_1() -> None:
    """The seed example and three sweep targets, the default objective scale 1."""
    for target in [None, *TARGETS]:
        reference, ours = objectives(problem_of(target), 1.0)
        assert ours <= ABOVE * reference, target


@pytest.mark.parametrize("target", [None, (20, -65, 25)], ids=["seed", "20,-65,25"])
def test_same_local_minimum_at_scale_0_1(target: tuple[int, int, int] | None) -> None:
    reference, ours = objectives(problem_of(target), 0.1)
    assert ours == pytest.approx(reference, rel=1e-4)


def test_iteration_limit_is_reported_not_converged() -> None:
    problem = problem_of()
    outcome = ipopt_lifted(LiftedProblem(problem), problem.maps.z0, max_iter=3)
    assert (outcome.status, outcome.converged, outcome.iterations) == (SolveStatus.MAXITER_REACHED, False, 3)
    assert outcome.message.startswith("IPOPT Maximum_Iterations_Exceeded after 3 iterations: Maximum number")
    assert np.all(outcome.z >= problem.maps.lower) and np.all(outcome.z <= problem.maps.upper)


def test_acceptable_level_counts_as_converged() -> None:
    """A tolerance IPOPT cannot reach (1e-20): it stops at its acceptable level (error below 1e-6 for 15
    iterations), a success at the optimum that tol 1e-8 reaches."""
    problem = small_problem(n_time=21, seed=None)
    strict = REGISTRY.create("solver", {"name": "ipopt"}).solve(problem)
    assert strict.status is SolveStatus.CONVERGED, strict.message
    acceptable = REGISTRY.create("solver", {"name": "ipopt", "tol": 1e-20}).solve(problem)
    assert acceptable.status is SolveStatus.ACCEPTABLE, acceptable.message
    assert "IPOPT Solved_To_Acceptable_Level" in acceptable.message
    assert acceptable.success
    assert acceptable.objective == pytest.approx(strict.objective, rel=1e-6)


def dense(nlp: LiftedNLP, values: np.ndarray, structure: tuple[np.ndarray, np.ndarray], shape) -> np.ndarray:
    matrix = np.zeros(shape)
    np.add.at(matrix, structure, values)
    return matrix


def random_point(nlp: LiftedNLP, problem: MotionProblem, seed: int) -> np.ndarray:
    generator = np.random.default_rng(seed)
    z = problem.maps.z0 + 0.05 * generator.standard_normal(problem.n_design)
    return np.concatenate([z, 0.1 * generator.standard_normal(3 * problem.n_time)])


def central_differences(function, x: np.ndarray, step: float) -> np.ndarray:
    """Columns d function / d x_i, shape (len(function(x)), len(x))."""
    columns = []
    for index in range(x.size):
        plus, minus = x.copy(), x.copy()
        plus[index] += step
        minus[index] -= step
        columns.append((np.atleast_1d(function(plus)) - np.atleast_1d(function(minus))) / (2.0 * step))
    return np.array(columns).T


@pytest.mark.parametrize("case", ["seed", "discomfort", "sampled limits"])
def test_derivatives_match_finite_differences(case: str) -> None:
    """Gradient, constraint Jacobian and the Lagrangian Hessian at a random point with random multipliers: the
    seed example (compiled DH kinematics), the same with discomfort added (an objective Hessian that varies) and
    the small problem with the polynomial (sampled joint limits, A z <= b)."""
    if case == "sampled limits":
        problem = small_problem(trajectory="poly6", n_time=21, seed=None)
    else:
        problem = problem_of(objective="displacement" if case == "seed" else "displacement,discomfort")
    nlp = LiftedNLP(LiftedProblem(problem, 0.3))
    assert nlp.lifted.quadratic == (case != "discomfort")
    assert (nlp.lifted.limit_rows.shape[0] > 0) == (case == "sampled limits")
    x = random_point(nlp, problem, 7)
    multipliers = np.random.default_rng(8).standard_normal(nlp.n_constraints)
    obj_factor = 0.7
    shape = (nlp.n_constraints, nlp.n_variables)

    np.testing.assert_allclose(nlp.gradient(x), central_differences(nlp.objective, x, 1e-6)[0], rtol=1e-6, atol=1e-6)
    jacobian = dense(nlp, nlp.jacobian(x), nlp.jacobianstructure(), shape)
    numeric = central_differences(nlp.constraints, x, 1e-6)
    np.testing.assert_allclose(jacobian, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())

    def lagrangian_gradient(point: np.ndarray) -> np.ndarray:
        return obj_factor * nlp.gradient(point) + dense(nlp, nlp.jacobian(point), nlp.jacobianstructure(), shape).T @ (
            multipliers
        )

    rows, columns = nlp.hessianstructure()
    assert np.all(rows >= columns)  # the lower triangle
    assert len(set(zip(rows.tolist(), columns.tolist()))) == rows.size
    lower = dense(nlp, nlp.hessian(x, multipliers, obj_factor), (rows, columns), (nlp.n_variables,) * 2)
    hessian = lower + np.tril(lower, -1).T
    numeric = central_differences(lagrangian_gradient, x, 1e-5)
    np.testing.assert_allclose(hessian, numeric, rtol=1e-5, atol=1e-5 * np.abs(numeric).max())


def test_missing_cyipopt_is_one_line_before_any_solve(monkeypatch, tmp_path: Path, capsys) -> None:
    monkeypatch.setitem(sys.modules, "cyipopt", None)  # import cyipopt now raises ImportError
    with pytest.raises(UserError) as raised:
        REGISTRY.create("solver", {"name": "ipopt"})
    message = str(raised.value)
    assert "\n" not in message
    assert message.startswith("solver=ipopt needs cyipopt, which is not installed: ")
    assert "pip install 'motionpred[ipopt]'" in message
    status, _, stderr = run_app(["solver=ipopt", "plots=false"], tmp_path, capsys)
    assert status == 2
    assert stderr.strip() == f"motionpred: error: {message}"
    with pytest.raises(UserError, match=r"^strategy\.fallback=ipopt: solver=ipopt needs cyipopt, which is not "):
        SolveStrategy(REGISTRY.create("solver", {"name": "interior_point"}), StrategySettings(fallback="ipopt"))


def test_ipopt_runs_as_the_fallback_where_the_fast_library_does_not_converge() -> None:
    """strategy.fallback=ipopt: after the interior point stops at its iteration limit (no retries), IPOPT solves
    from the same start, and the result's message names both attempts."""
    solver = REGISTRY.create("solver", {"name": "interior_point", "max_iter": 5})
    settings = StrategySettings(retries=0, fallback="ipopt", path_fit=False)
    result = SolveStrategy(solver, settings).solve(problem_of())
    first, _, then = result.message.partition("; then ")
    assert first.startswith("interior point stopped: 5 iterations without convergence"), result.message
    assert then.startswith("IPOPT "), result.message
