"""Restarts (:class:`motionpred.framework.solve_strategy.SolveStrategy`): the best of the starts, reproducibly, and
the settings' checks."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.cli.main import predict
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solve_strategy import RESTART_SEED, SolveStrategy, StrategySettings, perturbed_starts
from motionpred.framework.solver import Solver, SolveResult, SolverOutcome, SolveStatus, make_result
from motionpred.framework.testing import composed_config, small_problem

#: Restarts alone: no retries, fallback or path fit.
ALONE = {"retries": 0, "fallback": "none", "path_fit": False}


class ScriptedSolver(Solver):
    """Returns, start after start, results with the given objectives, success flags and violations (a test double)."""

    plugin_name = "scripted"

    def __init__(self, outcomes: list[tuple]) -> None:
        self.outcomes = list(outcomes)
        self.starts: list[np.ndarray] = []

    def solve(self, problem, z0=None, callback=None) -> SolveResult:
        objective, success, *violation = self.outcomes[len(self.starts)]
        self.starts.append(np.array(z0, copy=True))
        outcome = SolverOutcome(z0, SolveStatus.CONVERGED, "scripted", len(self.starts), 1)
        result = make_result(problem, outcome, 0.25)
        return replace(result, objective=objective, success=success, max_violation=violation[0] if violation else 0.0)


def restarted(solver: Solver, restarts: int, scale: float = 1e-4) -> SolveStrategy:
    return SolveStrategy(solver, StrategySettings(restarts=restarts, restart_scale=scale, **ALONE))


def test_no_restarts_is_one_plain_solve() -> None:
    problem = small_problem(n_time=21, seed=None)
    solver = REGISTRY.create("solver", {"name": "interior_point"})
    plain_result = solver.solve(problem)
    result = SolveStrategy(solver).solve(problem)
    np.testing.assert_array_equal(result.z, plain_result.z)
    assert result.starts == () and result.iterations == plain_result.iterations


def test_the_best_successful_start_is_kept_with_every_start_reported() -> None:
    problem = small_problem()
    solver = ScriptedSolver([(5.0, True), (3.0, False), (4.0, True), (6.0, True)])
    result = restarted(solver, 3, 1e-3).solve(problem)
    assert result.objective == 4.0 and result.success  # 3.0 is lower but unsuccessful
    assert result.iterations == 1 + 2 + 3 + 4 and result.evaluations == 4  # every start's counts together
    assert [start["objective"] for start in result.starts] == [5.0, 3.0, 4.0, 6.0]
    assert [start["success"] for start in result.starts] == [True, False, True, True]
    assert result.solve_seconds == pytest.approx(4 * 0.25)
    # the first start is the initial guess, the others are perturbed copies of it, reproducibly
    np.testing.assert_array_equal(solver.starts[0], problem.maps.z0)
    noise = np.array(solver.starts[1:]) - problem.maps.z0
    assert np.all(np.abs(noise) > 0) and 1e-4 < float(np.std(noise)) < 1e-2
    expected = np.clip(perturbed_starts(problem.maps.z0, 3, 1e-3, RESTART_SEED), problem.maps.lower, problem.maps.upper)
    np.testing.assert_array_equal(np.array(solver.starts[1:]), expected)


def test_without_a_success_the_result_nearest_to_feasible_is_kept() -> None:
    problem = small_problem()
    outcomes = [(5.0, False, 1e-3), (2.0, False, 5e-2), (3.0, False, 1e-3)]
    result = restarted(ScriptedSolver(outcomes), 2).solve(problem)
    assert not result.success and result.max_violation == 1e-3
    assert result.objective == 3.0  # of the two least violating, the lower objective


def test_restarts_with_a_real_solver_never_do_worse_than_one_start() -> None:
    problem = small_problem(n_time=21, seed=None)  # the solver contract tests' problem
    solver = REGISTRY.create("solver", {"name": "interior_point"})
    single = SolveStrategy(solver).solve(problem)
    several = SolveStrategy(solver, StrategySettings(restarts=2, restart_scale=1e-2)).solve(problem)
    assert single.success and several.success
    assert several.objective <= single.objective
    assert len(several.starts) == 3
    assert several.objective == min(start["objective"] for start in several.starts if start["success"])


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"restarts": -1}, "restarts"),
        ({"restarts": 1.5}, "restarts"),
        ({"restarts": True}, "restarts"),
        ({"restart_scale": 0}, "restart_scale"),
        ({"restart_scale": "big"}, "restart_scale"),
    ],
)
def test_bad_settings_are_user_errors_naming_the_field(settings: dict, field: str) -> None:
    with pytest.raises(UserError, match=rf"^strategy\.{field} must be"):
        StrategySettings.from_config({"strategy": settings})


def test_the_app_reports_every_start_in_result_json(tmp_path: Path) -> None:
    config = composed_config(["plots=false", "n_time=15", "strategy.restarts=2"])
    outcome = predict(config, tmp_path)
    record = json.loads((tmp_path / "result.json").read_text())
    assert record["metrics"]["starts"] == 3 and len(record["starts"]) == 3
    successful = [start["objective"] for start in record["starts"] if start["success"]]
    assert outcome["success"] and record["metrics"]["objective"] == pytest.approx(min(successful), rel=1e-12)
    assert record["metrics"]["solve_seconds"] == pytest.approx(sum(s["solve_seconds"] for s in record["starts"]))
