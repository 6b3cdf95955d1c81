"""The library adapter: nlopt and scipy on a problem with a known optimum, one meaning of converged."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from motionpred.framework.numerics.optimizers import nlopt_minimize, scipy_minimize
from motionpred.framework.solver import SolveStatus

LOWER, UPPER = np.full(2, -5.0), np.full(2, 5.0)


def bowl(x: np.ndarray) -> tuple[float, np.ndarray]:
    """(x0 - 1)^2 + (x1 - 2)^2: its minimum under x0 + x1 <= 1 is (0, 1), value 2 (the projection of (1, 2))."""
    gap = x - np.array([1.0, 2.0])
    return float(gap @ gap), 2.0 * gap


def half_plane(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x0 + x1 - 1 <= 0."""
    return np.array([x[0] + x[1] - 1.0]), np.array([[1.0, 1.0]])


@pytest.mark.parametrize(
    "solve",
    [
        lambda: nlopt_minimize(
            "LD_SLSQP", bowl, np.array([3.0, -4.0]), LOWER, UPPER, [(half_plane, 1e-10)], ftol_rel=1e-12, xtol_rel=1e-12
        ),
        lambda: scipy_minimize("SLSQP", bowl, np.array([3.0, -4.0]), LOWER, UPPER, [half_plane], ftol=1e-12),
    ],
    ids=["nlopt", "scipy"],
)
def test_a_constrained_minimum_is_found_and_reported_converged(solve) -> None:
    outcome = solve()
    assert outcome.converged
    np.testing.assert_allclose(outcome.z, [0.0, 1.0], atol=1e-6)
    assert outcome.evaluations >= 2 and outcome.iterations >= 1


def test_bounds_clip_the_start_and_bind_the_optimum() -> None:
    # unconstrained, the bowl's minimum (1, 2) lies outside x1 <= 1.5: L-BFGS ends on the bound
    upper = np.array([5.0, 1.5])
    for outcome in (
        nlopt_minimize("LD_LBFGS", bowl, np.array([9.0, 9.0]), LOWER, upper, ftol_rel=1e-14),
        scipy_minimize("L-BFGS-B", bowl, np.array([9.0, 9.0]), LOWER, upper, ftol=1e-14, gtol=1e-10),
    ):
        assert outcome.converged, outcome.message
        np.testing.assert_allclose(outcome.z, [1.0, 1.5], atol=1e-6)


def test_an_evaluation_limit_is_not_convergence() -> None:
    outcome = nlopt_minimize(
        "LD_SLSQP", bowl, np.array([3.0, -4.0]), LOWER, UPPER, [(half_plane, 1e-10)], ftol_rel=1e-15, max_evaluations=2
    )
    assert not outcome.converged and outcome.status is SolveStatus.MAXITER_REACHED and outcome.evaluations == 2
    assert outcome.message == "nlopt LD_SLSQP: MAXEVAL_REACHED"


def test_scipy_without_constraints_does_not_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        outcome = scipy_minimize("L-BFGS-B", bowl, np.zeros(2), LOWER, UPPER, ftol=1e-14)
    assert outcome.converged and outcome.status is SolveStatus.CONVERGED
    assert outcome.message.startswith("scipy L-BFGS-B (status 0): ")


def test_scipy_reports_each_iterate_and_its_iteration_limit() -> None:
    """The per-iterate callback sees as many iterates as scipy counts iterations; its limit is MAXITER_REACHED."""
    seen: list[np.ndarray] = []
    outcome = scipy_minimize("L-BFGS-B", bowl, np.array([9.0, 9.0]), LOWER, UPPER, ftol=1e-14, on_iterate=seen.append)
    assert outcome.converged and len(seen) == outcome.iterations
    np.testing.assert_allclose(seen[-1], outcome.z, atol=1e-12)
    limited = scipy_minimize("SLSQP", bowl, np.array([3.0, -4.0]), LOWER, UPPER, [half_plane], max_iter=1, ftol=1e-15)
    assert limited.status is SolveStatus.MAXITER_REACHED and not limited.converged
