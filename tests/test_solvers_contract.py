"""Every registered solver on the small problem, alone and through the default solve strategy: a complete,
consistent, feasible result; its options and the old solver names."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solve_strategy import SolveStrategy
from motionpred.framework.solver import Formulation, Iteration, SolveResult, SolveStatus
from motionpred.framework.testing import check_solver_result, small_problem
from motionpred.plugins.solvers.renamed import REPLACEMENTS

#: Solvers that need an optional package: their tests skip where it is not installed.
OPTIONAL = {"ipopt": "cyipopt"}
#: The old names, which report their replacements.
OLD = ("sqp", "penalty")
CONSTRAINED = ("interior_point", "gauss_newton_sqp", "ipopt", "nlopt_slsqp", "scipy_slsqp")
PENALTY = ("levenberg_marquardt", "scipy_lbfgsb", "nlopt_lbfgs")


def needs(name: str) -> list:
    """The skip mark of a solver whose optional package is not installed (none otherwise)."""
    package = OPTIONAL.get(name)
    if package is None or importlib.util.find_spec(package) is not None:
        return []
    return [pytest.mark.skip(reason=f"{package} is not installed")]


CONFIGS = [pytest.param(name, marks=needs(name), id=name) for name in REGISTRY.names("solver") if name not in OLD]
#: The small problem, as in motionpred.framework.testing's example: bspline 10 coefficients, zero end velocities,
#: 21 instants, eps = 1e-2 cm^2, neutral posture 0 and unit weights (seed None), displacement objective.
PROBLEM = {"n_time": 21, "eps": 1e-2, "seed": None}


@lru_cache(maxsize=None)
def problem_for(trajectory: str = "bspline") -> MotionProblem:
    return small_problem(trajectory=None if trajectory == "bspline" else trajectory, **PROBLEM)


def solved(name: str, trajectory: str = "bspline") -> SolveResult:
    """The solver's result on the small problem through the default strategy, solved once per (solver,
    trajectory)."""
    return _solved(name, trajectory)


@lru_cache(maxsize=None)
def _solved(name: str, trajectory: str) -> SolveResult:
    return SolveStrategy(REGISTRY.create("solver", {"name": name})).solve(problem_for(trajectory))


def test_the_solvers_are_one_per_algorithm_with_their_formulation() -> None:
    names = set(REGISTRY.names("solver")) - set(OLD)
    assert set(CONSTRAINED) | set(PENALTY) <= names
    for name in CONSTRAINED:
        assert REGISTRY.get("solver", name).formulation is Formulation.CONSTRAINED
    for name in PENALTY:
        assert REGISTRY.get("solver", name).formulation is Formulation.PENALTY
    assert {new for new in REPLACEMENTS.values()} == set(CONSTRAINED) | set(PENALTY)


@pytest.mark.parametrize("trajectory", ["bspline", "poly6"])
@pytest.mark.parametrize("name", CONFIGS)
def test_result_passes_the_contract(name: str, trajectory: str) -> None:
    problem = problem_for(trajectory)
    for result in (solved(name, trajectory), REGISTRY.create("solver", {"name": name}).solve(problem)):
        check_solver_result(result, problem)
        assert result.evaluations >= 1
        # joint limits: bounds on z, and the sampled rows where the parameterization has them
        assert np.all(result.z >= problem.maps.lower) and np.all(result.z <= problem.maps.upper)
        a, b = problem.limit_constraints()
        assert np.all(a @ result.z - b <= 1e-8)
        assert np.all(result.q >= problem.context.lower - 1e-8) and np.all(result.q <= problem.context.upper + 1e-8)


@pytest.mark.parametrize("name", CONFIGS)
def test_solver_starts_from_a_given_point(name: str) -> None:
    """Restarted at its own optimum, a solver stays there."""
    problem = problem_for()
    first = solved(name)
    again = REGISTRY.create("solver", {"name": name}).solve(problem, first.z)
    check_solver_result(again, problem)
    assert again.objective == pytest.approx(first.objective, rel=1e-3)
    assert again.max_violation <= max(first.max_violation * 1.01, 1e-3 * problem.eps)
    np.testing.assert_allclose(again.q, first.q, atol=np.radians(0.5))


@pytest.mark.parametrize("name", [pytest.param(name, marks=needs(name)) for name in CONSTRAINED])
def test_constrained_solvers_are_feasible_and_successful(name: str) -> None:
    problem = problem_for()
    result = solved(name)
    assert result.success, result.message
    gap = problem.model.fk(result.q) - problem.context.path
    assert np.max(np.sum(gap**2, axis=1)) <= problem.eps * 1.01
    assert result.max_violation <= problem.eps * 1e-2
    # the initial guess (straight joint-space motion) is off the path: the solver did the work
    assert problem.max_violation(problem.maps.z0) > 10 * problem.eps


def test_slsqp_libraries_agree() -> None:
    nlopt_result, scipy_result = solved("nlopt_slsqp"), solved("scipy_slsqp")
    assert nlopt_result.objective == pytest.approx(scipy_result.objective, rel=1e-2)
    problem = problem_for()
    np.testing.assert_allclose(nlopt_result.q, scipy_result.q, atol=np.radians(2.0))
    assert problem.max_distance(nlopt_result.z) == pytest.approx(problem.max_distance(scipy_result.z), abs=0.01)


@pytest.mark.parametrize("name", PENALTY)
def test_penalty_reports_the_path_violation_and_is_near_the_constrained_optimum(name: str) -> None:
    problem = problem_for()
    result, constrained = solved(name), solved("nlopt_slsqp")
    gap = problem.model.fk(result.q) - problem.context.path
    worst = float(np.max(np.sum(gap**2, axis=1)))
    # the violation reported is the one at z: worst squared distance beyond eps (0 when within it)
    assert result.max_violation == pytest.approx(max(0.0, worst - problem.eps), abs=1e-12)
    assert worst < 10 * problem.eps  # a weight of 1000 keeps the hand near the path
    weight = 1000.0

    def penalty_of(z: np.ndarray) -> float:
        return weight * float(np.sum((problem.model.fk(problem.maps.sample(z)) - problem.context.path) ** 2))

    # optimality both ways: penalty optimum beats the constrained point on the penalized objective ...
    assert result.objective + penalty_of(result.z) <= constrained.objective + penalty_of(constrained.z) + 1e-6
    # ... and, where the penalty optimum is feasible, the constrained optimum is no worse than it
    if worst <= problem.eps:
        assert constrained.objective <= result.objective * (1 + 1e-6)
    assert result.objective == pytest.approx(constrained.objective, rel=0.03)


def test_penalty_libraries_agree() -> None:
    assert solved("scipy_lbfgsb").objective == pytest.approx(solved("nlopt_lbfgs").objective, rel=1e-3)


def test_penalty_weight_is_an_option_of_the_penalty_formulation() -> None:
    """With weight 10000 instead of 1000 the result is the better one on the heavier penalized objective (the
    weight is used), and the hand ends nearer the path."""
    problem = problem_for()
    light = REGISTRY.create("solver", {"name": "levenberg_marquardt"}).solve(problem)
    heavy = REGISTRY.create("solver", {"name": "levenberg_marquardt", "weight": 1.0e4}).solve(problem)

    def squared_distances(result: SolveResult) -> float:
        return float(np.sum((problem.model.fk(result.q) - problem.context.path) ** 2))

    def penalized(result: SolveResult, weight: float) -> float:
        return result.objective + weight * squared_distances(result)

    assert penalized(heavy, 1.0e4) < penalized(light, 1.0e4)
    assert squared_distances(heavy) < squared_distances(light)


@pytest.mark.parametrize(
    "name, option, accepted",
    [
        (
            "interior_point",
            "ftol_rel",
            "tol, max_iter, acceptable_tol, acceptable_iter, mu_init, bound_push, mu_linear_decrease_factor, barrier_tol_factor",
        ),
        ("scipy_slsqp", "ftol_rel", "ftol, maxiter"),
        ("nlopt_slsqp", "maxiter", "ftol_rel, xtol_rel, maxeval"),
        ("gauss_newton_sqp", "tol", "ftol_rel, xtol_rel, max_iter"),
        ("levenberg_marquardt", "retries", "weight, limit_weight, ftol_rel, max_iter"),
        ("scipy_lbfgsb", "ftol_rel", "weight, limit_weight, ftol, gtol, maxiter"),
        ("nlopt_lbfgs", "max_iter", "weight, limit_weight, ftol_rel, maxeval"),
    ],
)
def test_an_option_a_solver_does_not_take_is_one_line_naming_what_it_takes(
    name: str, option: str, accepted: str
) -> None:
    with pytest.raises(UserError) as caught:
        REGISTRY.create("solver", {"name": name, option: 1})
    assert str(caught.value) == f"solver.{name}: unknown field(s) {option!r}; accepted: {accepted}"


@pytest.mark.parametrize(
    "old, library, new",
    [(old, library, new) for (old, library), new in REPLACEMENTS.items()],
)
def test_old_solver_names_name_their_replacement(old: str, library: str | None, new: str) -> None:
    config = {"name": old} if library is None else {"name": old, "library": library}
    with pytest.raises(UserError, match=rf"solver={old}.* is now solver={new} \(") as caught:
        REGISTRY.create("solver", config)
    assert "\n" not in str(caught.value) and "docs/solvers.md" in str(caught.value)


def test_unknown_old_library_raises_user_error() -> None:
    with pytest.raises(UserError, match=r"solver\.library 'snopt' is not known; accepted: interior_point, "):
        REGISTRY.create("solver", {"name": "sqp", "library": "snopt"})


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(name, marks=needs(name))
        for name in (
            "interior_point",
            "gauss_newton_sqp",
            "ipopt",
            "scipy_slsqp",
            "levenberg_marquardt",
            "scipy_lbfgsb",
        )
    ],
)
def test_the_callback_gets_every_iteration(name: str) -> None:
    """The trace a solver reports: one entry per iteration, ending at the result's objective (the penalty
    formulation: its penalized objective) and, for a converged constrained solve, at a feasible point."""
    problem = problem_for()
    trace: list[Iteration] = []
    result = REGISTRY.create("solver", {"name": name}).solve(problem, callback=trace.append)
    assert trace and all(isinstance(entry, Iteration) for entry in trace)
    assert abs(len(trace) - result.iterations) <= 1
    numbers = [entry.iteration for entry in trace]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
    assert all(entry.step >= 0 and entry.infeasibility >= 0 for entry in trace)
    if REGISTRY.get("solver", name).formulation is Formulation.CONSTRAINED:
        assert trace[-1].objective == pytest.approx(result.objective, rel=1e-3)
        assert result.success and trace[-1].infeasibility < 1e-3 * problem.eps
        assert trace[0].infeasibility > trace[-1].infeasibility
    else:
        assert trace[-1].objective >= result.objective


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda r: {"q": r.q + 1e-6}, r"result\.q vs problem\.maps\.sample"),
        (lambda r: {"z": r.z[:-1]}, r"result\.z must be an ndarray of shape \(18,\)"),
        (lambda r: {"objective": r.objective * 1.001}, r"result\.objective"),
        (lambda r: {"max_violation": r.max_violation + 1e-3}, r"result\.max_violation"),
        (lambda r: {"iterations": 3.0}, r"result\.iterations must be an int"),
        (lambda r: {"success": 1}, r"result\.success must be"),
        (lambda r: {"status": "CONVERGED"}, r"result\.status must be"),
        (lambda r: {"solve_seconds": -1.0}, r"result\.solve_seconds must be >= 0"),
    ],
    ids=["q", "z-shape", "objective", "max_violation", "iterations", "success", "status", "seconds"],
)
def test_result_check_catches_mistakes(change, message: str) -> None:
    result = solved("nlopt_slsqp")
    with pytest.raises(AssertionError, match=message):
        check_solver_result(replace(result, **change(result)), problem_for())


def test_result_check_catches_an_infeasible_success() -> None:
    problem = problem_for()
    z = problem.maps.z0
    result = replace(
        solved("nlopt_slsqp"),
        z=z,
        q=problem.maps.sample(z),
        objective=problem.objective(z)[0],
        max_violation=problem.max_violation(z),
        success=True,
    )
    with pytest.raises(AssertionError, match=r"success is True but a constraint is violated"):
        check_solver_result(result, problem)


def test_result_is_immutable() -> None:
    result = solved("nlopt_slsqp")
    with pytest.raises(AttributeError):
        result.solve_seconds = 0.0  # type: ignore[misc]
    assert isinstance(result.status, SolveStatus) and result.status is SolveStatus.CONVERGED
