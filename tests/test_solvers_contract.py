"""Every registered solver (and library) on the small problem: a complete, consistent, feasible result."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.restarts import perturbed_starts
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solver import SolveResult
from motionpred.framework.testing import check_solver_result, small_problem
from motionpred.plugins.solvers import gauss_newton, penalty, sqp
from scipy.optimize import least_squares

#: Options to try per solver; any other registered solver runs with its defaults.
LIBRARIES = {"sqp": sqp.LIBRARIES, "penalty": penalty.LIBRARIES}
#: Libraries that need an optional package: their tests skip where it is not installed.
OPTIONAL = {"ipopt": "cyipopt"}


def needs(library: str | None) -> list:
    """The skip mark of a library whose optional package is not installed (none otherwise)."""
    package = OPTIONAL.get(library)
    if package is None or importlib.util.find_spec(package) is not None:
        return []
    return [pytest.mark.skip(reason=f"{package} is not installed")]


CONFIGS = [
    pytest.param(name, library, marks=needs(library), id=name if library is None else f"{name}-{library}")
    for name in REGISTRY.names("solver")
    for library in LIBRARIES.get(name, (None,))
]
#: The small problem, as in motionpred.framework.testing's example: bspline 10 coefficients, zero end velocities,
#: 21 instants, eps = 1e-2 cm^2, neutral posture 0 and unit weights (seed None), displacement objective.
PROBLEM = {"n_time": 21, "eps": 1e-2, "seed": None}


@lru_cache(maxsize=None)
def problem_for(trajectory: str = "bspline") -> MotionProblem:
    return small_problem(trajectory=None if trajectory == "bspline" else trajectory, **PROBLEM)


def solved(name: str, library: str | None, trajectory: str = "bspline") -> SolveResult:
    """The solver's result on the small problem, solved once per (solver, library, trajectory)."""
    return _solved(name, library, trajectory)


@lru_cache(maxsize=None)
def _solved(name: str, library: str | None, trajectory: str) -> SolveResult:
    config = {"name": name} if library is None else {"name": name, "library": library}
    return REGISTRY.create("solver", config).solve(problem_for(trajectory))


@pytest.mark.parametrize("trajectory", ["bspline", "poly6"])
@pytest.mark.parametrize("name, library", CONFIGS)
def test_result_passes_the_contract(name: str, library: str | None, trajectory: str) -> None:
    problem = problem_for(trajectory)
    result = solved(name, library, trajectory)
    check_solver_result(result, problem)
    assert result.evaluations >= 1
    # joint limits: bounds on z, and the sampled rows where the parameterization has them
    assert np.all(result.z >= problem.maps.lower) and np.all(result.z <= problem.maps.upper)
    a, b = problem.limit_constraints()
    assert np.all(a @ result.z - b <= 1e-8)
    assert np.all(result.q >= problem.context.lower - 1e-8) and np.all(result.q <= problem.context.upper + 1e-8)


@pytest.mark.parametrize("name, library", CONFIGS)
def test_solver_starts_from_a_given_point(name: str, library: str | None) -> None:
    """Restarted at its own optimum, a solver stays there."""
    problem = problem_for()
    config = {"name": name} if library is None else {"name": name, "library": library}
    first = solved(name, library)
    again = REGISTRY.create("solver", config).solve(problem, first.z)
    check_solver_result(again, problem)
    assert again.objective == pytest.approx(first.objective, rel=1e-3)
    assert again.max_violation <= max(first.max_violation * 1.01, 1e-3 * problem.eps)
    np.testing.assert_allclose(again.q, first.q, atol=np.radians(0.5))


@pytest.mark.parametrize("library", [pytest.param(library, marks=needs(library)) for library in LIBRARIES["sqp"]])
def test_sqp_is_feasible_and_successful(library: str) -> None:
    problem = problem_for()
    result = solved("sqp", library)
    assert result.success, result.message
    gap = problem.model.fk(result.q) - problem.context.path
    assert np.max(np.sum(gap**2, axis=1)) <= problem.eps * 1.01
    assert result.max_violation <= problem.eps * 1e-2
    # the initial guess (straight joint-space motion) is off the path: the solver did the work
    assert problem.max_violation(problem.maps.z0) > 10 * problem.eps


def test_sqp_libraries_agree() -> None:
    nlopt_result, scipy_result = solved("sqp", "nlopt"), solved("sqp", "scipy")
    assert nlopt_result.objective == pytest.approx(scipy_result.objective, rel=1e-2)
    problem = problem_for()
    np.testing.assert_allclose(nlopt_result.q, scipy_result.q, atol=np.radians(2.0))
    assert problem.max_distance(nlopt_result.z) == pytest.approx(problem.max_distance(scipy_result.z), abs=0.01)


@pytest.mark.parametrize("library", LIBRARIES["penalty"])
def test_penalty_reports_the_path_violation_and_is_near_sqp(library: str) -> None:
    problem = problem_for()
    result, sqp = solved("penalty", library), solved("sqp", "nlopt")
    gap = problem.model.fk(result.q) - problem.context.path
    worst = float(np.max(np.sum(gap**2, axis=1)))
    # the violation reported is the one at z: worst squared distance beyond eps (0 when within it)
    assert result.max_violation == pytest.approx(max(0.0, worst - problem.eps), abs=1e-12)
    assert worst < 10 * problem.eps  # a weight of 1000 keeps the hand near the path
    weight = 1000.0

    def penalty_of(z: np.ndarray) -> float:
        return weight * float(np.sum((problem.model.fk(problem.maps.sample(z)) - problem.context.path) ** 2))

    # optimality both ways: penalty optimum beats SQP's point on the penalized objective ...
    assert result.objective + penalty_of(result.z) <= sqp.objective + penalty_of(sqp.z) + 1e-6
    # ... and, where the penalty optimum is feasible, SQP's constrained optimum is no worse than it
    if worst <= problem.eps:
        assert sqp.objective <= result.objective * (1 + 1e-6)
    assert result.objective == pytest.approx(sqp.objective, rel=0.03)


def test_penalty_libraries_agree() -> None:
    assert solved("penalty", "scipy").objective == pytest.approx(solved("penalty", "nlopt").objective, rel=1e-3)


def test_unknown_library_raises_user_error() -> None:
    for name in LIBRARIES:
        with pytest.raises(UserError, match=r"solver\.library"):
            REGISTRY.create("solver", {"name": name, "library": "snopt"})


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda r: {"q": r.q + 1e-6}, r"result\.q vs problem\.maps\.sample"),
        (lambda r: {"z": r.z[:-1]}, r"result\.z must be an ndarray of shape \(18,\)"),
        (lambda r: {"objective": r.objective * 1.001}, r"result\.objective"),
        (lambda r: {"max_violation": r.max_violation + 1e-3}, r"result\.max_violation"),
        (lambda r: {"iterations": 3.0}, r"result\.iterations must be an int"),
        (lambda r: {"success": 1}, r"result\.success must be"),
        (lambda r: {"status": None}, r"result\.status must be"),
        (lambda r: {"solve_seconds": -1.0}, r"result\.solve_seconds must be >= 0"),
    ],
    ids=["q", "z-shape", "objective", "max_violation", "iterations", "success", "status", "seconds"],
)
def test_result_check_catches_mistakes(change, message: str) -> None:
    result = solved("sqp", "nlopt")
    with pytest.raises(AssertionError, match=message):
        check_solver_result(replace(result, **change(result)), problem_for())


def test_result_check_catches_an_infeasible_success() -> None:
    problem = problem_for()
    z = problem.maps.z0
    result = replace(
        solved("sqp", "nlopt"),
        z=z,
        q=problem.maps.sample(z),
        objective=problem.objective(z)[0],
        max_violation=problem.max_violation(z),
        success=True,
    )
    with pytest.raises(AssertionError, match=r"success is True but a constraint is violated"):
        check_solver_result(result, problem)


def test_gauss_newton_failure_falls_back_to_slsqp() -> None:
    """The default small problem (seed 0) defeats the Gauss-Newton SQP and its retries; the scipy fallback solves it."""
    problem = small_problem()
    gauss_newton = {"name": "sqp", "library": "gauss_newton"}
    alone = REGISTRY.create("solver", {**gauss_newton, "retries": 0, "fallback": "none", "path_fit": False}).solve(
        problem
    )
    assert not alone.success and alone.status == "PENALTY_LIMIT"
    retried = REGISTRY.create("solver", {**gauss_newton, "fallback": "none", "path_fit": False}).solve(problem)
    assert not retried.success and retried.message.count("then retry") == 2
    default = REGISTRY.create("solver", gauss_newton).solve(problem)  # retries, then the fallback
    attempts = retried.message.split("; kept attempt")[0]  # the three Gauss-Newton attempts, in turn
    assert default.success and default.message.startswith(attempts + "; then scipy SLSQP")
    reference = REGISTRY.create("solver", {"name": "sqp", "library": "scipy"}).solve(problem)
    rescued = REGISTRY.create("solver", {**gauss_newton, "retries": 0}).solve(problem)
    assert reference.success and rescued.success
    assert rescued.objective == pytest.approx(reference.objective, rel=1e-9)
    assert rescued.message == f"{alone.message}; then {reference.message}"
    assert rescued.iterations == alone.iterations + reference.iterations
    check_solver_result(rescued, problem)


def test_gauss_newton_failure_retries_from_a_perturbed_start(monkeypatch) -> None:
    """A Gauss-Newton run that does not converge is solved again from a perturbed start; the first success is kept."""
    problem = problem_for()
    runs = []
    real = gauss_newton.gauss_newton_sqp

    def first_run_fails(problem, z0, *args):
        outcome = real(problem, z0, *args)
        if not runs:
            outcome = replace(outcome, status="MAXITER_REACHED", converged=False, message="made to fail")
        runs.append((z0.copy(), outcome))
        return outcome

    monkeypatch.setattr(gauss_newton, "gauss_newton_sqp", first_run_fails)
    result = REGISTRY.create("solver", {"name": "sqp", "library": "gauss_newton", "retry_scale": 1e-3}).solve(problem)
    assert len(runs) == 2 and result.success
    (start, failed), (perturbed, retried) = runs
    np.testing.assert_array_equal(start, np.clip(problem.maps.z0, problem.maps.lower, problem.maps.upper))
    assert 0.5e-3 < np.std(perturbed - start) < 2e-3
    np.testing.assert_array_equal(perturbed, perturbed_starts(start, 1, 1e-3, sqp.RETRY_SEED)[0])  # seeded
    np.testing.assert_array_equal(result.z, retried.z)
    assert result.message == f"made to fail; then retry 1 (start perturbed by 0.001 rad): {retried.message}"
    assert result.iterations == failed.iterations + retried.iterations
    check_solver_result(result, problem)


def test_converged_gauss_newton_runs_no_fallback() -> None:
    problem = problem_for()
    with_fallback = REGISTRY.create("solver", {"name": "sqp"}).solve(problem)
    without = REGISTRY.create("solver", {"name": "sqp", "fallback": "none"}).solve(problem)
    np.testing.assert_array_equal(with_fallback.z, without.z)
    assert with_fallback.message == without.message and "then" not in with_fallback.message


def infeasible_problem() -> MotionProblem:
    """The small problem with the polynomial trajectory: one free coefficient per joint cannot follow the path."""
    return small_problem(trajectory="poly6", eps=1e-4, seed=None, n_time=21)


def test_path_fit_is_the_least_squares_fit_within_the_limits() -> None:
    problem = infeasible_problem()
    fit = sqp.path_fit(problem, problem.maps.z0)

    def residuals(z: np.ndarray) -> np.ndarray:
        return (problem.samples(z).hand - problem.context.path).reshape(-1)

    def jacobian(z: np.ndarray) -> np.ndarray:
        return problem.hand_jacobian_z(problem.samples(z)).reshape(-1, problem.n_design)

    reference = least_squares(residuals, problem.maps.z0, jac=jacobian, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert 0.5 * float(residuals(fit.z) @ residuals(fit.z)) == pytest.approx(reference.cost, rel=1e-9)
    np.testing.assert_allclose(fit.z, reference.x, atol=1e-4)
    a, b = problem.limit_constraints()
    assert np.all(a @ fit.z - b <= 1e-9)
    assert fit.status == "PATH_FIT" and not fit.success and fit.max_violation > 0
    assert fit.message.endswith(f"hand up to {10 * problem.max_distance(fit.z):.3g} mm off the path")


def test_sqp_reports_the_path_fit_where_no_attempt_meets_the_path() -> None:
    problem = infeasible_problem()
    without = REGISTRY.create("solver", {"name": "sqp", "path_fit": False}).solve(problem)
    result = REGISTRY.create("solver", {"name": "sqp"}).solve(problem)
    assert not without.success and not result.success and result.status == "PATH_FIT"
    assert result.max_violation < without.max_violation
    attempts = without.message.split("; kept attempt")[0]
    assert result.message.startswith(attempts + "; then least-squares fit of the hand to the path")
    fit = sqp.path_fit(problem, without.z)
    np.testing.assert_array_equal(result.z, fit.z)
    assert result.iterations == without.iterations + fit.iterations


def test_gauss_newton_solves_again_from_a_path_fit_on_the_path(monkeypatch) -> None:
    """Where every attempt fails but the path fit meets the path, Gauss-Newton solves again from the fit."""
    problem = problem_for()
    starts, ends = [], []
    real = gauss_newton.gauss_newton_sqp

    def three_runs_fail(problem, z0, *args):
        starts.append(z0.copy())
        outcome = real(problem, z0, *args)
        ends.append(outcome.z)
        return replace(outcome, converged=False, message="made to fail") if len(starts) <= 3 else outcome

    monkeypatch.setattr(gauss_newton, "gauss_newton_sqp", three_runs_fail)
    result = REGISTRY.create("solver", {"name": "sqp", "library": "gauss_newton", "fallback": "none"}).solve(problem)
    assert len(starts) == 4 and result.success
    assert problem.max_distance(starts[3]) ** 2 <= problem.eps  # the fourth run starts on the path
    fits = [sqp.path_fit(problem, end).z for end in ends[:3]]  # the fit starts from the failed run kept as nearest
    assert any(np.allclose(starts[3], fit, rtol=0, atol=1e-12) for fit in fits)
    assert "; then least-squares fit of the hand to the path" in result.message
    assert "; then from the path fit: Gauss-Newton SQP converged" in result.message
    check_solver_result(result, problem)


def test_retry_starts_are_not_the_starts_of_restarts() -> None:
    start = problem_for().maps.z0
    retries = perturbed_starts(start, 2, 1e-4, sqp.RETRY_SEED)
    restarts = perturbed_starts(
        start, 2, 1e-4
    )  # as motionpred.framework.numerics.restarts.solve_with_restarts draws them
    assert all(not np.array_equal(retry, restart) for retry in retries for restart in restarts)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("retries", -1, r"solver\.retries must be an integer >= 0; got -1"),
        ("retries", True, r"solver\.retries must be an integer; got True"),
        ("retry_scale", 0.0, r"solver\.retry_scale must be a number > 0; got 0\.0"),
    ],
)
def test_bad_retry_settings_raise_user_error(field: str, value, message: str) -> None:
    with pytest.raises(UserError, match=message):
        REGISTRY.create("solver", {"name": "sqp", field: value})


def test_unknown_fallback_raises_user_error() -> None:
    with pytest.raises(UserError, match=r"solver\.fallback 'cplex' is not known; accepted: scipy, nlopt, ipopt, none"):
        REGISTRY.create("solver", {"name": "sqp", "fallback": "cplex"})
