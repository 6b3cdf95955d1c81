"""The fast path's optima against the plain path's (quality must not pay for speed).

The fast path is the default: ``solver=interior_point`` (the lifted interior point) and,
for the penalty form, ``solver=levenberg_marquardt``. The plain path is scipy
(SLSQP, L-BFGS-B) from the same initial guess, no scaling. The motion problems
have local minima close together (docs/performance.md, Local minima), so the
references are the best of several configurations.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from motionpred.framework.cli.main import predict
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config

#: At most this much above the reference optimum (issue 6: 1 %).
ABOVE = 1.01
#: Perturbed starts besides the initial guess, where a test solves from several starts.
RESTARTS = 4


@pytest.mark.slow
def test_seed_21dof_fast_path_is_within_1_percent_of_every_configuration(tmp_path: Path) -> None:
    """The seed's 21-DOF example: eps met at the 43 instants and within 10 eps on the 10x grid, and a
    displacement at most 1 % above the best of the SLSQP solvers and of 5 starts of the fast path."""
    seed = ["+experiment=seed_21dof_sqp", "plots=false"]
    fast = predict(composed_config(seed), tmp_path / "fast")
    assert fast["success"], fast["message"]
    assert fast["metrics"]["eps_met_at_instants"] and fast["metrics"]["eps_met_dense_10x"]
    candidates = [predict(composed_config([*seed, f"strategy.restarts={RESTARTS}"]), tmp_path / "restarts")]
    candidates += [
        predict(composed_config([*seed, f"solver={solver}"]), tmp_path / solver)
        for solver in ("scipy_slsqp", "nlopt_slsqp")
    ]
    best = min(outcome["metrics"]["objective"] for outcome in candidates if outcome["success"])
    assert fast["metrics"]["objective"] <= ABOVE * best


@pytest.mark.slow
def test_seed_15dof_penalty_fast_path_matches_lbfgsb(tmp_path: Path) -> None:
    """The seed's 15-DOF DOT example (165 design variables): Levenberg-Marquardt against scipy's L-BFGS-B."""
    seed = ["+experiment=seed_15dof_dot", "plots=false"]
    fast = predict(composed_config(seed), tmp_path / "fast")
    plain = predict(composed_config([*seed, "solver=scipy_lbfgsb"]), tmp_path / "plain")
    assert fast["metrics"]["objective"] <= ABOVE * plain["metrics"]["objective"]
    assert fast["metrics"]["objective"] == pytest.approx(plain["metrics"]["objective"], rel=1e-3)
    assert fast["metrics"]["max_distance_cm"] == pytest.approx(plain["metrics"]["max_distance_cm"], rel=1e-2)


#: Independent constrained solvers, each alone (no retries, fallback or path fit), whose best feasible optimum is the
#: reference: scipy's and nlopt's SLSQP and IPOPT itself on the lifted problem (where cyipopt is installed).
REFERENCES = ("scipy_slsqp", "nlopt_slsqp", *(("ipopt",) if importlib.util.find_spec("cyipopt") else ()))
ALONE = ["strategy.retries=0", "strategy.fallback=none", "strategy.path_fit=false"]


@pytest.mark.slow
@pytest.mark.parametrize("target", [(20, -65, 0), (20, -65, 25), (35, -65, 0)])
def test_fast_path_is_within_1_percent_of_the_reference_solvers_on_other_targets(target: tuple[int, int, int]) -> None:
    """Targets of ``+experiment=sweep_targets``: at most 1 % above the best optimum the reference solvers reach
    feasibly (which of them end feasible moves with round-off and the library's version: SLSQP's LSQ subproblem
    fails on many targets, so at least one of them must).

    The fast path solves from the initial guess and 4 perturbed starts (the problems have close local minima).
    """
    sweep = ["+experiment=sweep_targets", *(f"grid.{axis}={value}" for axis, value in zip("xyz", target))]
    references = [run(composed_config([*sweep, f"solver={solver}", *ALONE])).result for solver in REFERENCES]
    feasible = [result.objective for result in references if result.success]
    assert feasible, "; ".join(result.message for result in references)
    fast = run(composed_config([*sweep, f"strategy.restarts={RESTARTS}"])).result
    assert fast.success, fast.message
    assert fast.objective <= ABOVE * min(feasible)
