"""Every performance figure in one table, each beside a plain baseline measured in the same run.

Rows (with their targets; medians of repeated measurements):

* hand positions + Jacobians, 43 postures, santos21, numpy (<= 50 us); baseline: the plain
  4x4 DH chain (one 4x4 product per joint, as before the kinematics work). Beside it, the
  exact hand Hessian (``fk_hessian``, <= 150 us) against the finite-difference default.
* posture prediction, seed target (41, -55, 32) cm, santos21 (<= 5 ms): the pipeline's
  :func:`motionpred.framework.run.posture.predict_posture` (Newton's method, :mod:`motionpred.framework.numerics.posture_newton`);
  baseline: scipy SLSQP on the same problem from the neutral posture, exact gradients, no scaling.
* the seed 21-DOF example (default config: 84 design variables, 43 instants, eps met at
  every instant; <= 30 ms solve): the default solver; baseline ``solver=scipy_slsqp``
  (SLSQP from the seed's initial guess, no scaling).
* the seed 15-DOF example with the penalty solver (``+experiment=seed_15dof_dot``, 165
  design variables; <= 50 ms): the default penalty solver; baseline: the same penalty
  problem by scipy (L-BFGS-B, the seed's DOT role; SLSQP on a bounds-only problem is
  reported too when it gets anywhere).
* a ``sweep_targets``-style reach study of 1000 targets (a 10 x 10 x 10 grid in front of
  and beside the body) in one process (``motionpred.framework.run.batch.driver``, every target reported and
  feasible; <= 40 s wall); baseline: the same batch with ``solver=scipy_slsqp`` (SLSQP) on an
  evenly spread subset of the targets, its wall time scaled to the full count; beside it the same
  batch with ``warm_start=True`` (wall time, iterations incl. discarded warm attempts). ``--reach
  OVERRIDES`` changes the fast path's config (e.g. another solver while the default is slow).
* quality, default settings: the fast path's displacement against the best that any solver
  configuration (every solver plugin, constrained and penalty) finds from the
  seed's initial guess (<= 1 % above), eps met at every instant and on the 10x grid
  within 10 x eps (metrics of :func:`motionpred.framework.results.metrics.compute_metrics`).

Problems are built through :func:`motionpred.framework.run.pipeline.build_plugins` /
:func:`motionpred.framework.run.pipeline.build_problem` from configs composed by Hydra, as ``motionpred``
composes them. Timing a solve: the solver's ``solve`` on an already built problem
(``solve_seconds``), median of ``--repeats`` runs after one untimed warm-up run (fewer for a slow
baseline, at least 1), so that the compiled kernels' first-use cost is left out.

Run (one BLAS thread: the problems are small, and the machine is shared)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_performance.py [--quick] [--json FILE]

``--quick`` uses 100 targets for the reach study (baseline subset 10) and fewer repeats.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import asdict, dataclass, field, replace  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402
from bench_kinematics import median_time  # noqa: E402  (the script's folder is on sys.path)
from motionpred.framework.config.loading import load_model  # noqa: E402
from motionpred.framework.errors import UserError  # noqa: E402
from motionpred.framework.kinematics import dh  # noqa: E402
from motionpred.framework.model import KinematicModel  # noqa: E402
from motionpred.framework.registry import REGISTRY  # noqa: E402
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory  # noqa: E402
from motionpred.framework.run.batch.driver import default_workers, grid_targets, run_batch  # noqa: E402
from motionpred.framework.run.pipeline import END_POSTURE_TIGHTENING, build_plugins, build_problem  # noqa: E402
from motionpred.framework.run.posture import predict_posture  # noqa: E402
from motionpred.framework.run_record import Run  # noqa: E402
from motionpred.framework.solve_strategy import OLD_SOLVERS, SolveStrategy  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

SEED_TARGET = np.array([41.0, -55.0, 32.0])
#: The reach-study grid (cm): 10 x 10 x 10 = 1000 targets, and the --quick one (5 x 5 x 4 = 100).
REACH_GRID = ("20:56:4", "-65:-20:5", "0:45:5")
QUICK_GRID = ("20:52:8", "-65:-25:10", "0:45:15")
#: The reach-study target: 1000 targets within 40 s wall, every one feasible.
REACH_TARGETS, REACH_SECONDS = 1000, 40.0
#: The seed 21-DOF example's solve-time target (s).
SEED21_SECONDS = 30e-3


@dataclass
class Figure:
    """One row of the table: the fast path and the baseline, measured in this run."""

    name: str
    target: str
    unit: str
    fast: float
    baseline: float | None
    fast_counts: str = ""
    baseline_counts: str = ""
    met: bool | None = None
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float | None:
        return self.baseline / self.fast if self.baseline and self.fast else None


# ------------------------------------------------------------------ helpers


def median_call(call: Callable[[], object], repeats: int, min_repeat_s: float = 0.05) -> float:
    """Median over ``repeats`` of the mean time (s) of one call, each repeat running for at least ``min_repeat_s``."""
    return median_time(call, repeats, min_repeat_s)


@dataclass
class Solve:
    """A configuration's solve on its problem: median time, counts and the metrics of its (last) result."""

    overrides: list[str]
    seconds: float
    iterations: int
    evaluations: int
    metrics: dict[str, Any]
    message: str
    repeats: int

    @property
    def counts(self) -> str:
        return f"{self.iterations} it / {self.evaluations} ev"


def timed_solve(
    overrides: list[str], repeats: int, budget_s: float = 10.0, solve: Callable[[Any, Any], Any] | None = None
) -> Solve:
    """Build the problem of ``overrides`` once, solve it once untimed, then ``repeats`` times (fewer past
    ``budget_s``)."""
    config = composed_config(overrides)
    plugins = build_plugins(config)
    problem, target, posture_seconds = build_problem(config, plugins)
    solve = solve or (lambda p, pl: SolveStrategy.from_config(config, pl.solver).solve(p))
    result = solve(problem, plugins)  # warm-up: numba's kernels compile (or load from its cache) on first use
    times = []
    began = time.perf_counter()
    while len(times) < repeats and (not times or time.perf_counter() - began < budget_s):
        start = time.perf_counter()
        result = solve(problem, plugins)
        times.append(time.perf_counter() - start)
    result = replace(result, posture_seconds=posture_seconds, total_seconds=result.solve_seconds)
    run = Run(plugins=plugins, problem=problem, result=result, target=target)
    metrics = compute_metrics(run, dense_trajectory(run))
    return Solve(
        overrides,
        statistics.median(times),
        int(result.iterations),
        int(result.evaluations),
        metrics,
        result.message,
        len(times),
    )


def quality_flags(metrics: dict[str, Any]) -> tuple[bool, bool]:
    """eps met at every instant; on the 10x grid within 10 x eps."""
    return bool(metrics["eps_met_at_instants"]), bool(metrics["max_distance_dense_cm"] ** 2 <= 10 * metrics["eps_cm2"])


def machine() -> str:
    try:
        model = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        model = platform.processor() or "unknown"
    load = ", ".join(f"{value:.2f}" for value in os.getloadavg())
    return (
        f"machine: {model}, {os.cpu_count()} logical CPUs ({default_workers()} usable), load average {load}; "
        f"{platform.system()} {platform.release()}; Python {platform.python_version()}, numpy {np.__version__}; "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}"
    )


def log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ the figures


def kinematics_figures(repeats: int) -> list[Figure]:
    model = load_model("santos21")
    q = np.random.default_rng(0).uniform(model.lower, model.upper, (43, model.dof))
    table = model.table
    x_fast, j_fast = model.fk_jacobian(q)
    x_plain, j_plain, _ = dh._poses_hand_jacobian(table, q)
    agree = max(np.abs(x_fast - x_plain).max(), np.abs(j_fast - j_plain).max())
    fast = median_call(lambda: model.fk_jacobian(q), repeats)
    plain_chain = median_call(lambda: dh._poses_hand_jacobian(table, q), repeats)
    rows = [
        Figure(
            "FK + Jacobian, 43 postures, santos21 (numpy)",
            "<= 50 us",
            "us",
            1e6 * fast,
            1e6 * plain_chain,
            "",
            "plain 4x4 chain",
            fast <= 50e-6,
            f"max |fast - plain| {agree:.1e} cm",
        )
    ]
    hessian = median_call(lambda: model.fk_hessian(q), repeats)
    differenced = median_call(lambda: KinematicModel._hand_hessians(model, q), max(3, repeats // 3))
    error = np.abs(model.fk_hessian(q) - KinematicModel._hand_hessians(model, q)).max()
    rows.append(
        Figure(
            "FK Hessian (fk_hessian), 43 postures, santos21",
            "<= 150 us",
            "us",
            1e6 * hessian,
            1e6 * differenced,
            "",
            "central differences",
            hessian <= 150e-6,
            f"max |exact - differences| {error:.1e}",
        )
    )
    weights = np.random.default_rng(1).normal(size=(43, 3))
    contracted = median_call(lambda: model.fk_hessian(q, weights), repeats)
    rows.append(Figure("  contracted with weights (T, 3) -> (T, n, n)", "", "us", 1e6 * contracted, None))
    return rows


def scipy_posture(model: KinematicModel, target: np.ndarray, eps: float) -> tuple[np.ndarray, int, int]:
    """The plain baseline of posture prediction: scipy SLSQP from the neutral posture, exact gradients."""
    w, neutral = model.weights, model.neutral
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def kinematics(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = q.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = model.fk_jacobian(q)
        return cache[key]

    def objective(q: np.ndarray) -> tuple[float, np.ndarray]:
        diff = q - neutral
        return float(np.sum(w * diff * diff)), 2.0 * w * diff

    def reach(q: np.ndarray) -> float:
        x, _ = kinematics(q)
        return float(eps - np.sum((x - target) ** 2))

    def reach_jacobian(q: np.ndarray) -> np.ndarray:
        x, jac = kinematics(q)
        return -2.0 * (x - target) @ jac

    result = minimize(
        objective,
        neutral.copy(),
        jac=True,
        method="SLSQP",
        bounds=list(zip(model.lower, model.upper)),
        constraints=[{"type": "ineq", "fun": reach, "jac": reach_jacobian}],
        options={"maxiter": 1000, "ftol": 1e-12},
    )
    return result.x, int(result.nit), int(result.nfev)


def posture_figure(repeats: int) -> Figure:
    model = load_model("santos21")
    eps = float(composed_config([])["eps"])

    def predict() -> Any:  # as motionpred.framework.run.pipeline.build_problem calls it for the final posture
        return predict_posture(model, SEED_TARGET, eps, aim=END_POSTURE_TIGHTENING)

    fast_result = predict()
    fast = median_call(predict, repeats, 0.2)
    aimed = END_POSTURE_TIGHTENING * eps
    q_plain, iterations, evaluations = scipy_posture(model, SEED_TARGET, aimed)
    plain_time = median_call(lambda: scipy_posture(model, SEED_TARGET, aimed), max(3, repeats // 2), 0.2)
    objective = float(np.sum(model.weights * (q_plain - model.neutral) ** 2))
    gap = float(np.linalg.norm(model.fk(q_plain) - SEED_TARGET))
    return Figure(
        "Posture prediction, seed target, santos21",
        "<= 5 ms",
        "ms",
        1e3 * fast,
        1e3 * plain_time,
        f"{fast_result.evaluations} ev",
        f"{iterations} it / {evaluations} ev",
        fast <= 5e-3,
        f"objective {fast_result.objective:.6g} (baseline {objective:.6g}); distance "
        f"{10 * fast_result.distance:.2g} mm (baseline {10 * gap:.2g} mm)",
    )


def seed21_figures(repeats: int) -> tuple[list[Figure], dict[str, Any]]:
    fast = timed_solve([], repeats)
    plain_solve = timed_solve(["solver=scipy_slsqp"], repeats, budget_s=15.0)
    instants, dense = quality_flags(fast.metrics)
    rows = [
        Figure(
            "Seed 21-DOF example solve (84 vars, 43 instants)",
            f"<= {1e3 * SEED21_SECONDS:g} ms",
            "ms",
            1e3 * fast.seconds,
            1e3 * plain_solve.seconds,
            fast.counts,
            plain_solve.counts,
            fast.seconds <= SEED21_SECONDS and instants,
            f"eps met at every instant: fast {instants}, baseline {plain_solve.metrics['eps_met_at_instants']}; "
            f"{fast.message}",
        )
    ]
    # quality: every solver configuration of the project from the seed's initial guess
    configurations = [[f"solver={name}"] for name in REGISTRY.names("solver") if name not in OLD_SOLVERS]
    found = []
    for overrides in configurations:
        try:
            solved = timed_solve(overrides, 1)
        except UserError as error:  # pragma: no cover - a library not installed
            log(f"  quality: {' '.join(overrides)} skipped: {error}")
            continue
        found.append(solved)
        log(
            f"  quality: {' '.join(overrides):40s} displacement {solved.metrics['displacement']:.6f}  eps met "
            f"{solved.metrics['eps_met_at_instants']}  {1e3 * solved.seconds:.0f} ms"
        )
    feasible = [solved for solved in found + [fast, plain_solve] if solved.metrics["eps_met_at_instants"]]
    best = min(feasible, key=lambda solved: solved.metrics["displacement"])
    excess = fast.metrics["displacement"] / best.metrics["displacement"] - 1.0
    rows.append(
        Figure(
            "Quality: displacement above the best configuration",
            "<= 1 %",
            "%",
            100 * excess,
            None,
            f"{fast.metrics['displacement']:.6f}",
            f"best {best.metrics['displacement']:.6f}",
            excess <= 0.01,
            f"best: {' '.join(best.overrides) or 'default config'}",
        )
    )
    rows.append(
        Figure(
            "Quality: eps met at every instant (43)",
            "yes",
            "",
            float(instants),
            None,
            f"max {10 * fast.metrics['max_distance_cm']:.4f} mm",
            f"sqrt(eps) {10 * math.sqrt(fast.metrics['eps_cm2']):.4f} mm",
            instants,
        )
    )
    rows.append(
        Figure(
            "Quality: 10x grid within 10 x eps",
            "yes",
            "",
            float(dense),
            None,
            f"max {10 * fast.metrics['max_distance_dense_cm']:.4f} mm",
            f"sqrt(10 eps) {10 * math.sqrt(10 * fast.metrics['eps_cm2']):.4f} mm",
            dense,
        )
    )
    quality = {
        "configurations": [
            {
                "overrides": s.overrides,
                "displacement": s.metrics["displacement"],
                "eps_met_at_instants": s.metrics["eps_met_at_instants"],
                "solve_seconds": s.seconds,
                "message": s.message,
            }
            for s in found
        ]
    }
    return rows, quality


def seed15_figure(repeats: int) -> Figure:
    experiment = ["+experiment=seed_15dof_dot"]
    fast = timed_solve(experiment, repeats)
    plain_solve = timed_solve(experiment + ["solver=scipy_lbfgsb"], repeats, budget_s=15.0)

    def slsqp(problem, plugins):  # SLSQP on the same bounds-only penalty problem, from the seed's guess
        from motionpred.framework.solver import SolverOutcome, SolveStatus, make_result

        bounds = list(
            zip(
                np.where(np.isfinite(problem.maps.lower), problem.maps.lower, None),
                np.where(np.isfinite(problem.maps.upper), problem.maps.upper, None),
            )
        )
        start = np.clip(problem.maps.z0, problem.maps.lower, problem.maps.upper)
        began = time.perf_counter()
        result = minimize(
            problem.objective, start, jac=True, method="SLSQP", bounds=bounds, options={"maxiter": 3000, "ftol": 1e-10}
        )
        status = SolveStatus.CONVERGED if result.success else SolveStatus.FAILED
        outcome = SolverOutcome(result.x, status, f"scipy SLSQP: {result.message}", int(result.nit), int(result.nfev))
        return make_result(problem, outcome, time.perf_counter() - began)

    slsqp_solve = timed_solve(experiment, max(1, repeats // 2), budget_s=15.0, solve=slsqp)
    return Figure(
        "Seed 15-DOF example, penalty solver (165 vars)",
        "<= 50 ms",
        "ms",
        1e3 * fast.seconds,
        1e3 * plain_solve.seconds,
        fast.counts,
        plain_solve.counts + " (L-BFGS-B)",
        fast.seconds <= 50e-3,
        f"objective fast {fast.metrics['objective']:.6g}, L-BFGS-B {plain_solve.metrics['objective']:.6g}, "
        f"SLSQP {slsqp_solve.metrics['objective']:.6g} in {1e3 * slsqp_solve.seconds:.0f} ms "
        f"({slsqp_solve.counts}: {slsqp_solve.message}); max distance fast "
        f"{10 * fast.metrics['max_distance_cm']:.3f} mm",
    )


def reach_figure(quick: bool, workers: int, baseline_targets: int, overrides: list[str]) -> Figure:
    grid = QUICK_GRID if quick else REACH_GRID
    targets = grid_targets(*grid)
    config = composed_config(["+experiment=sweep_targets", *overrides])
    began = time.perf_counter()
    summary = run_batch(config, targets, workers=workers)
    wall = time.perf_counter() - began
    counts = summary["status"].value_counts().to_dict()
    solved = summary[summary["status"].isin(["success", "not_converged"])]
    messages = summary["message"].fillna("").astype(str)
    retried, fell_back = (
        int(messages.str.contains("then retry").sum()),
        int(messages.str.contains("then scipy SLSQP|then nlopt LD_SLSQP").sum()),
    )
    began = time.perf_counter()
    warm = run_batch(config, targets, workers=workers, warm_start=True)
    warm_wall = time.perf_counter() - began
    warm_counts = warm["status"].value_counts().to_dict()
    cold_iterations = float(summary["iterations"].sum())
    warm_iterations = float(warm["iterations"].sum() + warm["discarded_iterations"].fillna(0).sum())
    subset = targets[np.linspace(0, len(targets) - 1, baseline_targets).round().astype(int)]
    plain_config = composed_config(["+experiment=sweep_targets", *overrides, "solver=scipy_slsqp"])
    began = time.perf_counter()
    plain_summary = run_batch(plain_config, subset, workers=workers)
    plain_wall = (time.perf_counter() - began) * len(targets) / len(subset)
    plain_counts = plain_summary["status"].value_counts().to_dict()
    reported = len(summary) == len(targets)
    feasible = int((summary["status"] == "success").sum()) == len(targets)
    name = f"Reach study, {len(targets)} targets, one process ({workers} workers)"
    allowed = REACH_SECONDS * len(targets) / REACH_TARGETS  # the --quick grid: the same time per target
    return Figure(
        name,
        f"<= {allowed:g} s",
        "s",
        wall,
        plain_wall,
        f"{int(solved['iterations'].median()) if len(solved) else 0} it med.",
        f"{len(subset)} targets x {len(targets) // len(subset)}",
        wall <= allowed and reported and feasible,
        f"every target reported: {reported}; every target feasible: {feasible}; fast {counts} ({retried} retried from perturbed starts, "
        f"{fell_back} also ran the fallback library); baseline subset {plain_counts}; "
        f"per target (medians): solve {1e3 * solved['solve_seconds'].median():.1f} ms, posture "
        f"prediction {1e3 * solved['posture_seconds'].median():.1f} ms, all "
        f"{1e3 * solved['total_seconds'].median():.1f} ms; config {' '.join(overrides) or 'default'}; "
        f"warm start (batch.warm_start=true): {warm_wall:.1f} s wall ({wall / warm_wall:.2f}x), "
        f"iterations {warm_iterations:.0f} vs {cold_iterations:.0f} cold "
        f"({warm_iterations / cold_iterations:.2f}x), {warm_counts}, starts "
        f"{warm['start'].value_counts().to_dict()}",
        {
            "grid": grid,
            "status_counts": counts,
            "retried": retried,
            "fallback": fell_back,
            "baseline_status_counts": plain_counts,
            "warm_wall_s": warm_wall,
            "warm_status_counts": warm_counts,
            "cold_iterations": cold_iterations,
            "warm_iterations": warm_iterations,
        },
    )


# ------------------------------------------------------------------ the table


def table(rows: list[Figure]) -> str:
    head = (
        f"{'figure':<58} {'target':>10} {'fast':>10} {'counts':>20} {'baseline':>10} {'counts':>26} {'ratio':>8}  met"
    )
    lines = [head, "-" * len(head)]
    for row in rows:
        unit = f" {row.unit}" if row.unit and row.unit != "%" else ("%" if row.unit == "%" else "")
        if row.unit == "":
            fast = "yes" if row.fast else "NO"
        else:
            fast = f"{_number(row.fast)}{unit}"
        baseline = "" if row.baseline is None else f"{_number(row.baseline)}{unit}"
        ratio = "" if row.ratio is None else f"{row.ratio:.1f}x"
        met = "" if row.met is None else ("yes" if row.met else "NO")
        lines.append(
            f"{row.name:<58} {row.target:>10} {fast:>10} {row.fast_counts:>20} {baseline:>10} "
            f"{row.baseline_counts:>26} {ratio:>8}  {met}"
        )
        if row.note:
            lines.append(f"{'':<4}{row.note}")
    return "\n".join(lines)


def _number(value: float) -> str:
    return f"{value:.0f}" if abs(value) >= 1000 else f"{value:.3g}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="100 reach targets (baseline 10), fewer repeats")
    parser.add_argument("--repeats", type=int, default=None, help="repeats per timing (default 15, quick 7)")
    parser.add_argument("--solve-repeats", type=int, default=None, help="repeats per solve (default 5, quick 3)")
    parser.add_argument("--workers", type=int, default=default_workers(), help="reach-study worker processes")
    parser.add_argument(
        "--baseline-targets", type=int, default=None, help="targets of the reach-study baseline (default 40, quick 10)"
    )
    parser.add_argument(
        "--reach",
        nargs="*",
        default=[],
        metavar="OVERRIDE",
        help="extra config overrides for the reach study (e.g. solver=nlopt_slsqp)",
    )
    parser.add_argument(
        "--skip",
        nargs="*",
        default=[],
        choices=["kinematics", "posture", "seed21", "seed15", "reach"],
        help="leave out these figures",
    )
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = parser.parse_args()
    repeats = args.repeats or (7 if args.quick else 15)
    solve_repeats = args.solve_repeats or (3 if args.quick else 5)
    baseline_targets = args.baseline_targets or (10 if args.quick else 40)

    print(machine(), flush=True)
    rows: list[Figure] = []
    extra: dict[str, Any] = {}
    if "kinematics" not in args.skip:
        log("kinematics ...")
        rows += kinematics_figures(repeats)
    if "posture" not in args.skip:
        log("posture prediction ...")
        rows.append(posture_figure(repeats))
    if "seed21" not in args.skip:
        log("seed 21-DOF example and quality ...")
        seed_rows, extra["quality"] = seed21_figures(solve_repeats)
        rows += seed_rows
    if "seed15" not in args.skip:
        log("seed 15-DOF example ...")
        rows.append(seed15_figure(solve_repeats))
    if "reach" not in args.skip:
        log("reach study ...")
        rows.append(reach_figure(args.quick, args.workers, baseline_targets, args.reach))
    print()
    print(table(rows))
    print(
        f"\n(medians; ratio = baseline / fast; load average at the end "
        f"{', '.join(f'{v:.2f}' for v in os.getloadavg())})"
    )
    if args.json:
        args.json.write_text(
            json.dumps({"machine": machine(), "figures": [asdict(row) for row in rows], **extra}, indent=2, default=str)
        )


if __name__ == "__main__":
    main()
