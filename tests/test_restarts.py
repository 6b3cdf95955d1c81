"""Multi-start (:mod:`motionpred.framework.numerics.restarts`): the best of the starts, reproducibly, and its config checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.cli.main import predict
from motionpred.framework.config.settings import Settings
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.restarts import solve_with_restarts
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solver import Solver, SolveResult, make_result
from motionpred.framework.testing import composed_config, small_problem


class ScriptedSolver(Solver):
    """Returns, start after start, results with the given objectives, success flags and violations (a test double)."""

    plugin_name = "scripted"

    def __init__(self, outcomes: list[tuple]) -> None:
        self.outcomes = list(outcomes)
        self.starts: list[np.ndarray] = []

    def solve(self, problem, z0=None) -> SolveResult:
        objective, success, *violation = self.outcomes[len(self.starts)]
        self.starts.append(np.array(z0, copy=True))
        result = make_result(problem, z0, "SCRIPTED", True, "scripted", len(self.starts), 1, 0.25)
        result.objective, result.success = objective, success
        result.max_violation = violation[0] if violation else 0.0
        return result


def test_no_restarts_is_one_plain_solve() -> None:
    problem = small_problem(n_time=21, seed=None)
    solver = REGISTRY.create("solver", {"name": "sqp"})
    plain_result = solver.solve(problem)
    result = solve_with_restarts(solver, problem, restarts=0)
    np.testing.assert_array_equal(result.z, plain_result.z)
    assert result.starts == [] and result.iterations == plain_result.iterations


def test_the_best_successful_start_is_kept_with_every_start_reported() -> None:
    problem = small_problem()
    solver = ScriptedSolver([(5.0, True), (3.0, False), (4.0, True), (6.0, True)])
    result = solve_with_restarts(solver, problem, restarts=3, scale=1e-3, seed=7)
    assert result.objective == 4.0 and result.success  # 3.0 is lower but unsuccessful
    assert result.iterations == 1 + 2 + 3 + 4 and result.evaluations == 4  # every start's counts together
    assert [start["objective"] for start in result.starts] == [5.0, 3.0, 4.0, 6.0]
    assert [start["success"] for start in result.starts] == [True, False, True, True]
    assert result.solve_seconds == pytest.approx(4 * 0.25)
    # the first start is the initial guess, the others are perturbed copies of it, reproducibly
    np.testing.assert_array_equal(solver.starts[0], problem.maps.z0)
    noise = np.array(solver.starts[1:]) - problem.maps.z0
    assert np.all(np.abs(noise) > 0) and 1e-4 < float(np.std(noise)) < 1e-2
    again = ScriptedSolver([(5.0, True)] * 4)
    solve_with_restarts(again, problem, restarts=3, scale=1e-3, seed=7)
    np.testing.assert_array_equal(np.array(again.starts), np.array(solver.starts))


def test_without_a_success_the_result_nearest_to_feasible_is_kept() -> None:
    problem = small_problem()
    outcomes = [(5.0, False, 1e-3), (2.0, False, 5e-2), (3.0, False, 1e-3)]
    result = solve_with_restarts(ScriptedSolver(outcomes), problem, restarts=2)
    assert not result.success and result.max_violation == 1e-3
    assert result.objective == 3.0  # of the two least violating, the lower objective


def test_restarts_with_a_real_solver_never_do_worse_than_one_start() -> None:
    problem = small_problem(n_time=21, seed=None)  # the solver contract tests' problem
    solver = REGISTRY.create("solver", {"name": "sqp"})
    single = solver.solve(problem)
    several = solve_with_restarts(solver, problem, restarts=2, scale=1e-2)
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
    with pytest.raises(UserError, match=rf"^{field} must be"):
        Settings.parse({"restarts": 0, "restart_scale": 1e-4, **settings})


def test_the_app_reports_every_start_in_result_json(tmp_path: Path) -> None:
    config = composed_config(["plots=false", "n_time=15", "restarts=2"])
    outcome = predict(config, tmp_path)
    record = json.loads((tmp_path / "result.json").read_text())
    assert record["metrics"]["starts"] == 3 and len(record["starts"]) == 3
    successful = [start["objective"] for start in record["starts"] if start["success"]]
    assert outcome["success"] and record["metrics"]["objective"] == pytest.approx(min(successful), rel=1e-12)
    assert record["metrics"]["solve_seconds"] == pytest.approx(sum(s["solve_seconds"] for s in record["starts"]))
