"""One run: config -> plugins -> end postures -> MotionProblem -> solve -> metrics."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np
from motionpred.framework.checks import one_of, positive, vector3
from motionpred.framework.config.limits import MAX_DESIGN_VARIABLES, MAX_N_TIME, MAX_POSITION_CM
from motionpred.framework.config.loading import plain
from motionpred.framework.config.targets import check_targets
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.objective import MotionContext, Objective
from motionpred.framework.part_weights import checked_part_weights, weights_by_part
from motionpred.framework.path import Path
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.run.end_velocity import check_end_velocities
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.run.threads import limited_threads
from motionpred.framework.solve_strategy import SolveStrategy
from motionpred.framework.solver import Solver, SolveResult
from motionpred.framework.trajectory import Trajectory

INITIAL_POSTURES = ("zeros", "neutral", "predict")
#: What the final posture's weighted displacement counts from (config field ``final_posture_reference``).
FINAL_POSTURE_REFERENCES = ("neutral", "initial")
#: End postures are predicted this much tighter than the path tolerance, so the
#: path constraints at t = 0 and t = 1 keep slack rather than sit on their bound.
END_POSTURE_TIGHTENING = 1e-2


@dataclass
class Plugins:
    """The plugins a config selects."""

    model: KinematicModel
    path: Path
    trajectory: Trajectory
    objectives: list[Objective]
    solver: Solver


@dataclass
class Run:
    """A solved run: the problem, the plugins and the solver's result."""

    plugins: Plugins
    problem: MotionProblem
    result: SolveResult
    target: np.ndarray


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
    return Plugins(
        model=REGISTRY.create("model", config.get("model"), allow_target=allow),
        path=REGISTRY.create("path", config.get("path"), allow_target=allow),
        trajectory=REGISTRY.create("trajectory", config.get("trajectory"), allow_target=allow),
        objectives=[REGISTRY.create("objective", term, allow_target=allow) for term in objectives.values()],
        solver=REGISTRY.create("solver", config.get("solver"), allow_target=allow),
    )


def instants(n_time: Any) -> np.ndarray:
    """``n_time`` evenly spaced normalized instants on [0, 1], shape (n_time,)."""
    if not isinstance(n_time, int) or isinstance(n_time, bool) or n_time < 2:
        raise UserError(f"n_time must be an integer >= 2; got {n_time!r}")
    if n_time > MAX_N_TIME:
        raise UserError(
            f"n_time must be at most {MAX_N_TIME} (motionpred.framework.config.limits.MAX_N_TIME); got {n_time}"
        )
    return np.linspace(0.0, 1.0, n_time)


def initial_posture(model: KinematicModel, choice: Any) -> np.ndarray | None:
    """The configured initial posture (rad/cm), or None when it is to be predicted.

    ``choice`` is ``zeros``, ``neutral``, ``predict`` or a list of n joint values
    (deg for revolute joints, cm for prismatic ones).
    """
    if isinstance(choice, str):
        if choice not in INITIAL_POSTURES:
            raise UserError(
                f"initial_posture {choice!r} is not known; accepted: {', '.join(INITIAL_POSTURES)} "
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


def position(field: str, value: Any) -> np.ndarray:
    """A point (3,) cm from a config field, each coordinate within :data:`motionpred.framework.config.limits.MAX_POSITION_CM`."""
    point = vector3(field, value)
    if np.any(np.abs(point) > MAX_POSITION_CM):
        raise UserError(
            f"{field} must lie within {MAX_POSITION_CM:g} cm of the base in each coordinate "
            f"(motionpred.framework.config.limits.MAX_POSITION_CM); got {point.tolist()!r}"
        )
    return point


def build_problem(config: Mapping[str, Any], plugins: Plugins) -> tuple[MotionProblem, np.ndarray, float]:
    """Assemble the motion problem; returns it, the target (3,) cm and the posture prediction time (s)."""
    model = plugins.model
    times = instants(config.get("n_time", 43))
    eps = positive("eps", config.get("eps", 1e-4))
    target = position("target", config.get("target"))
    q_init = initial_posture(model, config.get("initial_posture", "zeros"))
    if q_init is None:
        if config.get("start") is None and plugins.path.uses_endpoints:
            raise UserError("start: initial_posture=predict needs the path's start point, e.g. start=[20,-40,0] (cm)")
        start = target if config.get("start") is None else position("start", config["start"])
    else:
        start = model.fk(q_init)
    points = plugins.path.points(start, target, times)
    weights = weights_by_part(
        checked_part_weights("posture_weights", config.get("posture_weights")),
        model.parts,
        model.weights,
        model.weights,
    )
    began = time.perf_counter()
    if q_init is None:
        q_init = predict_posture(model, points[0], eps, weights=weights, aim=END_POSTURE_TIGHTENING).q
    elif np.sum((model.fk(q_init) - points[0]) ** 2) > eps:
        gap = float(np.linalg.norm(model.fk(q_init) - points[0]))
        raise UserError(
            f"initial_posture: the hand at the initial posture is {gap:.3g} cm from the path's first "
            f"point; set initial_posture=predict"
        )
    reference = one_of(
        "final_posture_reference", config.get("final_posture_reference", "neutral"), FINAL_POSTURE_REFERENCES
    )
    q_final = predict_posture(
        model,
        points[-1],
        eps,
        weights=weights,
        aim=END_POSTURE_TIGHTENING,
        reference=q_init if reference == "initial" else None,
    ).q
    posture_seconds = time.perf_counter() - began
    maps = plugins.trajectory.maps(q_init, q_final, times, model.lower, model.upper)
    if maps.n_design > MAX_DESIGN_VARIABLES:
        raise UserError(
            f"trajectory: {maps.n_design} design variables for {model.dof} joints; at most "
            f"{MAX_DESIGN_VARIABLES} are accepted (motionpred.framework.config.limits.MAX_DESIGN_VARIABLES)"
        )
    check_end_velocities(config, plugins.path, maps, start, target, eps)
    context = MotionContext.of_model(model, times, points, q_init, q_final)
    problem = MotionProblem(model=model, maps=maps, context=context, objectives=plugins.objectives, eps=eps)
    return problem, points[-1], posture_seconds


def run(config: Mapping[str, Any]) -> Run:
    """Build and solve the motion problem a (composed) config describes."""
    began = time.perf_counter()
    config = plain(config)
    plugins = build_plugins(config)
    strategy = SolveStrategy.from_config(config, plugins.solver)
    with limited_threads(config):
        problem, target, posture_seconds = build_problem(config, plugins)
        result = strategy.solve(problem)
    result = replace(result, posture_seconds=posture_seconds, total_seconds=time.perf_counter() - began)
    return Run(plugins=plugins, problem=problem, result=result, target=target)
