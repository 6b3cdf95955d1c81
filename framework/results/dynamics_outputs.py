"""What a run reports of its dynamics: joint speeds, accelerations and torques per instant, peaks and effort.

Joint velocities and accelerations are written for every run (deg/s, deg/s^2;
cm/s, cm/s^2 for prismatic joints) at the movement's ``duration``; the torques
(N m; N for prismatic joints), their peaks, the peak share of joint strength and
the absolute mechanical work only where the run carries the body's dynamics
(a ``subject``, a ``load`` or a torque objective).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from motionpred.framework.dynamics.sampled import time_weights
from motionpred.framework.objective import Samples

if TYPE_CHECKING:
    from motionpred.framework.problem import MotionProblem

#: Body parts whose peak torque the metrics (and the summary) report.
REPORTED_PARTS = ("torso", "clavicle", "shoulder", "elbow", "forearm", "wrist")


def motion_columns(problem: MotionProblem, samples: Samples, duration: float) -> dict[str, np.ndarray]:
    """Columns (T,) of trajectory.csv: every joint's velocity and acceleration, and its torque where known."""
    model = problem.model
    scale = np.where(model.revolute, 180.0 / np.pi, 1.0)
    unit = ["deg" if revolute else "cm" for revolute in model.revolute]
    columns: dict[str, np.ndarray] = {}
    velocity = samples.q[1] * scale / duration
    acceleration = samples.q[2] * scale / duration**2
    for index, name in enumerate(model.joint_names):
        columns[f"{name}_vel_{unit[index]}_s"] = velocity[:, index]
    for index, name in enumerate(model.joint_names):
        columns[f"{name}_acc_{unit[index]}_s2"] = acceleration[:, index]
    dynamics = problem.context.dynamics
    if dynamics is not None:
        tau = dynamics.torques(samples.q[0], samples.q[1], samples.q[2])
        for index, name in enumerate(model.joint_names):
            columns[f"{name}_torque_{'Nm' if model.revolute[index] else 'N'}"] = tau[:, index]
    return columns


def dynamics_metrics(problem: MotionProblem, samples: Samples) -> dict[str, Any]:
    """The dynamics' metrics of result.json; empty where the run carries no dynamics.

    ``peak_torque_<part>_Nm``: the largest over the instants of the norm of the
    part's joint torques (revolute joints); ``peak_strength_pct``: the largest
    |tau_i| / S_i over joints and instants, percent; ``effort_J``: the absolute
    mechanical work sum_j w_j sum_i |tau_i qdot_i| (trapezoid weights, s);
    ``peak_torque_by_joint`` and ``peak_strength_pct_by_joint``: per joint.
    """
    dynamics = problem.context.dynamics
    if dynamics is None:
        return {}
    model = problem.model
    tau = dynamics.torques(samples.q[0], samples.q[1], samples.q[2])
    _, speed, _ = dynamics.physical(samples.q[0], samples.q[1], samples.q[2])
    share = 100.0 * np.abs(tau) / dynamics.strength
    metrics: dict[str, Any] = {}
    for part in REPORTED_PARTS:
        joints = [i for i, name in enumerate(model.parts) if name == part and model.revolute[i]]
        if joints:
            metrics[f"peak_torque_{part}_Nm"] = float(np.max(np.linalg.norm(tau[:, joints], axis=1)))
    metrics["peak_strength_pct"] = float(share.max())
    metrics["effort_J"] = float(np.sum(time_weights(problem.context.times, dynamics.duration) @ np.abs(tau * speed)))
    metrics["load_kg"] = dynamics.load.mass_kg
    if dynamics.subject is not None:
        metrics["subject_mass_kg"] = dynamics.subject.mass_kg
        metrics["subject_stature_cm"] = dynamics.subject.stature_cm
    return metrics


def peaks_by_joint(problem: MotionProblem, samples: Samples) -> dict[str, dict[str, float]]:
    """result.json's ``dynamics``: each joint's peak |torque| (``peak_torque``, N m or N) and peak share of its
    strength (``peak_strength_pct``); empty where the run carries no dynamics."""
    dynamics = problem.context.dynamics
    if dynamics is None:
        return {}
    names = problem.model.joint_names
    peak = np.abs(dynamics.torques(samples.q[0], samples.q[1], samples.q[2])).max(axis=0)
    return {
        "peak_torque": dict(zip(names, peak.tolist())),
        "peak_strength_pct": dict(zip(names, (100.0 * peak / dynamics.strength).tolist())),
    }
