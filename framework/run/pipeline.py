"""One run: config -> plugins -> end postures -> MotionProblem -> solve -> metrics."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, Callable, Mapping

import numpy as np
from motionpred.framework.config.limits import MAX_DESIGN_VARIABLES
from motionpred.framework.config.loading import plain
from motionpred.framework.config.settings import DEFAULT_POSTURE_EFFORT, Settings
from motionpred.framework.config.targets import check_targets
from motionpred.framework.dynamics.anthropometry import subject_from_config
from motionpred.framework.dynamics.build import body_dynamics, scaled_to_stature
from motionpred.framework.dynamics.inverse import InverseDynamics
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.numerics.kernel_timing import kernel_seconds
from motionpred.framework.objective import MotionContext, Objective
from motionpred.framework.part_weights import checked_part_weights, weights_by_part
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.run.clear_posture import cleared_posture
from motionpred.framework.run.end_velocity import check_end_velocities
from motionpred.framework.run.line_straightness import LineStraightness
from motionpred.framework.run.posture import predict_posture, straightened_posture
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.run.threads import limited_threads
from motionpred.framework.run_record import Plugins, Run
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.scene.obstacles import checked_obstacles
from motionpred.framework.solve_strategy import SolveStrategy
from motionpred.framework.solver import Solver, SolveResult

INITIAL_POSTURES = ("zeros", "neutral", "predict")
#: The objective term a run with obstacles gets, with its defaults, where none of its terms is one of the scene.
SCENE_TERM = "clearance"
#: End postures are predicted this much tighter than the path tolerance, so the
#: path constraints at t = 0 and t = 1 keep slack rather than sit on their bound.
END_POSTURE_TIGHTENING = 1e-2


def build_plugins(config: Mapping[str, Any]) -> Plugins:
    """Instantiate the model, path, trajectory, objectives and solver named in ``config``.

    A ``_target_`` anywhere in ``config`` is refused unless ``allow_targets`` is true (:mod:`motionpred.framework.config.targets`).
    """
    allow = check_targets(config)
    objectives = config.get("objective") or {}
    if not isinstance(objectives, Mapping) or not objectives:
        raise UserError(
            "objective: choose at least one objective term, e.g. objective=[displacement]; known: "
            + ", ".join(REGISTRY.names("objective"))
        )
    model = REGISTRY.create("model", config.get("model"), allow_target=allow)
    if config.get("subject") is not None:  # a DH model's link lengths follow the subject's stature
        model = scaled_to_stature(model, subject_from_config(config["subject"]))
    terms = [REGISTRY.create("objective", term, allow_target=allow) for term in objectives.values()]
    if any(checked_obstacles(config.get("obstacles")).values()) and not any(term.needs_scene for term in terms):
        terms.append(REGISTRY.create("objective", {"name": SCENE_TERM}))
    solver = REGISTRY.create("solver", config.get("solver"), allow_target=allow)
    check_term_constraints(terms, solver)
    return Plugins(
        model=model,
        path=REGISTRY.create("path", config.get("path"), allow_target=allow),
        trajectory=REGISTRY.create("trajectory", config.get("trajectory"), allow_target=allow),
        objectives=terms,
        solver=solver,
    )


def check_term_constraints(terms: list[Objective], solver: Solver) -> None:
    """Refuse, in one line, a term imposed as constraints (``as_constraint``) for a solver that imposes none."""
    constrained = [term.plugin_name for term in terms if term.as_constraint]
    if constrained and not solver.term_constraints:
        takers = [name for name in REGISTRY.names("solver") if REGISTRY.get("solver", name).term_constraints]
        raise UserError(
            f"objective.{constrained[0]}.as_constraint=true needs a solver that imposes it: {', '.join(takers)}; "
            f"solver={solver.plugin_name} takes it only as a penalty (as_constraint=false)"
        )


def instants(n_time: int) -> np.ndarray:
    """``n_time`` (checked by :class:`~motionpred.framework.config.settings.Settings`) evenly spaced normalized
    instants on [0, 1], shape (n_time,)."""
    return np.linspace(0.0, 1.0, n_time)


def initial_posture(model: KinematicModel, choice: Any) -> np.ndarray | None:
    """The configured initial posture (rad/cm), or None when it is to be predicted.

    ``choice`` is ``zeros``, ``neutral``, ``predict``, a posture the model names
    (:attr:`KinematicModel.postures`, e.g. ``rest`` and ``hanging`` for santos15 and
    santos21) or a list of n joint values (deg for revolute joints, cm for prismatic ones).
    """
    if isinstance(choice, str):
        if choice in model.postures:
            return np.array(model.postures[choice], dtype=float)
        if choice not in INITIAL_POSTURES:
            accepted = ", ".join((*INITIAL_POSTURES, *model.postures))
            raise UserError(
                f"initial_posture {choice!r} is not known for {model.label}; accepted: {accepted} "
                f"or a list of {model.dof} joint values (deg, cm)"
            )
        if choice == "predict":
            return None
        return np.zeros(model.dof) if choice == "zeros" else model.neutral.copy()
    try:
        values = np.array([float(v) for v in choice])
    except (TypeError, ValueError):
        raise UserError(f"initial_posture must be a name or a list of numbers; got {choice!r}") from None
    if values.shape != (model.dof,) or not np.all(np.isfinite(values)):
        raise UserError(
            f"initial_posture must list {model.dof} finite joint values for {model.label}; got {len(values)}"
        )
    q = np.where(model.revolute, np.radians(values), values)
    outside = np.flatnonzero((q < model.lower - 1e-12) | (q > model.upper + 1e-12))
    if outside.size:
        raise UserError(
            f"initial_posture: joint {model.joint_names[outside[0]]} = {values[outside[0]]:g} lies outside its limits"
        )
    return q


def build_problem(
    config: Mapping[str, Any], plugins: Plugins, settings: Settings | None = None
) -> tuple[MotionProblem, np.ndarray, float]:
    """Assemble the motion problem of ``config``; returns it, the target (3,) cm and the posture prediction time (s).

    ``settings`` are the config's top-level fields, parsed from ``config`` where not given.
    """
    settings = Settings.parse(config) if settings is None else settings
    model = plugins.model
    times = instants(settings.n_time)
    eps = settings.eps
    target = np.array(settings.target)
    q_init = initial_posture(model, settings.initial_posture)
    if q_init is None:
        if settings.start is None and plugins.path.uses_endpoints:
            raise UserError("start: initial_posture=predict needs the path's start point, e.g. start=[20,-40,0] (cm)")
        start = target if settings.start is None else np.array(settings.start)
    else:
        start = model.fk(q_init)
    points = plugins.path.points(start, target, times)
    weights = weights_by_part(
        checked_part_weights("posture_weights", settings.posture_weights),
        model.parts,
        model.weights,
        model.weights,
    )
    began, loaded = time.perf_counter(), kernel_seconds()
    if q_init is None:
        q_init = predict_posture(model, points[0], eps, weights=weights, aim=END_POSTURE_TIGHTENING).q
    elif np.sum((model.fk(q_init) - points[0]) ** 2) > eps:
        gap = float(np.linalg.norm(model.fk(q_init) - points[0]))
        raise UserError(
            f"initial_posture: the hand at the initial posture is {gap:.3g} cm from the path's first "
            f"point; set initial_posture=predict"
        )
    dynamics = problem_dynamics(config, plugins, settings)
    effort = posture_effort(settings, dynamics)
    q_final = predict_posture(
        model,
        points[-1],
        eps,
        weights=weights,
        aim=END_POSTURE_TIGHTENING,
        reference=q_init if settings.final_posture_reference == "initial" else None,
        orientation=plugins.path.orientation,
        effort=effort,
    ).q
    reference = q_init if settings.final_posture_reference == "initial" else model.neutral
    straight = None
    if settings.posture_straightness > 0:
        line = LineStraightness(model, q_init, points[-1], settings.posture_straightness)
        tight = END_POSTURE_TIGHTENING * eps
        straight = straightened_posture(
            model, points[-1], tight, q_final, weights, line, reference, effort, plugins.path.orientation
        ).q
    needs_scene = any(term.needs_scene for term in plugins.objectives)
    geometry = ClearanceGeometry.of_model(model, config.get("obstacles")) if needs_scene else None
    # weight 0: the scene is measured and drawn, not avoided (unless imposed as constraints, whatever the weight)
    avoided = [term for term in plugins.objectives if term.needs_scene and (term.weight > 0 or term.as_constraint)]
    if geometry is not None and avoided and (straight is None or geometry.contacts(straight[None]).distance.min() < 0):
        # a straight-line posture that overlaps is not taken: the least-displacement one is moved clear
        q_final = cleared_posture(
            model, geometry, q_final, points[-1], END_POSTURE_TIGHTENING * eps, weights, reference, effort=effort
        )
    elif straight is not None:
        q_final = straight
    posture_seconds = time.perf_counter() - began - (kernel_seconds() - loaded)
    maps = plugins.trajectory.maps(q_init, q_final, times, model.lower, model.upper)
    if maps.n_design > MAX_DESIGN_VARIABLES:
        raise UserError(
            f"trajectory: {maps.n_design} design variables for {model.dof} joints; at most "
            f"{MAX_DESIGN_VARIABLES} are accepted (motionpred.framework.config.limits.MAX_DESIGN_VARIABLES)"
        )
    check_end_velocities(config, plugins.path, maps, start, target, eps)
    constrained = plugins.path.constrained(times)
    if not np.all(constrained) and (np.any(maps.basis[1][[0, -1]]) or np.any(maps.offset[1][[0, -1]])):
        raise UserError(
            "trajectory: a free path needs a trajectory that holds the joints still at both ends, so that the hand "
            "ends at rest on the target; set trajectory.zero_end_velocity=true (bspline) or trajectory=poly6"
        )
    context = MotionContext.of_model(
        model,
        times,
        points,
        q_init,
        q_final,
        dynamics=dynamics,
        constrained=constrained,
        clearance=geometry,
    )
    problem = MotionProblem(model=model, maps=maps, context=context, objectives=plugins.objectives, eps=eps)
    return problem, points[-1], posture_seconds


def problem_dynamics(config: Mapping[str, Any], plugins: Plugins, settings: Settings) -> InverseDynamics | None:
    """The body dynamics of the run: where ``subject`` or ``load`` is set or a term needs joint torques; else None.

    Without a ``subject`` the default one (a 50th-percentile man) is used.
    """
    load = settings.load
    wanted = config.get("subject") is not None or not load.empty or any(t.needs_dynamics for t in plugins.objectives)
    if not wanted:
        return None
    subject = subject_from_config(config.get("subject"))
    return body_dynamics(plugins.model, subject, load, settings.duration)


def posture_effort(settings: Settings, dynamics: InverseDynamics | None) -> StaticEffort | None:
    """The static effort the final posture's prediction weighs (``posture_effort``), None for none.

    Raises
    ------
    UserError
        For a weight > 0 where the run carries no dynamics.
    """
    weight = settings.posture_effort
    if weight is None:
        return None if dynamics is None else StaticEffort(dynamics, DEFAULT_POSTURE_EFFORT)
    if weight == 0.0:
        return None
    if dynamics is None:
        raise UserError(
            f"posture_effort={weight:g} needs the body's dynamics, which this run does not carry: choose a "
            f"subject (subject=male_p50), a load (load.mass_kg) or a torque objective, or leave posture_effort null"
        )
    return StaticEffort(dynamics, weight)


#: How a run's problem is solved: (strategy, problem) -> (the problem solved, its result); the problem
#: solved may be another start of the same problem (a batch's warm start).
Solve = Callable[[SolveStrategy, MotionProblem], tuple[MotionProblem, SolveResult]]


def strategy_solve(strategy: SolveStrategy, problem: MotionProblem) -> tuple[MotionProblem, SolveResult]:
    """The plain :data:`Solve`: ``strategy`` solves ``problem`` from its own start."""
    return problem, strategy.solve(problem)


def solve_config(
    config: Mapping[str, Any],
    plugins: Plugins,
    settings: Settings,
    began: float,
    kernels: float,
    solve: Solve = strategy_solve,
) -> Run:
    """Build the motion problem of ``config`` with ``plugins``, solve it and time it: the one run flow.

    Used by :func:`run` and by each target of a batch
    (:func:`motionpred.framework.run.batch.solve.solve_target`). The result's ``posture_seconds`` is
    the end postures' prediction, ``kernel_seconds`` the loading and compiling of compiled kernels
    (:func:`kernel_seconds`) since ``kernels``, and ``total_seconds`` the wall time since ``began``
    (:func:`time.perf_counter`), both read where the caller's run began. The caller limits the BLAS and
    OpenMP threads (:func:`~motionpred.framework.run.threads.limited_threads`): a run around its one
    solve, a batch task around all its targets.

    Parameters
    ----------
    config : mapping
        The run's config (plain containers).
    plugins : Plugins
        Built from ``config``.
    settings : Settings
        The config's top-level fields.
    began, kernels : float
        :func:`time.perf_counter` and :func:`kernel_seconds` where the run began (s).
    solve : Solve
        How the strategy solves the problem (:func:`strategy_solve`: from the problem's own start).
    """
    strategy = SolveStrategy.from_config(config, plugins.solver)
    problem, target, posture_seconds = build_problem(config, plugins, settings)
    problem, result = solve(strategy, problem)
    result = replace(
        result,
        posture_seconds=posture_seconds,
        kernel_seconds=kernel_seconds() - kernels,
        total_seconds=time.perf_counter() - began,
    )
    return Run(plugins=plugins, problem=problem, result=result, target=target)


def run(config: Mapping[str, Any], settings: Settings | None = None) -> Run:
    """Build and solve the motion problem a (composed) config describes (``settings``: its top-level fields,
    parsed from ``config`` where not given), with :func:`solve_config`.

    The solve and posture times exclude the loading and compiling of compiled kernels, reported apart as
    ``kernel_seconds`` (:func:`kernel_seconds`).
    """
    began, kernels = time.perf_counter(), kernel_seconds()
    config = plain(config)
    settings = Settings.parse(config) if settings is None else settings
    plugins = build_plugins(config)
    with limited_threads(settings.threads):
        return solve_config(config, plugins, settings, began, kernels)
