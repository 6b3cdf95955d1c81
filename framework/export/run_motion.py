"""The motion of a run as the exports need it: the DH chain, the joint values and the hand over time.

It comes from a run folder's problem.json and trajectory.csv
(:func:`load_run_motion`), or from the same records in memory while a run
writes its folder (:func:`run_motion`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np
from motionpred.framework.dynamics.pin_models import GRAVITY
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.dh import PRISMATIC, DHTable

if TYPE_CHECKING:
    import pandas as pd

#: Where a run folder keeps the config Hydra composed for it (holds ``duration``).
HYDRA_CONFIG = Path(".hydra") / "config.yaml"
#: The movement's duration where a run folder does not record one, s (the config's default).
DEFAULT_DURATION = 1.0
#: Relative spread of the time steps below which the instants count as equally spaced.
_EVEN_STEPS = 1e-9


@dataclass(frozen=True)
class RunMotion:
    """A run's chain and motion, in the project's units.

    Attributes
    ----------
    label : str
        The model's name.
    table : DHTable
        The chain (cm, rad), its base pose and tool point included.
    joint_names : list of str, length n
    parts : list of str, length n
        The body part of each joint (``torso``, ``shoulder``, ...).
    lower, upper : ndarray, shape (n,)
        Joint limits, rad for revolute and cm for prismatic joints.
    times : ndarray, shape (T,)
        The instants in seconds (normalized time times the movement's duration).
    q : ndarray, shape (T, n)
        Joint values at the instants, rad for revolute and cm for prismatic joints.
    hand : ndarray, shape (T, 3)
        The project's hand point at the instants, cm, base frame (x forward, y left, z up).
    bodies : tuple of n + 1 (mass kg, centre of mass (3,) m, inertia (3, 3) kg m^2) or None
        The rigid body each DH frame carries (the subject's segments and the load, problem.json's
        ``bodies``; centre of mass in the frame, inertia about it in the frame's axes), None for a frame
        without; empty where the run had no body dynamics.
    gravity : float
        m/s^2, along -z of the base frame (the run's dynamics).
    """

    label: str
    table: DHTable
    joint_names: list[str]
    parts: list[str]
    lower: np.ndarray
    upper: np.ndarray
    times: np.ndarray
    q: np.ndarray
    hand: np.ndarray
    bodies: tuple[tuple[float, np.ndarray, np.ndarray] | None, ...] = ()
    gravity: float = GRAVITY

    @property
    def prismatic(self) -> np.ndarray:
        """ndarray of bool, shape (n,): True where the joint is prismatic."""
        return self.table.prismatic

    @property
    def rate(self) -> float:
        """Frames per second of the instants.

        Raises
        ------
        UserError
            When the instants are not equally spaced (frame-based formats need a constant rate).
        """
        steps = np.diff(self.times)
        if steps.size == 0 or steps.min() <= 0 or np.ptp(steps) > _EVEN_STEPS * steps.mean():
            raise UserError(
                "export: the run's instants are not equally spaced in time; the .trc, .c3d and .bvh formats "
                "need a constant frame rate (give n_time >= 2)"
            )
        return 1.0 / float(steps.mean())


def run_motion(problem: Mapping[str, Any], trajectory: pd.DataFrame, duration: float) -> RunMotion:
    """The motion from a run's problem record and trajectory table (as written to problem.json and trajectory.csv).

    Parameters
    ----------
    problem : mapping
        The content of problem.json (:func:`motionpred.framework.results.files.problem_record`).
    trajectory : DataFrame, T rows
        The content of trajectory.csv: ``t``, one column per joint (``NAME_deg`` or ``NAME_cm``),
        ``hand_x_cm``, ``hand_y_cm``, ``hand_z_cm``.
    duration : float
        The movement's duration, s.

    Raises
    ------
    UserError
        When the model is not a DH chain (a URDF model) or a column is missing.
    """
    model = problem["model"]
    rows = model["dh"]["rows"]
    label = str(model["label"])
    values = {key: [row[key] for row in rows] for key in ("theta", "d", "a", "alpha")}
    if any(value is None or not math.isfinite(float(value)) for column in values.values() for value in column):
        raise UserError(
            f"export: the model {label} is not a DH table (a URDF model); the exports need a DH model "
            f"(model=santos21, model=santos15 or a DH table of your own)"
        )
    names = [str(row["joint"]) for row in rows]
    prismatic = np.array([row["type"] == PRISMATIC for row in rows])
    table = DHTable(
        theta=np.array(values["theta"], dtype=float),
        d=np.array(values["d"], dtype=float),
        a=np.array(values["a"], dtype=float),
        alpha=np.array(values["alpha"], dtype=float),
        prismatic=prismatic,
        tool=np.asarray(model["tool"], dtype=float),
        base=np.asarray(model["base_pose"], dtype=float),
    )
    columns = [f"{name}_cm" if slides else f"{name}_deg" for name, slides in zip(names, prismatic)]
    hand_columns = ["hand_x_cm", "hand_y_cm", "hand_z_cm"]
    missing = [column for column in ["t", *columns, *hand_columns] if column not in trajectory.columns]
    if missing:
        raise UserError(f"export: trajectory.csv has no column {missing[0]}; it does not belong to this problem.json")
    q = trajectory[columns].to_numpy(dtype=float)
    q = np.where(prismatic, q, np.radians(q))
    bodies = problem.get("bodies") or {}
    return RunMotion(
        label=label,
        table=table,
        joint_names=names,
        parts=[str(part) for part in model["parts"]],
        lower=np.asarray(model["lower"], dtype=float),
        upper=np.asarray(model["upper"], dtype=float),
        times=float(duration) * trajectory["t"].to_numpy(dtype=float),
        q=q,
        hand=trajectory[hand_columns].to_numpy(dtype=float),
        bodies=tuple(_body(frame) for frame in bodies.get("frames", [])),
        gravity=float(bodies.get("gravity_m_s2", GRAVITY)),
    )


def _body(frame: Mapping[str, Any] | None) -> tuple[float, np.ndarray, np.ndarray] | None:
    """One frame of problem.json's ``bodies``: (mass kg, centre of mass (3,) m, inertia (3, 3) kg m^2), or None."""
    if frame is None:
        return None
    return (
        float(frame["mass_kg"]),
        np.asarray(frame["com_m"], dtype=float).reshape(3),
        np.asarray(frame["inertia_kg_m2"], dtype=float).reshape(3, 3),
    )


def load_run_motion(folder: Path) -> RunMotion:
    """The motion of the run in ``folder`` (its problem.json, trajectory.csv and, for the duration,
    .hydra/config.yaml; without that file the duration is the config's default, 1 s).

    Raises
    ------
    UserError
        When the folder or one of its files is missing or cannot be read.
    """
    import pandas as pd
    import yaml
    from motionpred.framework.results.files import PROBLEM_FILE, TRAJECTORY_FILE

    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"RUN: {folder} is not a folder; give a motionpred run folder (hydra.run.dir)")
    for name in (PROBLEM_FILE, TRAJECTORY_FILE):
        if not (folder / name).is_file():
            raise UserError(f"RUN: {folder} holds no {name}; give the folder of a finished motionpred run")
    try:
        problem = json.loads((folder / PROBLEM_FILE).read_text(encoding="utf-8"))
        trajectory = pd.read_csv(folder / TRAJECTORY_FILE)
        config = (
            yaml.safe_load((folder / HYDRA_CONFIG).read_text(encoding="utf-8"))
            if (folder / HYDRA_CONFIG).is_file()
            else {}
        )
    except (ValueError, UnicodeDecodeError, yaml.YAMLError, pd.errors.ParserError) as error:
        reason = " ".join(str(error).split()) or type(error).__name__
        raise UserError(f"RUN: a file of {folder} cannot be read ({reason}); run the job again") from None
    if not isinstance(problem, dict) or "model" not in problem:
        raise UserError(f"RUN: {folder / PROBLEM_FILE} is not a motionpred problem.json (no model)")
    duration = config.get("duration", DEFAULT_DURATION) if isinstance(config, dict) else DEFAULT_DURATION
    try:
        return run_motion(problem, trajectory, float(duration))
    except (KeyError, TypeError, ValueError) as error:
        raise UserError(
            f"RUN: {folder / PROBLEM_FILE} is not a motionpred problem.json ({type(error).__name__}: {error}); "
            "run the job again"
        ) from None
