"""The solve strategy around any solver: retries, the fallback, the path fit, objective scales, warm starts, the
one place attempts are summed, its settings and the old spellings of them."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from motionpred.framework.cli.errors import renamed_field_line
from motionpred.framework.errors import UserError
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solve_strategy import (
    RESTART_SEED,
    RETRY_SEED,
    SolveStrategy,
    StrategySettings,
    path_fit,
    perturbed_starts,
)
from motionpred.framework.solver import SolveStatus
from motionpred.framework.testing import check_solver_result, small_problem
from motionpred.plugins.solvers import gauss_newton
from scipy.optimize import least_squares

GAUSS_NEWTON = {"name": "gauss_newton_sqp"}


def strategy(solver: dict, **settings) -> SolveStrategy:
    return SolveStrategy(REGISTRY.create("solver", solver), StrategySettings(**settings))


def problem_for() -> MotionProblem:
    """The solver contract tests' small problem."""
    return small_problem(n_time=21, eps=1e-2, seed=None)


def infeasible_problem() -> MotionProblem:
    """The small problem with the polynomial trajectory: one free coefficient per joint cannot follow the path."""
    return small_problem(trajectory="poly6", eps=1e-4, seed=None, n_time=21)


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_gauss_newton_failure_falls_back_to_slsqp() -> None:
    """The default small problem (seed 0) defeats the Gauss-Newton SQP and its retries; the scipy fallback solves it."""
    problem = small_problem()
    alone = strategy(GAUSS_NEWTON, retries=0, fallback="none", path_fit=False).solve(problem)
    assert not alone.success and alone.status is SolveStatus.PENALTY_LIMIT
    retried = strategy(GAUSS_NEWTON, fallback="none", path_fit=False).solve(problem)
    assert not retried.success and retried.message.count("then retry") == 2
    default = strategy(GAUSS_NEWTON).solve(problem)  # retries, then the fallback
    attempts = retried.message.split("; kept attempt")[0]  # the three Gauss-Newton attempts, in turn
    assert default.success and default.message.startswith(attempts + "; then scipy SLSQP")
    reference = REGISTRY.create("solver", {"name": "scipy_slsqp"}).solve(problem)
    rescued = strategy(GAUSS_NEWTON, retries=0).solve(problem)
    assert reference.success and rescued.success
    assert rescued.objective == pytest.approx(reference.objective, rel=1e-9)
    assert rescued.message == f"{alone.message}; then {reference.message}"
    assert rescued.iterations == alone.iterations + reference.iterations
    assert rescued.evaluations == alone.evaluations + reference.evaluations
    check_solver_result(rescued, problem)


def test_gauss_newton_failure_retries_from_a_perturbed_start(monkeypatch) -> None:
    """A Gauss-Newton run that does not converge is solved again from a perturbed start; the first success is kept."""
    problem = problem_for()
    runs = []
    real = gauss_newton.gauss_newton_sqp

    def first_run_fails(problem, z0, *args, **kwargs):
        outcome = real(problem, z0, *args, **kwargs)
        if not runs:
            outcome = replace(outcome, status=SolveStatus.MAXITER_REACHED, message="made to fail")
        runs.append((z0.copy(), outcome))
        return outcome

    monkeypatch.setattr(gauss_newton, "gauss_newton_sqp", first_run_fails)
    result = strategy(GAUSS_NEWTON, retry_scale=1e-3).solve(problem)
    assert len(runs) == 2 and result.success
    (start, failed), (perturbed, retried) = runs
    np.testing.assert_array_equal(start, np.clip(problem.maps.z0, problem.maps.lower, problem.maps.upper))
    assert 0.5e-3 < np.std(perturbed - start) < 2e-3
    np.testing.assert_array_equal(perturbed, perturbed_starts(start, 1, 1e-3, RETRY_SEED)[0])  # seeded
    np.testing.assert_array_equal(result.z, retried.z)
    assert result.message == f"made to fail; then retry 1 (start perturbed by 0.001 rad): {retried.message}"
    assert result.iterations == failed.iterations + retried.iterations
    check_solver_result(result, problem)


def test_a_converged_solve_runs_no_fallback() -> None:
    problem = problem_for()
    with_fallback = strategy({"name": "interior_point"}).solve(problem)
    without = strategy({"name": "interior_point"}, fallback="none").solve(problem)
    np.testing.assert_array_equal(with_fallback.z, without.z)
    assert with_fallback.message == without.message and "then" not in with_fallback.message


def test_path_fit_is_the_least_squares_fit_within_the_limits() -> None:
    problem = infeasible_problem()
    fit = path_fit(problem, problem.maps.z0)

    def residuals(z: np.ndarray) -> np.ndarray:
        return (problem.samples(z).hand - problem.context.path).reshape(-1)

    def jacobian(z: np.ndarray) -> np.ndarray:
        return problem.hand_jacobian_z(problem.samples(z)).reshape(-1, problem.n_design)

    reference = least_squares(residuals, problem.maps.z0, jac=jacobian, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert 0.5 * float(residuals(fit.z) @ residuals(fit.z)) == pytest.approx(reference.cost, rel=1e-9)
    np.testing.assert_allclose(fit.z, reference.x, atol=1e-4)
    a, b = problem.limit_constraints()
    assert np.all(a @ fit.z - b <= 1e-9)
    assert fit.status is SolveStatus.PATH_FIT and not fit.success and fit.max_violation > 0
    assert fit.message.endswith(f"hand up to {10 * problem.max_distance(fit.z):.3g} mm off the path")


def test_the_path_fit_is_reported_where_no_attempt_meets_the_path() -> None:
    problem = infeasible_problem()
    without = strategy({"name": "interior_point"}, path_fit=False).solve(problem)
    result = strategy({"name": "interior_point"}).solve(problem)
    assert not without.success and not result.success and result.status is SolveStatus.PATH_FIT
    assert result.max_violation < without.max_violation
    attempts = without.message.split("; kept attempt")[0]
    assert result.message.startswith(attempts + "; then least-squares fit of the hand to the path")
    fit = path_fit(problem, without.z)
    np.testing.assert_array_equal(result.z, fit.z)
    assert result.iterations == without.iterations + fit.iterations


def test_gauss_newton_solves_again_from_a_path_fit_on_the_path(monkeypatch) -> None:
    """Where every attempt fails but the path fit meets the path, Gauss-Newton solves again from the fit."""
    problem = problem_for()
    starts, ends = [], []
    real = gauss_newton.gauss_newton_sqp

    def three_runs_fail(problem, z0, *args, **kwargs):
        starts.append(z0.copy())
        outcome = real(problem, z0, *args, **kwargs)
        ends.append(outcome.z)
        if len(starts) <= 3:
            return replace(outcome, status=SolveStatus.MAXITER_REACHED, message="made to fail")
        return outcome

    monkeypatch.setattr(gauss_newton, "gauss_newton_sqp", three_runs_fail)
    result = strategy(GAUSS_NEWTON, fallback="none").solve(problem)
    assert len(starts) == 4 and result.success
    assert problem.max_distance(starts[3]) ** 2 <= problem.eps  # the fourth run starts on the path
    fits = [path_fit(problem, end).z for end in ends[:3]]  # the fit starts from the failed run kept as nearest
    assert any(np.allclose(starts[3], fit, rtol=0, atol=1e-12) for fit in fits)
    assert "; then least-squares fit of the hand to the path" in result.message
    assert "; then from the path fit: Gauss-Newton SQP converged" in result.message
    check_solver_result(result, problem)


def test_objective_scales_keep_the_best_with_every_scale_counted() -> None:
    problem = problem_for()
    solver = REGISTRY.create("solver", {"name": "interior_point"})
    each = {
        scale: strategy({"name": "interior_point"}, objective_scales=[scale]).solve(problem) for scale in (1.0, 0.3)
    }
    both = SolveStrategy(solver, StrategySettings(objective_scales=(1.0, 0.3))).solve(problem)
    best = min(each.values(), key=lambda result: result.objective)
    assert both.objective == best.objective
    assert both.iterations == each[1.0].iterations + each[0.3].iterations
    assert both.message.startswith(f"objective scale 1: {each[1.0].message}; then objective scale 0.3: ")
    assert each[0.3].objective == pytest.approx(each[1.0].objective, rel=1e-3)  # the same optimum, reported unscaled


def test_the_trace_of_the_attempt_kept_is_in_the_result() -> None:
    problem = problem_for()
    result = strategy({"name": "interior_point"}).solve(problem)
    assert len(result.trace) == result.iterations + 1  # the start, then one per iteration
    assert result.trace[-1].objective == pytest.approx(result.objective, rel=1e-6)


def test_a_failed_warm_solve_is_followed_by_the_cold_one_with_both_times() -> None:
    problem = infeasible_problem()
    alone = strategy({"name": "scipy_slsqp"}, retries=0, fallback="none", path_fit=False)
    solve = alone.solver.solve
    # Each solve reports 1 s (a stand-in clock), so that the times the strategy adds up are known exactly.
    alone.solver.solve = lambda *args, **kwargs: replace(solve(*args, **kwargs), solve_seconds=1.0)
    warm = replace(problem, maps=replace(problem.maps, z0=problem.maps.z0 + 1e-3))
    cold = alone.solve(problem)
    result, from_warm, discarded = alone.solve_warm(problem, warm)
    warm_result = alone.solve(warm)
    assert not warm_result.success
    kept, other = (warm_result, cold) if from_warm else (cold, warm_result)
    np.testing.assert_array_equal(result.z, kept.z)
    assert discarded == other.iterations
    assert result.solve_seconds == pytest.approx(2.0, abs=0.05)  # both solves (less any kernel loading)


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"retries": -1}, r"^strategy\.retries must be an integer >= 0; got -1$"),
        ({"retries": True}, r"^strategy\.retries must be an integer >= 0; got True$"),
        ({"retry_scale": 0.0}, r"^strategy\.retry_scale must be a number > 0; got 0\.0$"),
        ({"path_fit": "yes"}, r"^strategy\.path_fit must be true, false or null; got 'yes'$"),
        ({"objective_scales": []}, r"^strategy\.objective_scales must be a non-empty list"),
        (
            {"fallback": "cplex"},
            r"^strategy\.fallback 'cplex' is not a solver; accepted: none, (\w+, )*gauss_newton_sqp, ",
        ),
        ({"fallback": "sqp"}, r"^strategy\.fallback 'sqp' is not a solver; accepted: none, "),
        ({"fallback": "scipy_lbfgsb"}, r"^strategy\.fallback: scipy_lbfgsb solves the penalty formulation, solver "),
        ({"retires": 2}, r"^strategy: unknown field\(s\) 'retires'; accepted: restarts, restart_scale, retries, "),
    ],
)
def test_bad_strategy_settings_are_one_line_user_errors(settings: dict, message: str) -> None:
    with pytest.raises(UserError, match=message):
        SolveStrategy.from_config({"strategy": settings}, REGISTRY.create("solver", {"name": "interior_point"}))


def test_settings_a_solver_cannot_use_are_refused() -> None:
    penalty = REGISTRY.create("solver", {"name": "levenberg_marquardt"})
    with pytest.raises(UserError, match=r"^strategy\.path_fit: solver levenberg_marquardt solves the penalty"):
        SolveStrategy(penalty, StrategySettings(path_fit=True))
    with pytest.raises(UserError, match=r"^strategy\.fallback: scipy_slsqp solves the constrained formulation"):
        SolveStrategy(penalty, StrategySettings(fallback="scipy_slsqp"))
    with pytest.raises(UserError, match=r"^strategy\.objective_scales: solver scipy_slsqp solves the objective as"):
        SolveStrategy(REGISTRY.create("solver", {"name": "scipy_slsqp"}), StrategySettings(objective_scales=(0.5,)))
    defaults = SolveStrategy(penalty)
    assert (defaults.retries, defaults.fallback, defaults.path_fit) == (0, None, False)
    constrained = SolveStrategy(REGISTRY.create("solver", {"name": "interior_point"}))
    assert (constrained.retries, constrained.fallback.plugin_name, constrained.path_fit) == (2, "scipy_slsqp", True)


@pytest.mark.parametrize(
    "config, message",
    [
        ({"restarts": 2}, "restarts was renamed strategy.restarts: write strategy.restarts=2; see docs/solvers.md"),
        (
            {"solver": {"name": "interior_point", "fallback": "none"}},
            "solver.fallback was renamed strategy.fallback: write strategy.fallback=none; see docs/solvers.md",
        ),
        (
            {"solver": {"name": "interior_point", "fallback": "scipy"}},
            "solver.fallback was renamed strategy.fallback: write strategy.fallback=scipy_slsqp; see docs/solvers.md",
        ),
        (
            {"solver": {"name": "interior_point", "objective_scales": [1.0, 0.3]}},
            "solver.objective_scales was renamed strategy.objective_scales: write "
            "strategy.objective_scales=[1.0,0.3]; see docs/solvers.md",
        ),
    ],
)
def test_old_spellings_in_a_config_name_the_new_one(config: dict, message: str) -> None:
    with pytest.raises(UserError) as caught:
        StrategySettings.from_config(config)
    assert str(caught.value) == message


def test_old_overrides_name_the_new_spelling() -> None:
    text = "Could not override 'solver.retries'. To append to your config use +solver.retries=3"
    assert renamed_field_line("solver.retries", text) == (
        "solver.retries was renamed strategy.retries: write strategy.retries=3; see docs/solvers.md"
    )
    assert renamed_field_line("solver.library", "").startswith("solver.library was removed: the algorithm is")
    assert renamed_field_line("solver.tol", "") is None


def test_restart_and_retry_starts_differ() -> None:
    start = problem_for().maps.z0
    retries = perturbed_starts(start, 2, 1e-4, RETRY_SEED)
    restarts = perturbed_starts(start, 2, 1e-4, RESTART_SEED)
    assert all(not np.array_equal(retry, restart) for retry in retries for restart in restarts)
