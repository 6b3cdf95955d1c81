"""A sweep folder's jobs as one table: summary.csv, one row per job.

A Hydra multirun leaves one folder per job (``<sweep>/<job number>`` by default), holding
``.hydra/config.yaml`` and ``.hydra/overrides.yaml`` from the job's start and ``result.json``
from its end (written last, atomically: its presence means the job finished). The sweep
callback adds ``sweep_info.json`` at the sweep's start (planned job count, provenance).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Iterable, Mapping

import pandas as pd
import yaml
from motionpred.framework.results.files import RESULT_FILE, plugin_choices, write_csv, write_json
from motionpred.framework.results.provenance import git_commit, machine, package_versions, versions_text
from omegaconf import OmegaConf

SUMMARY_FILE = "summary.csv"
SWEEP_INFO_FILE = "sweep_info.json"
#: The status of a job that has no complete result.json (not started, running, killed, or lost).
MISSING = "missing"
#: The status of a batch target whose worker process died twice (killed, out of memory; it is retried once).
CRASHED = "crashed"
#: The summary column of each plugin kind: the objective terms go under ``objectives``, since the
#: metric ``objective`` is the objective's final value.
PLUGIN_COLUMNS = {
    "model": "model",
    "path": "path",
    "trajectory": "trajectory",
    "objective": "objectives",
    "solver": "solver",
}
#: Leading columns of summary.csv, in this order where present; every metric follows.
LEADING_COLUMNS = (
    "job",
    "label",
    "status",
    "success",
    "overrides",
    "experiment",
    *PLUGIN_COLUMNS.values(),
    "target_x",
    "target_y",
    "target_z",
    "score",
    "criteria_met",
    "criteria_checked",
    "solver_status",
    "message",
)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def flatten_result(record: Mapping[str, Any]) -> dict[str, Any]:
    """One summary row from a result.json record.

    Parameters
    ----------
    record : mapping
        A result.json record: ``status``, ``success``, ``solver_status``, ``message``,
        ``plugins`` (kind -> name; ``objective`` a list of term names), ``metrics``
        (name -> number) and optionally ``target`` (3 numbers, cm).

    Returns
    -------
    dict
        ``status``, ``success``, ``solver_status``, ``message``; one key per plugin kind
        (:data:`PLUGIN_COLUMNS`: the objective terms joined by ``+`` as ``objectives``);
        ``target_x``, ``target_y``, ``target_z`` (cm) when the record has a target; then every
        metric under its own name. Other fields (postures, design vector) are left out.
    """
    row: dict[str, Any] = {key: record.get(key) for key in ("status", "success", "solver_status", "message")}
    for kind, name in (record.get("plugins") or {}).items():
        row[PLUGIN_COLUMNS.get(kind, kind)] = "+".join(map(str, name)) if isinstance(name, (list, tuple)) else name
    target = record.get("target")
    if target is not None and len(target) == 3:
        row.update(target_x=float(target[0]), target_y=float(target[1]), target_z=float(target[2]))
    row.update(record.get("metrics") or {})
    return row


def read_sweep_info(sweep_dir: Path) -> dict[str, Any]:
    """The sweep callback's sweep_info.json, or ``{}`` where the sweep ran without it."""
    try:
        return json.loads((Path(sweep_dir) / SWEEP_INFO_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def write_sweep_info(sweep_dir: Path, planned_jobs: int | None, command: list[str]) -> dict[str, Any]:
    """Write sweep_info.json at a sweep's start: planned job count (None if not known), start time, provenance."""
    info = {
        "planned_jobs": planned_jobs,
        "started_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "command": command,
        "git_commit": git_commit(),
        "versions": package_versions(),
        "machine": machine(),
    }
    write_json(Path(sweep_dir) / SWEEP_INFO_FILE, info)
    return info


def job_folders(sweep_dir: Path) -> list[Path]:
    """The job folders of a sweep: its subfolders that hold ``.hydra/overrides.yaml`` (``hydra.sweep.subdir``
    is one folder level, the job number by default)."""
    return sorted(path.parent.parent for path in Path(sweep_dir).glob("*/.hydra/overrides.yaml"))


def read_result(folder: Path) -> dict[str, Any] | None:
    """A job's result.json, or None when it has none (not finished) or it cannot be read as one: not JSON,
    nested too deeply, or with ``metrics``/``plugins`` that are not mappings or a ``target`` that is not 3 numbers."""
    try:
        record = json.loads((Path(folder) / RESULT_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(record, dict) or "status" not in record:
        return None
    target = record.get("target")
    well_formed = (
        isinstance(record.get("metrics") or {}, dict)
        and isinstance(record.get("plugins") or {}, dict)
        and (
            target is None
            or isinstance(target, list)
            and len(target) == 3
            and all(isinstance(value, (int, float)) and not isinstance(value, bool) for value in target)
        )
    )
    return record if well_formed else None


def job_config(folder: Path) -> dict[str, Any]:
    """A job's composed config (``.hydra/config.yaml``), interpolations resolved where they can be.

    ``{}`` where the file is missing or unreadable.
    """
    path = Path(folder) / ".hydra" / "config.yaml"
    config = _read_yaml(path)
    if not isinstance(config, dict):
        return {}
    if "${" not in path.read_text(encoding="utf-8"):
        return config
    try:
        return OmegaConf.to_container(OmegaConf.create(config), resolve=True)  # type: ignore[return-value]
    except Exception:  # an interpolation that needs Hydra's runtime: keep the values as written
        return config


def job_row(folder: Path, sweep_dir: Path) -> dict[str, Any]:
    """One summary row for a job folder: job number, overrides, choices, status, metrics, target, folder.

    The target of a finished job is the one its result.json records; only a job without one (missing)
    shows the target of its ``.hydra/config.yaml``.

    Where the config names a ``score`` metric (an Optuna study's), ``score`` holds its value for a
    successful job, the value the app returned to the sweeper.
    """
    folder = Path(folder)
    hydra_dir = folder / ".hydra"
    overrides = _read_yaml(hydra_dir / "overrides.yaml") or []
    hydra = (_read_yaml(hydra_dir / "hydra.yaml") or {}).get("hydra") or {}
    job = hydra.get("job") or {}
    choices = (hydra.get("runtime") or {}).get("choices") or {}
    config = job_config(folder)
    row: dict[str, Any] = {"job": _job_number(job.get("num"), folder.name), "overrides": " ".join(map(str, overrides))}
    if "experiment" in choices:
        row["experiment"] = choices["experiment"]
    record = read_result(folder)
    if record is None:
        unreadable = (folder / RESULT_FILE).exists()
        row.update(
            status=MISSING,
            success=False,
            message="result.json cannot be read as a result (not JSON, nested too deeply, or malformed fields)"
            if unreadable
            else "no result.json: the job has not finished",
        )
        row.update(
            {
                column: name
                for column, name in flatten_result({"plugins": _choices(config)}).items()
                if column in PLUGIN_COLUMNS.values()
            }
        )
    else:
        if not record.get("plugins"):
            record = {**record, "plugins": _choices(config)}
        row.update(flatten_result(record))
    if config.get("score") and row.get("status") == "success":
        row["score"] = row.get(str(config["score"]))
    target = config.get("target")
    if record is None and isinstance(target, list) and len(target) == 3:  # a finished job's target is its result.json's
        try:
            row.update(target_x=float(target[0]), target_y=float(target[1]), target_z=float(target[2]))
        except (TypeError, ValueError):
            pass
    row["folder"] = folder.relative_to(sweep_dir).as_posix()
    return row


def collect_summary(sweep_dir: Path) -> pd.DataFrame:
    """One row per job of a sweep folder (finished or not), sorted by job number.

    Parameters
    ----------
    sweep_dir : Path
        A Hydra multirun folder (``hydra.sweep.dir``).

    Returns
    -------
    DataFrame
        Columns :data:`LEADING_COLUMNS` where present (``label``: the overrides in which this
        job differs from the others), then every metric of result.json (units in their names:
        ``_cm``, ``_seconds``, ...), then ``folder`` (relative to ``sweep_dir``), ``git_commit``
        and ``versions``. A job folder without a complete result.json, and a planned job
        (sweep_info.json) without a folder, has status ``missing``.
    """
    sweep_dir = Path(sweep_dir)
    info = read_sweep_info(sweep_dir)
    rows = [job_row(folder, sweep_dir) for folder in job_folders(sweep_dir)]
    seen = {row["job"] for row in rows}
    for number in range(info.get("planned_jobs") or 0):
        if number not in seen:
            rows.append({"job": number, "status": MISSING, "success": False, "message": "no job folder: not started"})
    for row, label in zip(rows, _labels([row.get("overrides") or "" for row in rows])):
        row["label"] = label or f"job {row['job']}"
    table = pd.DataFrame(rows)
    if table.empty:
        table = pd.DataFrame(columns=["job", "label", "status"])
    table["git_commit"] = info["git_commit"] if "git_commit" in info else git_commit()
    table["versions"] = versions_text(info.get("versions") or package_versions())
    leading = [column for column in LEADING_COLUMNS if column in table.columns]
    trailing = [column for column in ("folder", "git_commit", "versions") if column in table.columns]
    rest = [column for column in table.columns if column not in leading and column not in trailing]
    return table[leading + rest + trailing].sort_values("job", kind="stable").reset_index(drop=True)


def write_summary(sweep_dir: Path, summary: pd.DataFrame) -> Path:
    """Write ``summary`` as ``<sweep_dir>/summary.csv`` atomically; returns its path."""
    path = Path(sweep_dir) / SUMMARY_FILE
    write_csv(path, summary)
    return path


def status_counts(summary: pd.DataFrame) -> dict[str, int]:
    """Jobs per status, e.g. ``{"success": 2, "error": 1}``, most frequent first."""
    if "status" not in summary.columns:
        return {}
    return {str(key): int(value) for key, value in summary["status"].value_counts().items()}


def _labels(overrides: Iterable[str]) -> list[str]:
    """Each job's overrides less those every job shares, space separated."""
    lists = [text.split() for text in overrides]
    present = [items for items in lists if items]
    common = set.intersection(*(set(items) for items in present)) if len(present) > 1 else set()
    return [" ".join(item for item in items if item not in common) for items in lists]


def _choices(config: dict[str, Any]) -> dict[str, Any]:
    return plugin_choices(config) if config else {}


def _job_number(num: Any, name: str) -> int:
    for value in (num, name):
        try:
            return int(value)
        except (TypeError, ValueError):
            continue
    return -1


def _read_yaml(path: Path) -> Any:
    try:
        with open(path, encoding="utf-8") as handle:
            return yaml.load(handle, Loader=_LOADER)
    except (OSError, yaml.YAMLError):
        return None
