"""How a run uses a solver: restarts, retries, objective scales, a fallback solver, the path fit and warm starts.

A solver plugin solves a problem once, from one start (:class:`motionpred.framework.solver.Solver`).
Motion problems have close local minima, and which one a solver reaches can change with
perturbations of the start far below any physical meaning (docs/performance.md, Local minima); a
run that crawls along the path's tube to its iteration limit from one start usually converges
from a start a hair away. :class:`SolveStrategy` wraps any solver with what makes the reported
optimum less a matter of chance, from the config node ``strategy:`` (docs/solvers.md):

* ``restarts``: also solve from this many copies of the start perturbed by ``restart_scale``
  (seeded), keep the best of all starts;
* for each start, ``objective_scales``: solve with the objective times each scale (solvers whose
  ``objective_scaling`` is true: the barrier's path depends on it), keep the best;
* where that attempt fails, ``retries``: solve again from up to this many copies of the start
  perturbed by ``retry_scale`` (another seed), the first that does not fail ends them;
* where those fail, ``fallback``: solve again from the start by another solver plugin (with its defaults;
  not where it is the solver's own plugin, which would repeat the first attempt);
* where all fail, ``path_fit``: fit the hand to the path by least squares (:func:`path_fit`); where
  the fit meets the path, the solver solves again from it, else the fit is kept when it is nearer to
  feasible than every attempt.

An attempt fails where it does not succeed (converged, every constraint met); for a solver of the
penalty formulation, which does not impose the path, where it does not converge. The best result
is kept (:func:`motionpred.framework.solver.ranking`); its message names every attempt in turn, and
its iterations, evaluations and solve time are those of all attempts together: this module is the
only place they are summed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

import numpy as np
from motionpred.framework.checks import non_negative_integer, positive
from motionpred.framework.config.limits import MAX_RESTARTS, MAX_RETRIES
from motionpred.framework.config.settings import at_most
from motionpred.framework.errors import UserError
from motionpred.framework.measures import SquaredPathDistance
from motionpred.framework.numerics.kernel_timing import kernel_seconds
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.solver import (
    Formulation,
    Iteration,
    Solver,
    SolveResult,
    SolverOutcome,
    SolveStatus,
    make_result,
    ranking,
    start_of,
)

#: The config node of the settings.
NODE = "strategy"
#: ``strategy.fallback`` for no fallback.
NO_FALLBACK = "none"
#: Seed of the restarts' perturbations.
RESTART_SEED = 0
#: Seed of the retries' perturbations: not the seed of the restarts (0) or of the benchmarks (1), so that a
#: retry never repeats the start of another restart.
RETRY_SEED = 2004
#: Where ``retries``, ``fallback`` and ``path_fit`` are null: their value for each formulation. The penalty
#: formulation solves once, as the seed's DOT runs.
RESCUE_DEFAULTS: dict[Formulation, tuple[int, str, bool]] = {
    Formulation.CONSTRAINED: (2, "scipy_slsqp", True),
    Formulation.PENALTY: (0, NO_FALLBACK, False),
}
#: The old spellings of the settings, and their new ones.
RENAMED: dict[str, str] = {
    "restarts": "strategy.restarts",
    "restart_scale": "strategy.restart_scale",
    "solver.retries": "strategy.retries",
    "solver.retry_scale": "strategy.retry_scale",
    "solver.fallback": "strategy.fallback",
    "solver.path_fit": "strategy.path_fit",
    "solver.objective_scales": "strategy.objective_scales",
}
#: The old ``solver.fallback`` values, and the solver plugins they name now.
OLD_FALLBACKS: dict[str, str] = {"scipy": "scipy_slsqp", "nlopt": "nlopt_slsqp"}
#: The solver names of the old spellings (``solver=sqp``, ``solver=penalty``), which report their new ones.
OLD_SOLVERS = ("sqp", "penalty")
#: Old fields with no one new spelling, and what to write instead.
REMOVED: dict[str, str] = {
    "solver.library": "the algorithm is the solver now: e.g. solver=scipy_slsqp for solver=sqp solver.library=scipy",
}


@dataclass(frozen=True)
class StrategySettings:
    """The config node ``strategy:``, checked.

    Attributes
    ----------
    restarts : int
        Perturbed starts besides the start; 0 is one start.
    restart_scale : float
        Standard deviation of the restarts' perturbations (rad for joint-angle coefficients).
    retries : int or None
        Perturbed starts tried after a failed attempt; None: 2 (constrained), 0 (penalty).
    retry_scale : float
        Standard deviation of the retries' perturbations (rad).
    fallback : str or None
        The solver plugin that solves again where the attempt and its retries fail, ``"none"`` for none;
        None: ``scipy_slsqp`` (constrained), ``"none"`` (penalty). It must solve the same formulation.
    path_fit : bool or None
        Fit the hand to the path where no attempt succeeds; None: true (constrained), false (penalty).
    objective_scales : tuple of float
        Solve with the objective times each scale, keep the best (solvers with ``objective_scaling``).
    """

    restarts: int = 0
    restart_scale: float = 1e-4
    retries: int | None = None
    retry_scale: float = 1e-4
    fallback: str | None = None
    path_fit: bool | None = None
    objective_scales: tuple[float, ...] = (1.0,)

    def __post_init__(self) -> None:
        at_most(
            "strategy.restarts", non_negative_integer("strategy.restarts", self.restarts), MAX_RESTARTS, "MAX_RESTARTS"
        )
        positive("strategy.restart_scale", self.restart_scale)
        if self.retries is not None:
            at_most(
                "strategy.retries", non_negative_integer("strategy.retries", self.retries), MAX_RETRIES, "MAX_RETRIES"
            )
        positive("strategy.retry_scale", self.retry_scale)
        if self.fallback is not None and not isinstance(self.fallback, str):
            raise UserError(f"strategy.fallback must be a solver name, none or null; got {self.fallback!r}")
        if self.path_fit is not None and not isinstance(self.path_fit, bool):
            raise UserError(f"strategy.path_fit must be true, false or null; got {self.path_fit!r}")
        object.__setattr__(self, "objective_scales", _scales(self.objective_scales))

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> StrategySettings:
        """The settings of a run's (plain) config: its ``strategy:`` node, every field optional.

        Raises
        ------
        UserError
            For an old spelling (:data:`RENAMED`), naming the new one, and for an unknown or bad field.
        """
        solver = config.get("solver")
        for old, new in RENAMED.items():
            kind, _, key = old.rpartition(".")
            node = solver if kind == "solver" else config
            if isinstance(node, Mapping) and key in node and (kind != "solver" or node.get("name") not in OLD_SOLVERS):
                value = OLD_FALLBACKS.get(node[key], node[key]) if key == "fallback" else node[key]
                raise UserError(f"{old} was renamed {new}: write {new}={_plain(value)}; see docs/solvers.md")
        node = config.get(NODE) or {}
        if not isinstance(node, Mapping):
            raise UserError(f"{NODE} must be a mapping of its fields; got {node!r}")
        accepted = list(cls.__dataclass_fields__)
        unknown = [key for key in node if key not in accepted]
        if unknown:
            raise UserError(
                f"{NODE}: unknown field(s) {', '.join(map(repr, unknown))}; accepted: {', '.join(accepted)}"
            )
        return cls(**node)


class SolveStrategy:
    """Solve problems by ``solver`` with the start policy of ``settings`` (see the module docstring).

    Parameters
    ----------
    solver : Solver
    settings : StrategySettings, optional
        Default: every field's default.
    fallback : Solver, optional
        The fallback solver; by default the plugin ``settings.fallback`` names, built with its defaults.

    Raises
    ------
    UserError
        Where the fallback solves another formulation than ``solver``, where ``path_fit`` is asked of a
        penalty solver, or objective scales other than ``[1.0]`` of a solver without ``objective_scaling``.
    """

    def __init__(
        self, solver: Solver, settings: StrategySettings | None = None, fallback: Solver | None = None
    ) -> None:
        settings = StrategySettings() if settings is None else settings
        self.solver, self.settings = solver, settings
        formulation = solver.formulation
        retries, fallback_name, path_fit = RESCUE_DEFAULTS[formulation]
        self.retries = retries if settings.retries is None else settings.retries
        self.path_fit = path_fit if settings.path_fit is None else settings.path_fit
        name = getattr(solver, "plugin_name", type(solver).__name__)
        if self.path_fit and formulation is Formulation.PENALTY:
            raise UserError(
                f"strategy.path_fit: solver {name} solves the penalty formulation, which imposes no path to fit; "
                "accepted: false or null"
            )
        if settings.objective_scales != (1.0,) and not solver.objective_scaling:
            raise UserError(
                f"strategy.objective_scales: solver {name} solves the objective as given; accepted: [1.0] "
                f"(other scales: {', '.join(scaling_solvers())})"
            )
        if fallback is None:
            fallback = _fallback_solver(fallback_name if settings.fallback is None else settings.fallback)
        if fallback is not None and fallback.formulation is not formulation:
            raise UserError(
                f"strategy.fallback: {fallback.plugin_name} solves the {fallback.formulation} formulation, solver "
                f"{name} the {formulation} one; accepted: none or " + ", ".join(solvers_of(formulation))
            )
        self.fallback = fallback

    @classmethod
    def from_config(cls, config: Mapping[str, Any], solver: Solver) -> SolveStrategy:
        """The strategy of a run's (plain) config (:meth:`StrategySettings.from_config`) around ``solver``."""
        return cls(solver, StrategySettings.from_config(config))

    # ---------------------------------------------------------------- solving

    def solve(self, problem: MotionProblem, z0: np.ndarray | None = None) -> SolveResult:
        """Solve ``problem`` from ``z0`` (default ``problem.maps.z0``) and from the restarts; the best result.

        Raises a :class:`~motionpred.framework.errors.UserError` where the problem has a free path and the solver
        holds the hand at every instant (:attr:`~motionpred.framework.solver.Solver.every_instant`).

        With restarts, its ``starts`` lists every start's ``objective``, ``success``, ``iterations`` and
        ``solve_seconds``, and its counts and time are those of all starts together.
        """
        if problem.context.constrained is not None and self.solver.every_instant:
            raise UserError(
                f"solver {getattr(self.solver, 'plugin_name', type(self.solver).__name__)} holds the hand to the "
                "path at every instant; a free path (path=free) needs a solver that imposes only the constrained "
                "instants: solver=scipy_slsqp, nlopt_slsqp or a penalty solver"
            )
        start = problem.maps.z0 if z0 is None else z0
        settings = self.settings
        starts = [start] + perturbed_starts(start, settings.restarts, settings.restart_scale, RESTART_SEED)
        results = [self._rescued(problem, each) for each in starts]
        best = min(results, key=ranking)
        if not settings.restarts:
            return best
        return replace(
            best,
            starts=tuple(
                {
                    "objective": result.objective,
                    "success": result.success,
                    "iterations": result.iterations,
                    "solve_seconds": result.solve_seconds,
                }
                for result in results
            ),
            **_summed(results),
        )

    def solve_warm(self, problem: MotionProblem, warm: MotionProblem) -> tuple[SolveResult, bool, int]:
        """Solve ``warm`` (``problem`` from a warm start), and ``problem`` too where that fails.

        Returns
        -------
        result : SolveResult
            The better of the two (:func:`motionpred.framework.solver.ranking`; the cold one on a tie), its
            ``solve_seconds`` those of both.
        from_warm : bool
            Whether it is the warm one.
        discarded : int
            The iterations of the solve not kept (0 where the warm one did not fail).
        """
        result = self.solve(warm)
        if not self.failed(result):
            return result, True, 0
        cold = self.solve(problem)
        seconds = cold.solve_seconds + result.solve_seconds
        if ranking(cold) <= ranking(result):
            return replace(cold, solve_seconds=seconds), False, result.iterations
        return replace(result, solve_seconds=seconds), True, cold.iterations

    def failed(self, result: SolveResult) -> bool:
        """Whether an attempt failed: not successful, or for a penalty solver not converged."""
        if self.solver.formulation is Formulation.PENALTY:
            return not result.status.converged
        return not result.success

    def _is_solver(self, fallback: Solver) -> bool:
        """Whether the fallback is the solver's own plugin (it would only repeat the first attempt)."""
        return getattr(fallback, "plugin_name", None) == getattr(self.solver, "plugin_name", "")

    def _rescued(self, problem: MotionProblem, z0: np.ndarray) -> SolveResult:
        """One start: the attempt, and where it fails the retries, the fallback and the path fit; the best."""
        start = start_of(problem, z0)
        scale = self.settings.retry_scale
        attempts = [self._attempt(self.solver, problem, start)]
        for retry, perturbed in enumerate(perturbed_starts(start, self.retries, scale, RETRY_SEED), start=1):
            if not self.failed(attempts[-1]):
                break
            label = f"retry {retry} (start perturbed by {scale:g} rad): "
            attempts.append(self._attempt(self.solver, problem, perturbed, label))
        if self.failed(attempts[-1]) and self.fallback is not None and not self._is_solver(self.fallback):
            attempts.append(self._attempt(self.fallback, problem, start))
        if self.path_fit and self.failed(attempts[-1]):
            attempts.append(path_fit(problem, min(attempts, key=ranking).z))
            if problem.max_distance(attempts[-1].z) ** 2 <= problem.eps:  # a start on the path: solve from there
                attempts.append(self._attempt(self.solver, problem, attempts[-1].z, "from the path fit: "))
        return best_of(attempts)

    def _attempt(self, solver: Solver, problem: MotionProblem, start: np.ndarray, label: str = "") -> SolveResult:
        """``solver`` from ``start``, with each objective scale where it takes them; the best, its trace kept, its
        time without the loading and compiling of compiled kernels (:mod:`motionpred.framework.numerics.kernel_timing`)."""
        scales = self.settings.objective_scales if solver.objective_scaling else (1.0,)
        results = []
        for scale in scales:
            trace: list[Iteration] = []
            loaded = kernel_seconds()
            if solver.objective_scaling:
                # the solvers with objective_scaling take objective_scale (Solver.objective_scaling)
                result = solver.solve(problem, start, callback=trace.append, objective_scale=scale)  # type: ignore[call-arg]
            else:
                result = solver.solve(problem, start, callback=trace.append)
            prefix = f"{label}objective scale {scale:g}: " if len(scales) > 1 else label
            seconds = result.solve_seconds - (kernel_seconds() - loaded)  # without loading compiled kernels
            results.append(replace(result, message=prefix + result.message, trace=tuple(trace), solve_seconds=seconds))
        return best_of(results)


def perturbed_starts(start: np.ndarray, count: int, scale: float, seed: int = 0) -> list[np.ndarray]:
    """``count`` copies of ``start`` (N,) plus Gaussian noise of standard deviation ``scale``, from ``seed``."""
    rng = np.random.default_rng(seed)
    return [start + scale * rng.standard_normal(start.shape[0]) for _ in range(count)]


def best_of(attempts: Sequence[SolveResult]) -> SolveResult:
    """The best attempt (:func:`motionpred.framework.solver.ranking`), its message naming every attempt in turn and
    its counts and solve time those of all attempts together."""
    kept = min(range(len(attempts)), key=lambda index: ranking(attempts[index]))
    best = attempts[kept]
    if len(attempts) == 1:
        return best
    message = "; then ".join(attempt.message for attempt in attempts)
    if kept != len(attempts) - 1:
        message += f"; kept attempt {kept + 1} of {len(attempts)}, the best"
    return replace(best, message=message, **_summed(attempts))


def path_fit(problem: MotionProblem, start: np.ndarray, max_iter: int = 100) -> SolveResult:
    """The least-squares fit of the hand to the path, ``min sum_j ||x_j - p_j||^2``, within the bounds and the
    sampled joint limits, by Levenberg-Marquardt from ``start`` (N,); the objectives are left out.

    The result is never a success (status ``PATH_FIT``): it is what to report where the
    path constraints cannot be met, the trajectory nearest to the path.
    """
    from motionpred.framework.numerics.levenberg_marquardt import levenberg_marquardt  # scipy.linalg, on use

    began = time.perf_counter()
    outcome = levenberg_marquardt(
        problem, [SquaredPathDistance()], start, max_iter=max_iter, rows=problem.limit_constraints()
    )
    message = (
        f"least-squares fit of the hand to the path within the joint limits: hand up to "
        f"{10.0 * problem.max_distance(outcome.z):.3g} mm off the path"
    )
    fit = SolverOutcome(outcome.z, SolveStatus.PATH_FIT, message, outcome.iterations, outcome.evaluations)
    return make_result(problem, fit, time.perf_counter() - began)


def scaling_solvers() -> list[str]:
    """The registered solvers that take objective scales."""
    return [
        name for name in REGISTRY.names("solver") if getattr(REGISTRY.get("solver", name), "objective_scaling", False)
    ]


def solvers_of(formulation: Formulation) -> list[str]:
    """The registered solvers of ``formulation``."""
    return [
        name
        for name in REGISTRY.names("solver")
        if getattr(REGISTRY.get("solver", name), "formulation", None) is formulation
    ]


def _summed(results: Sequence[SolveResult]) -> dict[str, Any]:
    """``iterations``, ``evaluations`` and ``solve_seconds`` of ``results`` together."""
    return {
        "iterations": sum(result.iterations for result in results),
        "evaluations": sum(result.evaluations for result in results),
        "solve_seconds": sum(result.solve_seconds for result in results),
    }


def _fallback_solver(name: str) -> Solver | None:
    """The fallback solver plugin ``name`` with its defaults; None for ``"none"``."""
    if name == NO_FALLBACK:
        return None
    if name in OLD_SOLVERS or name not in REGISTRY.names("solver"):
        raise UserError(f"strategy.fallback {name!r} is not a solver; accepted: none, {', '.join(_new_solvers())}")
    try:
        return REGISTRY.create("solver", {"name": name})
    except UserError as error:
        raise UserError(f"strategy.fallback={name}: {error}") from None


def _new_solvers() -> list[str]:
    return [name for name in REGISTRY.names("solver") if name not in OLD_SOLVERS]


def _scales(value: Any) -> tuple[float, ...]:
    """``strategy.objective_scales``: a non-empty list of positive numbers."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or not value:
        raise UserError(f"strategy.objective_scales must be a non-empty list of numbers > 0; got {value!r}")
    return tuple(positive("strategy.objective_scales", item) for item in value)


def _plain(value: Any) -> str:
    """A config value as an override writes it."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_plain(item) for item in value) + "]"
    return "null" if value is None else str(value)
