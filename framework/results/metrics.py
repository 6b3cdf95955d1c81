"""Time and realism metrics of a solved run."""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre, trunk_motion
from motionpred.framework.kinematics.hand_orientation import orientation_error_deg
from motionpred.framework.measures import discomfort, displacement, inconsistency
from motionpred.framework.model import BODY_PARTS, KinematicModel
from motionpred.framework.results import realism
from motionpred.framework.results.criteria import criteria_metrics
from motionpred.framework.results.dynamics_outputs import dynamics_metrics
from motionpred.framework.run_record import Run
from motionpred.framework.scene.clearance import ClearanceGeometry, collision_metrics
from motionpred.framework.trajectory import TrajectoryMaps

if TYPE_CHECKING:  # annotations only: the run's settings come from config/, which writes results through export/
    from motionpred.framework.config.settings import Settings

#: Grid density for the between-instant checks, relative to the instants.
DENSE_FACTOR = 10
#: Body parts of the arm proper (the criteria on reversals of a natural reach).
ARM_PARTS = ("shoulder", "elbow", "forearm", "wrist")
#: Reversal threshold of prismatic joints, cm per degree of the revolute threshold
#: (a 17 cm clavicle's tip moves 0.30 cm per degree).
PRISMATIC_CM_PER_DEG = 0.3
#: Arm joints that travel at least this much (deg) are checked for a single speed peak.
PEAK_CHECK_DEG = 10.0
#: A second speed peak counts where the speed dips between them by this share of its peak.
PEAK_DIP_SHARE = 0.1
#: Trunk-top moves below this (cm) toward or away from the target count as no lean.
LEAN_TOLERANCE_CM = 0.5


#: The body's collision shapes of each model in use, for runs whose problem has none.
_BODY_GEOMETRY: weakref.WeakKeyDictionary[KinematicModel, ClearanceGeometry | None] = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class RealismSettings:
    """The settings of the realism metrics (config fields of the same names).

    Attributes
    ----------
    duration : float
        Movement duration, s: normalized time t in [0, 1] is ``duration * t`` seconds.
    reversal_threshold : float
        Smallest swing, deg, that counts on each side of a reversal
        (:data:`PRISMATIC_CM_PER_DEG` cm per degree for prismatic joints).
    limit_margin : float
        Share of a joint's range within which it counts as near its limit.
    """

    duration: float = 1.0
    reversal_threshold: float = 2.0
    limit_margin: float = 0.05


def realism_settings(settings: Settings) -> RealismSettings:
    """The :class:`RealismSettings` of a run's settings (fields ``duration``, ``reversal_threshold``,
    ``limit_margin``)."""
    return RealismSettings(
        duration=settings.duration, reversal_threshold=settings.reversal_threshold, limit_margin=settings.limit_margin
    )


@dataclass
class DenseTrajectory:
    """The solution on a grid ``DENSE_FACTOR`` times denser than the instants.

    Attributes
    ----------
    times : ndarray, shape (D,)
    q : ndarray, shape (4, D, n)
        Position and derivatives.
    hand, path : ndarray, shape (D, 3)
        Hand positions and path points, cm.
    jacobian : ndarray, shape (D, 3, n)
        The hand's Jacobians, cm/rad (per cm for prismatic joints), from the same pass of the chain as ``hand``.
    """

    times: np.ndarray
    q: np.ndarray
    hand: np.ndarray
    path: np.ndarray
    jacobian: np.ndarray


def dense_trajectory(run: Run) -> DenseTrajectory:
    """Re-sample the solved trajectory and the path between the instants."""
    problem = run.problem
    ctx = problem.context
    times = np.linspace(0.0, 1.0, DENSE_FACTOR * (problem.n_time - 1) + 1)
    maps: TrajectoryMaps = run.plugins.trajectory.maps(ctx.q_init, ctx.q_final, times, ctx.lower, ctx.upper)
    q = maps.sample_all(run.result.z)
    start = problem.model.fk(ctx.q_init) if run.plugins.path.uses_endpoints else ctx.path[0]
    path = run.plugins.path.points(start, run.target, times)
    hand, jacobian = problem.model.fk_jacobian(q[0])
    return DenseTrajectory(times=times, q=q, hand=hand, path=path, jacobian=jacobian)


def compute_metrics(
    run: Run, dense: DenseTrajectory, settings: RealismSettings | None = None
) -> dict[str, float | int | str]:
    """The metrics of ``result.json``: distances, measures of realism, counts and timings.

    Distances (to the path, at its constrained instants: a free path's ends) in cm; angles in rad (``_deg``
    keys in degrees); derivatives per unit normalized time unless the key names seconds; the realism metrics are those of
    :func:`realism_metrics`; the arm's smallest clearances to the scene and to the body on the dense grid (cm,
    negative: they overlap) and ``collision_free`` those of
    :func:`~motionpred.framework.scene.clearance.collision_metrics`.
    """
    problem, result = run.problem, run.result
    ctx = problem.context
    samples = problem.samples(result.z)
    rows = ctx.path_rows
    gap = np.linalg.norm(samples.hand[rows] - ctx.path[rows], axis=1)
    dense_rows = slice(None) if ctx.constrained is None else run.plugins.path.constrained(dense.times)
    dense_gap = np.linalg.norm(dense.hand[dense_rows] - dense.path[dense_rows], axis=1)
    end_speed = np.abs(samples.q[1][[0, -1]])
    human_likeness = realism_metrics(run, dense, settings or RealismSettings())
    orientation = run.plugins.path.orientation
    oriented = (
        {}
        if orientation is None
        else {
            "end_orientation_error_deg": orientation_error_deg(problem.model, dense.q[0][-1], orientation),
            "end_orientation_tolerance_deg": orientation.tolerance_deg,
        }
    )
    return {
        "max_distance_cm": float(gap.max()),
        "mean_distance_cm": float(gap.mean()),
        "max_distance_dense_cm": float(dense_gap.max()),
        "mean_distance_dense_cm": float(dense_gap.mean()),
        "eps_cm2": problem.eps,
        "eps_met_at_instants": bool(np.all(gap**2 <= problem.eps * 1.01)),
        "eps_met_dense_10x": bool(np.all(dense_gap**2 <= 10 * problem.eps)),
        "displacement": displacement(samples)[0],
        "discomfort": discomfort(samples)[0],
        "inconsistency": inconsistency(samples)[0],
        "integrated_sq_acceleration": float(np.trapezoid(np.sum(dense.q[2] ** 2, axis=1), dense.times)),
        "integrated_sq_jerk": float(np.trapezoid(np.sum(dense.q[3] ** 2, axis=1), dense.times)),
        "max_start_velocity": float(end_speed[0].max()),
        "max_end_velocity": float(end_speed[1].max()),
        **oriented,
        "objective": result.objective,
        "max_violation": result.max_violation,
        "n_design_vars": problem.n_design,
        "n_time": problem.n_time,
        "iterations": result.iterations,
        "evaluations": result.evaluations,
        "starts": max(1, len(result.starts)),
        "posture_seconds": result.posture_seconds,
        "solve_seconds": result.solve_seconds,
        "kernel_seconds": result.kernel_seconds,
        "total_seconds": result.total_seconds,
        **human_likeness,
        **dynamics_metrics(problem, samples),
        **collision_metrics(scene_geometry(run), dense.q[0]),
        **criteria_metrics(human_likeness),
    }


def scene_geometry(run: Run) -> ClearanceGeometry | None:
    """The run's collision shapes: its problem's (with the scene's obstacles) where a term used them, else the
    body's alone, built once per model (a batch's targets share it); None for a model that gives none (not a DH
    model with shoulder, elbow and wrist joints)."""
    geometry = run.problem.context.clearance
    if geometry is not None:
        return geometry
    model = run.problem.model
    if model not in _BODY_GEOMETRY:
        try:
            _BODY_GEOMETRY[model] = ClearanceGeometry.of_model(model, None)
        except UserError:
            _BODY_GEOMETRY[model] = None
    return _BODY_GEOMETRY[model]


def realism_metrics(run: Run, dense: DenseTrajectory, settings: RealismSettings) -> dict[str, float | int | str]:
    """The realism metrics of ``docs/realism.md`` (:mod:`motionpred.framework.results.realism`) for a solved run.

    Keys: ``reach_ratio``, ``arm_length_cm``, ``target_azimuth_deg``,
    ``target_elevation_deg``; ``reversals`` (all joints),
    ``reversals_arm`` and ``reversals_<part>`` for each of :data:`BODY_PARTS`,
    ``joints_reversing``; ``travel_deg``, ``wasted_motion_deg``,
    ``wasted_motion_fraction``; ``trunk_range_deg``, ``trunk_net_deg``,
    ``trunk_lean_cm``, ``trunk_leans`` (``toward``, ``away`` or ``none``),
    ``trunk_displacement_cm``; ``minjerk_rms_deg``, ``minjerk_rms_max_deg``,
    ``minjerk_worst_joint``; ``peak_speed_deg_s``, ``peak_speed_joint``,
    ``peak_time_spread_s``, ``peak_time_spread_shoulder_elbow_s``;
    ``near_limit_seconds``, ``joints_near_limit``; ``hand_path_straightness``,
    ``hand_speed_peak_ratio``, ``hand_speed_peak_fraction``; ``joints_moving_10deg``,
    ``joints_multi_peaked``, ``speed_peaks_max``; ``duration_s``,
    ``reversal_threshold_deg``. Angles over revolute joints only.
    """
    model = run.problem.model
    ctx = run.problem.context
    q, times = dense.q[0], dense.times
    revolute = model.revolute
    groups = realism.part_groups(model.parts)
    in_arm = np.isin(np.array(model.parts), ARM_PARTS)
    threshold = np.radians(settings.reversal_threshold)
    thresholds = np.where(revolute, threshold, PRISMATIC_CM_PER_DEG * settings.reversal_threshold)
    reversals = realism.swing_reversals(q, thresholds)
    wasted, wasted_fraction = realism.wasted_motion(q[:, revolute])
    angles, top = trunk_motion(model, q)
    trunk_range, trunk_net = realism.trunk_range_and_net(angles)
    lean = 0.0 if top is None else realism.trunk_lean(top, run.target)
    shift = 0.0 if top is None else float(np.max(np.linalg.norm(top - top[0], axis=1)))
    deviation = realism.minimum_jerk_deviation(q, times)
    speeds, peak_times = realism.peak_speeds(dense.q[1], times, settings.duration)
    moving = revolute & (realism.travel(q) >= threshold)
    shoulder_elbow = moving & np.isin(np.array(model.parts), ("shoulder", "elbow"))
    near = realism.near_limit(q, ctx.lower, ctx.upper, settings.limit_margin)
    length = arm_length(model)
    shoulder = shoulder_centre(model, ctx.q_init)
    azimuth, elevation = realism.direction_from(shoulder, run.target)
    revolute_names = [name for name, kind in zip(model.joint_names, revolute) if kind]
    worst = int(np.argmax(deviation[revolute])) if revolute.any() else 0
    hand_speed = np.linalg.norm(np.einsum("tan,tn->ta", dense.jacobian, dense.q[1]), axis=1)
    speed_ratio, speed_peak_fraction = realism.speed_profile_shape(hand_speed, times)
    checked = revolute & in_arm & (realism.travel(q) >= np.radians(PEAK_CHECK_DEG))
    peaks = realism.speed_peaks(np.abs(dense.q[1][:, checked]), PEAK_DIP_SHARE)
    fastest = int(np.argmax(speeds[revolute])) if revolute.any() else 0
    return {
        "reach_ratio": realism.reach_ratio(run.target, shoulder, length),
        "arm_length_cm": length,
        "target_azimuth_deg": float(np.degrees(azimuth)),
        "target_elevation_deg": float(np.degrees(elevation)),
        "reversals": int(reversals.sum()),
        "reversals_arm": int(reversals[in_arm].sum()),
        **{f"reversals_{part}": int(reversals[groups[part]].sum()) if part in groups else 0 for part in BODY_PARTS},
        "joints_reversing": int(np.count_nonzero(reversals)),
        "travel_deg": float(np.degrees(np.sum(realism.travel(q[:, revolute])))),
        "wasted_motion_deg": float(np.degrees(wasted)),
        "wasted_motion_fraction": wasted_fraction,
        "trunk_range_deg": float(np.degrees(trunk_range)),
        "trunk_net_deg": float(np.degrees(trunk_net)),
        "trunk_lean_cm": lean,
        "trunk_leans": "none" if abs(lean) < LEAN_TOLERANCE_CM else ("toward" if lean > 0 else "away"),
        "trunk_displacement_cm": shift,
        "minjerk_rms_deg": float(np.degrees(np.sqrt(np.mean(deviation[revolute] ** 2)))) if revolute.any() else 0.0,
        "minjerk_rms_max_deg": float(np.degrees(deviation[revolute][worst])) if revolute.any() else 0.0,
        "minjerk_worst_joint": revolute_names[worst] if revolute.any() else "",
        "peak_speed_deg_s": float(np.degrees(speeds[revolute][fastest])) if revolute.any() else 0.0,
        "peak_speed_joint": revolute_names[fastest] if revolute.any() else "",
        "peak_time_spread_s": realism.peak_time_spread(peak_times, moving),
        "peak_time_spread_shoulder_elbow_s": realism.peak_time_spread(peak_times, shoulder_elbow),
        "near_limit_seconds": settings.duration * realism.time_share(np.any(near, axis=1), times),
        "joints_near_limit": int(np.count_nonzero(np.any(near, axis=0))),
        "hand_path_straightness": realism.path_straightness(dense.hand, dense.hand[0], run.target),
        "hand_speed_peak_ratio": speed_ratio,
        "hand_speed_peak_fraction": speed_peak_fraction,
        "joints_moving_10deg": int(np.count_nonzero(checked)),
        "joints_multi_peaked": int(np.count_nonzero(peaks > 1)),
        "speed_peaks_max": int(peaks.max()) if peaks.size else 0,
        "duration_s": settings.duration,
        "reversal_threshold_deg": settings.reversal_threshold,
    }
