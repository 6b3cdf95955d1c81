"""The files of a run: result.json, trajectory.csv, problem.json, each written atomically."""

from __future__ import annotations

import csv
import json
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, TextIO

import numpy as np
from motionpred.framework.dynamics.pin_models import GRAVITY
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.results.dynamics_outputs import motion_columns, peaks_by_joint
from motionpred.framework.results.provenance import config_digest
from motionpred.framework.run_record import Run

if TYPE_CHECKING:
    import pandas as pd

RESULT_FILE = "result.json"
TRAJECTORY_FILE = "trajectory.csv"
PROBLEM_FILE = "problem.json"


def write_json(path: Path, data: Any) -> None:
    """JSON with NaN and infinities written as null, atomically."""
    write_atomic(path, lambda stream: json.dump(_jsonable(data), stream, indent=2, allow_nan=False))


def write_csv(path: Path, table: pd.DataFrame) -> None:
    """A DataFrame as CSV without its index, atomically."""
    write_atomic(path, lambda stream: table.to_csv(stream, index=False, lineterminator="\n"))


def write_columns(path: Path, columns: Mapping[str, np.ndarray]) -> None:
    """Float columns of one length as CSV, atomically: the text :func:`write_csv` writes for the same
    columns as a DataFrame (each value as numpy prints it, NaN as an empty field), without importing pandas."""
    names = list(columns)
    cells = [np.asarray(columns[name], dtype=float) for name in names]
    texts = [values.astype(str) for values in cells]
    for values, text in zip(cells, texts):
        text[np.isnan(values)] = ""

    def write(stream: TextIO) -> None:
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(names)
        writer.writerows(zip(*texts))

    write_atomic(path, write)


def trajectory_columns(run: Run, duration: float = 1.0) -> dict[str, np.ndarray]:
    """The columns (T,) of trajectory.csv, in order: t, every joint (deg for revolute, cm for prismatic), hand,
    path point, distance, then the joints' velocities, accelerations (for a movement of ``duration`` s) and
    torques where known (:func:`~motionpred.framework.results.dynamics_outputs.motion_columns`)."""
    problem = run.problem
    model = problem.model
    samples = problem.samples(run.result.z)
    columns: dict[str, np.ndarray] = {"t": np.asarray(problem.context.times, dtype=float)}
    for index, name in enumerate(model.joint_names):
        values = samples.q[0][:, index]
        if model.revolute[index]:
            columns[f"{name}_deg"] = np.degrees(values)
        else:
            columns[f"{name}_cm"] = values
    for axis, key in enumerate("xyz"):
        columns[f"hand_{key}_cm"] = samples.hand[:, axis]
    for axis, key in enumerate("xyz"):
        columns[f"path_{key}_cm"] = problem.context.path[:, axis]
    columns["distance_cm"] = np.linalg.norm(samples.hand - problem.context.path, axis=1)
    return {**columns, **motion_columns(problem, samples, duration)}


def trajectory_table(run: Run, duration: float = 1.0) -> pd.DataFrame:
    """:func:`trajectory_columns` as a DataFrame, one row per instant."""
    import pandas as pd

    return pd.DataFrame(trajectory_columns(run, duration))


def problem_record(run: Run, config: dict[str, Any]) -> dict[str, Any]:
    """Everything needed to solve the same problem again with another tool, with units."""
    problem = run.problem
    model = problem.model
    ctx = problem.context
    return {
        "units": {
            "length": "cm",
            "angle": "rad",
            "time": "normalized to [0, 1]",
            "prismatic_joint": "cm",
            "eps": "cm^2",
        },
        "model": {
            "label": model.label,
            "dh": {
                "convention": "standard DH: Rz(theta + q) Tz(d) Tx(a) Rx(alpha); prismatic joints add q to d",
                "rows": model.dh_rows(),
            },
            "base_pose": getattr(getattr(model, "table", None), "base", np.eye(4)),
            "tool": model.tool,
            "joint_names": model.joint_names,
            "joint_types": model.joint_types,
            "parts": model.parts,
            "lower": model.lower,
            "upper": model.upper,
            "neutral": model.neutral,
            "weights": model.weights,
        },
        "instants": ctx.times,
        "path_points": ctx.path,
        "target": run.target,
        "q_init": ctx.q_init,
        "q_final": ctx.q_final,
        "eps": problem.eps,
        "objectives": {
            term.plugin_name: config["objective"][key] for key, term in zip(config["objective"], problem.objectives)
        },
        "trajectory": config["trajectory"],
        "constrained_instants": np.flatnonzero(
            np.ones(len(ctx.times), dtype=bool) if ctx.constrained is None else ctx.constrained
        ),
        "constraint": "||x_hand(q(t_j)) - path_j||^2 <= eps for every constrained instant j (constrained_instants: "
        "every instant unless the path is free); lower <= q(t) <= upper",
        **_bodies_record(run),
    }


def _bodies_record(run: Run) -> dict[str, Any]:
    """``{"bodies": ...}``: the rigid body of each DH frame (the subject's segments and the load) and gravity,
    where the run carries the body's dynamics on a DH chain; else nothing."""
    dynamics = run.problem.context.dynamics
    frames = [] if dynamics is None else dynamics.frame_bodies()
    if not frames:
        return {}
    return {
        "bodies": {
            "units": "mass kg; centre of mass m in the DH frame; inertia kg m^2 about the centre of mass, frame axes",
            "gravity_m_s2": GRAVITY,
            "frames": [
                None if body is None else {"mass_kg": body[0], "com_m": body[1], "inertia_kg_m2": body[2]}
                for body in frames
            ],
        }
    }


def result_record(run: Run, metrics: dict[str, Any], config: dict[str, Any]) -> dict[str, Any]:
    """The content of result.json: status, metrics, timings, counts, the chosen plugins, the target (cm: the
    path's last point), the convergence trace of the attempt kept (``objective``, ``infeasibility``, ``step`` per
    ``iteration``: :class:`motionpred.framework.solver.Iteration`; empty where the solver reports no iterations)
    and the config digest."""
    result = run.result
    summary = summary_record(run, metrics, config)
    target = summary.pop("target")
    return {
        **summary,
        "q_init_deg": _degrees(run, run.problem.context.q_init),
        "q_final_deg": _degrees(run, run.problem.context.q_final),
        "design": result.z,
        "starts": result.starts,
        "convergence": [asdict(iteration) for iteration in result.trace],
        "target": target,
        "config_digest": config_digest(config),
        **_dynamics_record(run),
    }


def summary_record(run: Run, metrics: dict[str, Any], config: dict[str, Any]) -> dict[str, Any]:
    """What a summary row takes from :func:`result_record` (``status``, ``success``, ``solver_status``,
    ``message``, ``plugins``, ``metrics``, ``target``), without the postures, the design vector, the trace and
    the digest: a batch target's record where it writes no run files."""
    result = run.result
    return {
        "status": "success" if result.success else "not_converged",
        "success": result.success,
        "solver_status": result.status,
        "message": result.message,
        "plugins": plugin_choices(config),
        "metrics": metrics,
        "target": run.target,
    }


def _dynamics_record(run: Run) -> dict[str, Any]:
    """``{"dynamics": per-joint peaks}`` where the run carries the body's dynamics, else nothing."""
    peaks = peaks_by_joint(run.problem, run.problem.samples(run.result.z))
    return {"dynamics": peaks} if peaks else {}


def error_record(message: str, config: dict[str, Any] | None) -> dict[str, Any]:
    """result.json of a run that a user error stopped: its message, choices, target (cm, where valid) and config digest."""
    record: dict[str, Any] = {
        "status": "error",
        "success": False,
        "message": message,
        "plugins": plugin_choices(config) if config else {},
    }
    if config:
        target = config.get("target")
        if (
            isinstance(target, list)
            and len(target) == 3
            and all(isinstance(value, (int, float)) and not isinstance(value, bool) for value in target)
        ):
            record["target"] = [float(value) for value in target]
        record["config_digest"] = config_digest(config)
    return record


def plugin_choices(config: dict[str, Any]) -> dict[str, Any]:
    """The plugin names a config selects, by kind."""

    def name_of(node: Any) -> Any:
        return node.get("label", node.get("name")) if isinstance(node, dict) else node

    objectives = config.get("objective") or {}
    return {
        "model": name_of(config.get("model")),
        "path": name_of(config.get("path")),
        "trajectory": name_of(config.get("trajectory")),
        "objective": list(objectives) if isinstance(objectives, dict) else objectives,
        "solver": name_of(config.get("solver")),
    }


def write_run(directory: Path, run: Run, metrics: dict[str, Any], config: dict[str, Any]) -> list[Path]:
    """Write trajectory.csv, problem.json, then result.json (last, so its presence means a complete run)."""
    directory = Path(directory)
    written = [directory / TRAJECTORY_FILE, directory / PROBLEM_FILE, directory / RESULT_FILE]
    write_columns(written[0], trajectory_columns(run, float(config.get("duration", 1.0))))
    write_json(written[1], problem_record(run, config))
    write_json(written[2], result_record(run, metrics, config))
    return written


def _degrees(run: Run, q: np.ndarray) -> list[float]:
    return np.where(run.problem.model.revolute, np.degrees(q), q).tolist()


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(key): _jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value
