"""The ranking of a sweep's configurations by the literature criteria they meet over its targets.

A sweep such as ``+experiment=motor_models`` crosses configurations (motor-control models, scenes) with
targets. Its jobs' labels name both (``motor_model=jerk reach=ahead_070``): the keys of
:data:`TARGET_KEYS` name the target, every other key the configuration. Where a sweep has at least
two configurations and two targets, the report ranks the configurations by the criteria
(:mod:`motionpred.framework.results.criteria`) met over the targets, sum and per criterion, lists the
targets where each criterion fails, and draws the hand speed and the arm joints' velocities of each
configuration side by side (:func:`profiles_figure`).
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.drawing import fixed_margins, new_figure
from motionpred.framework.report.profiles import hand_speed
from motionpred.framework.results.aggregate import job_config
from motionpred.framework.results.criteria import CRITERIA
from motionpred.framework.results.files import TRAJECTORY_FILE
from motionpred.framework.results.metrics import ARM_PARTS

#: Override keys that name a job's target; every other key of a label names its configuration.
TARGET_KEYS = ("reach", "target", "grid.x", "grid.y", "grid.z")
#: Job statuses whose criteria count (a job that stopped short of its tolerance still has its motion).
FINISHED = ("success", "not_converged")
#: Configurations drawn side by side in the profile figure.
MAX_CONFIGURATIONS = 8


def label_overrides(label: str) -> dict[str, str]:
    """A job label's ``key=value`` words as a mapping, ``+``/``~`` prefixes dropped (other words are left out)."""
    pairs = (word.lstrip("+~").partition("=") for word in str(label).split())
    return {key: value for key, equals, value in pairs if equals}


def configurations_and_targets(summary: pd.DataFrame) -> tuple[pd.Series, pd.Series] | None:
    """Each job's configuration and target names, from its label; None where the sweep does not cross at
    least two configurations with at least two targets.

    Returns
    -------
    configuration, target : Series of str
        Indexed like ``summary``: the non-target overrides (``motor_model=jerk``), the target overrides
        (``reach=ahead_070``), each as ``key=value`` words in label order.
    """
    if "label" not in summary.columns or summary.empty:
        return None
    overrides = [label_overrides(label) for label in summary["label"]]
    configuration = pd.Series(
        [" ".join(f"{k}={v}" for k, v in pairs.items() if k not in TARGET_KEYS) for pairs in overrides],
        index=summary.index,
    )
    target = pd.Series(
        [" ".join(f"{k}={v}" for k, v in pairs.items() if k in TARGET_KEYS) for pairs in overrides],
        index=summary.index,
    )
    if configuration.nunique() < 2 or target.nunique() < 2 or (configuration == "").any() or (target == "").any():
        return None
    return configuration, target


def passed(value: Any) -> bool | None:
    """A ``criterion_<name>`` cell as True, False or None (does not apply), in memory or read back from CSV."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str) and value in ("True", "False"):
        return value == "True"
    return None


def ranking_table(summary: pd.DataFrame) -> pd.DataFrame | None:
    """The configurations ranked by the criteria they meet over their finished targets.

    Parameters
    ----------
    summary : DataFrame
        One row per job: ``label``, ``status``, ``criteria_met``, ``criteria_checked`` and the
        ``criterion_<name>`` columns (True, False, or empty where a criterion does not apply).

    Returns
    -------
    DataFrame or None
        One row per configuration, best first: ``rank`` (configurations with the same criteria met and
        checked share one), ``configuration``, ``targets`` (finished of planned), ``converged``,
        ``criteria met``, ``criteria checked``, ``met (%)``, then per criterion ``met/checked`` over the
        targets. Ties in criteria met go to the larger share met, then to more converged targets.
        None where :func:`configurations_and_targets` finds no configurations to rank.
    """
    grouped = configurations_and_targets(summary)
    if grouped is None:
        return None
    configuration, _ = grouped
    status = summary["status"] if "status" in summary.columns else pd.Series("success", index=summary.index)
    rows = []
    for name in dict.fromkeys(configuration):
        jobs = summary[configuration == name]
        done = jobs[status[jobs.index].isin(FINISHED)]
        met = int(pd.to_numeric(done.get("criteria_met"), errors="coerce").fillna(0).sum())
        checked = int(pd.to_numeric(done.get("criteria_checked"), errors="coerce").fillna(0).sum())
        row: dict[str, Any] = {
            "configuration": name,
            "targets": f"{len(done)} of {len(jobs)}",
            "converged": int((status[done.index] == "success").sum()),
            "criteria met": met,
            "criteria checked": checked,
            "met (%)": round(100.0 * met / checked, 1) if checked else float("nan"),
        }
        for criterion in CRITERIA:
            column = f"criterion_{criterion.name}"
            values = [passed(value) for value in done[column]] if column in done.columns else []
            row[criterion.name] = f"{sum(v is True for v in values)}/{sum(v is not None for v in values)}"
        rows.append(row)
    table = pd.DataFrame(rows)
    table = table.sort_values(
        ["criteria met", "met (%)", "converged", "configuration"], ascending=[False, False, False, True], kind="stable"
    ).reset_index(drop=True)
    key = list(zip(table["criteria met"], table["criteria checked"]))
    table.insert(0, "rank", [1 + next(i for i, k in enumerate(key) if k == mine) for mine in key])
    return table


def failures_table(summary: pd.DataFrame) -> pd.DataFrame | None:
    """Where each criterion fails: one row per configuration (in the order of :func:`ranking_table`), one
    column per criterion listing the targets (their override values) that fail it, space separated; empty
    where none does. None where there is nothing to rank."""
    ranking = ranking_table(summary)
    if ranking is None:
        return None
    configuration, target = configurations_and_targets(summary)  # type: ignore[misc]
    status = summary["status"] if "status" in summary.columns else pd.Series("success", index=summary.index)
    rows = []
    for name in ranking["configuration"]:
        jobs = summary[(configuration == name) & status.isin(FINISHED)]
        row = {"configuration": name}
        for criterion in CRITERIA:
            column = f"criterion_{criterion.name}"
            failing = [
                index for index in jobs.index if column in jobs.columns and passed(jobs.at[index, column]) is False
            ]
            row[criterion.name] = " ".join(_target_name(target[index]) for index in failing)
        rows.append(row)
    return pd.DataFrame(rows)


def ranking_html(summary: pd.DataFrame) -> list[str]:
    """The report's ranking section (heading, both tables), or no parts where there is nothing to rank."""
    ranking = ranking_table(summary)
    if ranking is None:
        return []
    failures = failures_table(summary)
    names = ", ".join(f"{criterion.name} ({criterion.source})" for criterion in CRITERIA)
    return [
        "<h2>Ranking by literature criteria met</h2>",
        "<p>Each configuration over its finished targets: the criteria met of those that apply (docs/realism.md; "
        f"per criterion: met/checked). Criteria: {html.escape(names)}.</p>",
        ranking.to_html(index=False, na_rep="", float_format=lambda value: f"{value:g}"),
        "<h3>Targets where a criterion fails</h3>",
        failures.to_html(index=False, na_rep=""),  # type: ignore[union-attr]
    ]


def profiles_figure(sweep_dir: Path, summary: pd.DataFrame) -> tuple[Figure, str] | None:
    """Hand speed and arm joint velocities of each configuration side by side, in the ranking's order.

    One column per configuration (the first :data:`MAX_CONFIGURATIONS` of the ranking). Top row: the
    hand's speed (cm/s, the chain's Jacobian times the joint velocities of trajectory.csv) at every
    finished target, one colour per target. Bottom row: the arm joints' velocities (deg/s) at the first
    target every drawn configuration finished, one colour per joint. The rows share their y-axes, so
    the profiles compare at one scale.
    """
    ranking = ranking_table(summary)
    if ranking is None or "folder" not in summary.columns:
        return None
    configuration, target = configurations_and_targets(summary)  # type: ignore[misc]
    status = summary["status"] if "status" in summary.columns else pd.Series("success", index=summary.index)
    drawn = list(ranking["configuration"][:MAX_CONFIGURATIONS])
    jobs = {
        (configuration[index], target[index]): Path(sweep_dir) / str(summary.at[index, "folder"])
        for index in summary.index
        if status[index] in FINISHED
        and (Path(sweep_dir) / str(summary.at[index, "folder"]) / TRAJECTORY_FILE).is_file()
    }
    targets = list(dict.fromkeys(target))
    shared = [name for name in targets if all((config, name) in jobs for config in drawn)]
    if not shared:
        return None
    fig = new_figure(2.6 * len(drawn) + 1.6, 6.0)
    top = fig.add_subplot(2, len(drawn), 1)
    bottom = fig.add_subplot(2, len(drawn), len(drawn) + 1)
    colours = _colours(len(targets))
    models: dict[str, KinematicModel] = {}
    joint_colours: dict[str, Any] = {}
    for column, config in enumerate(drawn):
        ax_speed = top if column == 0 else fig.add_subplot(2, len(drawn), column + 1, sharey=top, sharex=top)
        ax_joint = bottom if column == 0 else fig.add_subplot(2, len(drawn), len(drawn) + column + 1, sharey=bottom)
        for number, name in enumerate(targets):
            if (config, name) not in jobs:
                continue
            seconds, speed, _ = _profiles(jobs[(config, name)], models)
            ax_speed.plot(seconds, speed, color=colours[number], lw=1.2, label=_target_name(name))
        seconds, _, velocities = _profiles(jobs[(config, shared[0])], models)
        for joint, values in velocities.items():
            colour = joint_colours.setdefault(joint, f"C{len(joint_colours) % 10}")
            ax_joint.plot(seconds, values, color=colour, lw=1.2, label=joint)
        ax_speed.set_title(_title(ranking, config), fontsize=8)
        ax_joint.set_xlabel("time (s)", fontsize=8)
        for ax in (ax_speed, ax_joint):
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if column:
                ax.tick_params(labelleft=False)
    top.set_ylabel("hand speed (cm/s)", fontsize=8)
    bottom.set_ylabel(f"arm joint velocity (deg/s)\n{_target_name(shared[0])}", fontsize=8)
    fig.axes[-2].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.axes[-1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.suptitle("Hand speed and arm joint velocities per configuration, in the ranking's order", fontsize=10)
    fixed_margins(fig, left=0.9, right=1.5, top=0.8, bottom=0.6, hspace=0.35)
    caption = (
        "Hand speed (top, one line per target) and arm joint velocities (bottom, at "
        f"{_target_name(shared[0])}) of each configuration, best ranked first"
    )
    return fig, caption


def _profiles(folder: Path, models: dict[str, KinematicModel]) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """A job's time (s), hand speed (cm/s, shape (D,)) and arm joint velocities (deg/s, joint -> (D,))."""
    table = pd.read_csv(folder / TRAJECTORY_FILE)
    model = _job_model(folder, models)
    duration = float(job_config(folder).get("duration", 1.0))
    joints = list(table.columns[1 : table.columns.get_loc("hand_x_cm")])
    positions = table[joints].to_numpy(dtype=float)
    rates = table[[_velocity_column(joint) for joint in joints]].to_numpy(dtype=float) * duration
    revolute = np.array([joint.endswith("_deg") for joint in joints])
    q = np.where(revolute, np.radians(positions), positions)
    dq = np.where(revolute, np.radians(rates), rates)
    arm = np.isin(np.array(model.parts), ARM_PARTS) & revolute
    velocities = {
        joints[i].removesuffix("_deg").replace("_", " "): table[_velocity_column(joints[i])].to_numpy(dtype=float)
        for i in np.flatnonzero(arm)
    }
    return table["t"].to_numpy(dtype=float) * duration, hand_speed(model, q, dq, duration), velocities


def _velocity_column(joint: str) -> str:
    """``elbow_flexion_deg`` -> ``elbow_flexion_vel_deg_s``; ``clavicle_x_cm`` -> ``clavicle_x_vel_cm_s``."""
    stem, _, unit = joint.rpartition("_")
    return f"{stem}_vel_{unit}_s"


def _job_model(folder: Path, cache: dict[str, KinematicModel]) -> KinematicModel:
    """The job's kinematic model, built from its config (cached by the model's config)."""
    config = job_config(folder).get("model")
    key = repr(config)
    if key not in cache:
        if not isinstance(config, dict):
            raise UserError(f"{folder}: its .hydra/config.yaml has no model; the profile figure needs it")
        cache[key] = REGISTRY.create("model", config)
    return cache[key]


def _target_name(target: str) -> str:
    """``reach=ahead_070`` -> ``ahead_070``: a target's override values."""
    return " ".join(word.partition("=")[2] for word in target.split())


def _title(ranking: pd.DataFrame, config: str) -> str:
    row = ranking[ranking["configuration"] == config].iloc[0]
    words = " ".join(word.partition("=")[2] for word in config.split())
    return f"{row['rank']}. {words}: {row['criteria met']} of {row['criteria checked']}"


def _colours(count: int) -> list[Any]:
    """The report's distinct colours (imported here: report.py imports this module)."""
    from motionpred.framework.report.report import distinct_colors

    return distinct_colors(count)
