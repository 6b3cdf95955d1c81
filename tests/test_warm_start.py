"""Warm starts of reach studies: the neighbour's motion shifted to the new end postures, the cold start as fallback."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.batch.solve import WarmSolve
from motionpred.framework.run.batch.warm_start import COLD, COLD_AFTER_WARM, WARM, WarmStarts
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.solve_strategy import SolveStrategy, StrategySettings
from motionpred.framework.solver import Solver, SolveResult, SolveStatus
from motionpred.framework.testing import composed_config
from motionpred.framework.trajectory import TrajectoryMaps

OVERRIDES = ["n_time=9", "plots=false"]


def _maps(z0, lower=-1.0, upper=1.0) -> TrajectoryMaps:
    z0 = np.asarray(z0, dtype=float)
    return TrajectoryMaps(
        times=np.zeros(1),
        basis=np.zeros((4, 1, 1)),
        offset=np.zeros((4, 1, z0.size)),
        z0=z0,
        lower=np.full(z0.size, lower),
        upper=np.full(z0.size, upper),
        sampled_limits=False,
    )


def test_the_start_is_the_nearest_solved_deviation_on_the_new_initial_guess_clipped_to_the_bounds():
    starts = WarmStarts()
    assert starts.start(np.zeros(3), _maps([0.0, 0.0])) is None
    starts.add(np.array([0.0, 0.0, 0.0]), _maps([0.1, 0.2]), np.array([0.3, 0.1]))  # deviation (0.2, -0.1)
    starts.add(np.array([10.0, 0.0, 0.0]), _maps([0.5, 0.5]), np.array([0.4, 0.9]))  # deviation (-0.1, 0.4)
    np.testing.assert_allclose(starts.start(np.array([2.0, 1.0, 0.0]), _maps([0.0, 0.0])), [0.2, -0.1])
    np.testing.assert_allclose(starts.start(np.array([8.0, 0.0, 0.0]), _maps([-0.95, 0.7])), [-1.0, 1.0])


class _Scripted(Solver):
    """Succeeds only from the problem's cold initial guess; 7 iterations from any other start, 3 from it."""

    plugin_name = "scripted"

    def __init__(self, cold_z0: np.ndarray, always: bool = False) -> None:
        self.cold_z0, self.always, self.starts = cold_z0, always, []

    def solve(self, problem, z0=None, callback=None):
        start = problem.maps.z0 if z0 is None else z0
        self.starts.append(start.copy())
        cold = np.array_equal(start, self.cold_z0)
        return SolveResult(
            z=start + 1e-3,
            q=np.zeros((1, 1)),
            status=SolveStatus.CONVERGED,
            success=cold or self.always,
            message="",
            iterations=3 if cold else 7,
            evaluations=1,
            objective=1.0,
            max_violation=0.0 if cold or self.always else 1.0,
            solve_seconds=0.5 if cold else 2.0,
        )


def alone(solver: Solver) -> SolveStrategy:
    """``solver`` with no restarts, retries, fallback or path fit."""
    return SolveStrategy(solver, StrategySettings(retries=0, fallback="none", path_fit=False))


@pytest.fixture(scope="module")
def problem():
    config = composed_config(OVERRIDES)
    return build_problem({**config, "target": [35.0, -45.0, 20.0]}, build_plugins(config))[0]


def test_a_failed_warm_start_falls_back_to_the_cold_start(problem):
    starts = WarmStarts()
    starts.add(np.array([35.0, -45.0, 25.0]), problem.maps, problem.maps.z0 + 0.01)
    solver = _Scripted(problem.maps.z0)
    attempt = WarmSolve(starts, [35.0, -45.0, 20.0])
    solved, result = attempt(alone(solver), problem)
    start, discarded = attempt.start, attempt.discarded
    expected_warm = np.clip(problem.maps.z0 + 0.01, problem.maps.lower, problem.maps.upper)
    np.testing.assert_array_equal(solver.starts[0], expected_warm)
    np.testing.assert_array_equal(solver.starts[1], problem.maps.z0)
    assert (start, discarded, result.iterations, result.solve_seconds) == (COLD_AFTER_WARM, 7, 3, 2.5)
    assert solved is problem and result.success
    assert len(starts.targets) == 2  # the success is a neighbour for the next target


def test_a_warm_start_that_succeeds_is_kept_and_its_problem_starts_there(problem):
    starts = WarmStarts()
    starts.add(np.array([35.0, -45.0, 25.0]), problem.maps, problem.maps.z0 + 0.01)
    solver = _Scripted(problem.maps.z0, always=True)
    attempt = WarmSolve(starts, [35.0, -45.0, 20.0])
    solved, result = attempt(alone(solver), problem)
    start, discarded = attempt.start, attempt.discarded
    assert (start, discarded, result.iterations, len(solver.starts)) == (WARM, 0, 7, 1)
    np.testing.assert_array_equal(solved.maps.z0, solver.starts[0])
    np.testing.assert_array_equal(problem.maps.z0, solver.cold_z0)  # the cold problem is left as it was


def test_a_warm_started_batch_starts_each_task_cold_and_the_rest_from_neighbours():
    config = composed_config(OVERRIDES)
    targets = batch.grid_targets("30:40:5", "-50", "15:25:5")
    summary = batch.run_batch(config, targets, workers=1, chunk=3, warm_start=True)
    assert summary["status"].tolist() == ["success"] * 9
    assert summary["eps_met_at_instants"].all()
    assert summary["start"].iloc[[0, 3, 6]].tolist() == [COLD] * 3
    assert set(summary["start"].drop([0, 3, 6])) <= {WARM, COLD_AFTER_WARM}
    cold = batch.run_batch(config, targets, workers=1, chunk=3)
    assert "start" not in cold.columns
    np.testing.assert_allclose(summary["displacement"], cold["displacement"], rtol=0.1)  # nearby local optima
