"""Batch mode: many motions of one configuration, parallel over local cores or a Ray cluster.

A Hydra multirun starts a job (config composition, plugin instantiation, output
folder, several files) per target; for a reach study of hundreds of targets
that overhead dominates. Here the plugins are built once per worker, each
target's problem is assembled, solved and timed in turn (the same
:func:`motionpred.framework.run.pipeline.solve_config` as ``motionpred``;
:mod:`motionpred.framework.run.batch.solve`), and every target becomes one row of
``summary.csv``: the columns of a sweep's summary
(:func:`motionpred.framework.results.aggregate.flatten_result`: status, plugins,
``target_x/y/z``, every metric of result.json) with the target's index as ``job``.

Statuses, as a sweep's: ``success``, ``not_converged``; ``error`` for a target that
cannot be solved (out of reach, a failed posture prediction) with its message;
``crashed`` for a target whose worker died twice (it is retried once,
:mod:`motionpred.framework.run.batch.schedule`); ``missing`` for the targets not solved
when the batch was interrupted. The report is a sweep's
(:func:`motionpred.framework.report.report.write_report`); the first ``files`` targets also get
their run files (trajectory.csv, problem.json, result.json,
.hydra/config.yaml) under ``targets/<index>/`` for its joint and posture figures.

Targets come from a grid (:func:`grid_targets`) or a CSV file with columns
``x, y, z`` in cm (:func:`read_targets`), both bounded
(:mod:`motionpred.framework.run.batch.limits`).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import pandas as pd
from motionpred.framework.checks import non_negative_integer, one_of, positive_integer
from motionpred.framework.config.input_files import require_regular_file
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.results.aggregate import CRASHED, LEADING_COLUMNS, MISSING, SUMMARY_FILE
from motionpred.framework.results.files import plugin_choices, write_csv, write_json
from motionpred.framework.results.provenance import git_commit, package_versions, versions_text
from motionpred.framework.run.batch.envelope import EnvelopeSettings, envelope_axes
from motionpred.framework.run.batch.executors import EXECUTORS, solve_in_process, solve_in_processes, solve_on_ray
from motionpred.framework.run.batch.limits import (
    MAX_AXIS_VALUES,
    MAX_TARGET_FILE_BYTES,
    MAX_TARGETS,
    target_count,
)
from motionpred.framework.run.batch.resume import RowJournal
from motionpred.framework.run.batch.schedule import Schedule
from motionpred.framework.run.batch.solve import Item, target_row
from motionpred.framework.run.pipeline import build_plugins

BATCH_INFO_FILE = "batch_info.json"
#: A default chunk holds the targets left divided by this times the workers (:func:`task_chunks`).
CHUNKS_PER_WORKER = 8
MAX_CHUNK = 64
AXES = ("x", "y", "z")


# ------------------------------------------------------------------ targets


def axis_values(field: str, spec: Any) -> np.ndarray:
    """The values (cm) of one grid axis.

    ``spec`` is a number, a list of numbers, a comma-separated string
    (``"20,35,50"``) or an inclusive range ``"start:stop:step"`` (``"20:50:5"``
    gives 20, 25, ..., 50; the step may be negative). A range of more than
    :data:`~motionpred.framework.run.batch.limits.MAX_AXIS_VALUES` values is refused before
    anything is allocated.
    """
    try:
        if isinstance(spec, str) and ":" in spec:
            parts = [float(part) for part in spec.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if not all(math.isfinite(part) for part in parts):
                raise ValueError
            if step == 0 or (stop - start) * step < 0:
                raise UserError(
                    f"{field}: the range {spec!r} is empty; give start:stop:step with a step toward stop (cm)"
                )
            span = math.floor((stop - start) / step + 1e-9) + 1
            if span > MAX_AXIS_VALUES:
                raise UserError(
                    f"{field}: the range {spec!r} gives {span:,.0f} values; an axis gives at most "
                    f"{MAX_AXIS_VALUES:,} (and a batch holds at most {MAX_TARGETS:,} targets)"
                )
            values = start + step * np.arange(int(span))
        elif isinstance(spec, str):
            values = np.array([float(part) for part in spec.split(",") if part.strip()])
        elif isinstance(spec, (list, tuple)):
            values = np.array([float(value) for value in spec])
        elif isinstance(spec, (int, float)) and not isinstance(spec, bool):
            values = np.array([float(spec)])
        else:
            raise ValueError
    except (TypeError, ValueError, OverflowError):
        raise UserError(
            f"{field} must be a number, a list of numbers, 'a,b,c' or 'start:stop:step' (cm); got {spec!r}"
        ) from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise UserError(f"{field} must give at least one finite value (cm); got {spec!r}")
    return values


def grid_targets(x: Any, y: Any, z: Any) -> np.ndarray:
    """Every combination of the axis values (:func:`axis_values`), x slowest, z fastest; shape (N, 3) cm.

    A grid of more than :data:`~motionpred.framework.run.batch.limits.MAX_TARGETS` targets is
    refused before it is built.
    """
    axes = [axis_values(f"batch.{name}", spec) for name, spec in zip(AXES, (x, y, z))]
    target_count("batch.x/y/z (the grid)", math.prod(axis.size for axis in axes))
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def read_targets(path: str | Path) -> np.ndarray:
    """Targets from a CSV file with columns ``x, y, z`` (cm; other columns are ignored), shape (N, 3).

    The file must be a regular file of at most
    :data:`~motionpred.framework.run.batch.limits.MAX_TARGET_FILE_BYTES` bytes with at most
    :data:`~motionpred.framework.run.batch.limits.MAX_TARGETS` rows (a FIFO, a device or a
    directory is named as such).
    """
    path = require_regular_file(f"batch.targets: {path}", Path(path), MAX_TARGET_FILE_BYTES)
    try:
        table = pd.read_csv(path, nrows=MAX_TARGETS + 1)
    except (OSError, ValueError, pd.errors.ParserError) as error:
        raise UserError(f"batch.targets: cannot read {path} as CSV: {str(error).splitlines()[0]}") from None
    target_count(f"batch.targets ({path})", len(table))
    columns = {str(column).strip().lower(): column for column in table.columns}
    missing = [axis for axis in AXES if axis not in columns]
    if missing:
        raise UserError(
            f"batch.targets: {path} lacks the column(s) {', '.join(missing)}; it needs x,y,z (cm), "
            f"has {', '.join(map(str, table.columns)) or 'none'}"
        )
    values = table[[columns[axis] for axis in AXES]].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    if values.shape[0] == 0:
        raise UserError(f"batch.targets: {path} has no rows")
    bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
    if bad.size:
        raise UserError(
            f"batch.targets: {path} row {bad[0] + 2} (line, counting the header) has a missing or non-numeric x, y or z"
        )
    return values


def batch_targets(settings: Mapping[str, Any], config: Mapping[str, Any]) -> np.ndarray:
    """The targets a batch's settings name: ``targets`` ``grid`` (axes ``x``, ``y``, ``z``) or a CSV file.

    A reach envelope's config (an ``envelope`` node) gives its grid
    (:func:`motionpred.framework.run.batch.envelope.envelope_axes`) where no axis is given. A grid axis
    left out takes the values of the config's sweep (``hydra.sweeper.params`` entry
    ``grid.<axis>``, as in ``+experiment=sweep_targets``), else the config's target coordinate.
    """
    source = settings.get("targets", "grid")
    if source != "grid":
        return read_targets(str(source))
    envelope = EnvelopeSettings.from_config(config)
    if envelope is not None and all(settings.get(axis) is None for axis in AXES):
        job = {key: value for key, value in config.items() if key != "hydra"}
        axes = envelope_axes(build_plugins(job).model, envelope)
        return grid_targets(*(axis.tolist() for axis in axes))
    sweep = ((config.get("hydra") or {}).get("sweeper") or {}).get("params") or {}
    target = config.get("target")
    specs = []
    for index, axis in enumerate(AXES):
        if settings.get(axis) is not None:
            specs.append(settings[axis])
        elif sweep.get(f"grid.{axis}") is not None:
            specs.append(str(sweep[f"grid.{axis}"]))
        elif isinstance(target, (list, tuple)) and len(target) == 3:
            specs.append(target[index])
        else:
            raise UserError(f"batch.{axis}: give the grid's {axis} values (cm), e.g. batch.{axis}=20:50:10")
    return grid_targets(*specs)


# ------------------------------------------------------------------ solving


def run_batch(
    config: Mapping[str, Any],
    targets: np.ndarray,
    workers: int = 1,
    chunk: int | None = None,
    directory: Path | None = None,
    files: int = 0,
    progress: Callable[[int, int, dict[str, int], float], None] | None = None,
    executor: str = "local",
    warm_start: bool = False,
    ray_address: str | None = None,
    finished: Mapping[int, dict[str, Any]] | None = None,
) -> pd.DataFrame:
    """Solve ``config`` toward every target; one summary row per target, in the targets' order.

    Parameters
    ----------
    config : mapping
        A composed motionpred config (plain containers); its ``target`` is replaced per target.
    targets : ndarray, shape (N, 3)
        cm, base frame.
    workers : int
        Workers (1 with ``local``: solve in this process). Each builds the plugins once.
    chunk : int, optional
        Targets per task sent to a worker (default: decreasing, :func:`task_chunks`).
    directory : Path, optional
        The batch folder: each row is appended to ``batch_rows.jsonl`` there as it arrives,
        and the first ``files`` targets' run files go to ``targets/<index>/``.
    files : int
        How many targets (the first ones) get their run files.
    progress : callable, optional
        Called as ``progress(done, total, status_counts, elapsed_seconds)`` after each row.
    executor : str
        ``local`` (this process or local worker processes) or ``ray`` (Ray tasks;
        :func:`motionpred.framework.run.batch.executors.solve_on_ray`).
    warm_start : bool
        Solve each task's targets in order, each from its nearest target solved before it
        (:mod:`motionpred.framework.run.batch.warm_start`), the cold start where that fails.
    ray_address : str, optional
        With ``ray``: the cluster to connect to; None starts a local instance of ``workers`` CPUs.
    finished : mapping, optional
        Rows of targets already finished (a resumed batch), by index: kept, not solved again.

    Returns
    -------
    DataFrame
        The rows of :func:`target_row`, columns ordered as a sweep's summary. A target whose
        worker died twice has status ``crashed``; after an interrupt (SIGINT, or SIGTERM made
        KeyboardInterrupt by the command) the workers are stopped and the targets not solved
        have status ``missing``.
    """
    config = _plain(config)
    targets = np.asarray(targets, dtype=float).reshape(-1, 3)
    target_count("batch.targets", targets.shape[0])
    positive_integer("batch.workers", workers)
    if chunk is not None:
        positive_integer("batch.chunk", chunk)
    non_negative_integer("batch.files", files)
    one_of("batch.executor", executor, EXECUTORS)
    if not isinstance(warm_start, bool):
        raise UserError(f"batch.warm_start must be true or false; got {warm_start!r}")
    plugins = build_plugins(config)  # a config mistake shows here, once, before any worker starts
    count = targets.shape[0]
    rows: dict[int, dict[str, Any]] = dict(finished or {})
    items = [(index, targets[index].tolist(), index < files) for index in range(count) if index not in rows]
    workers = min(workers, max(len(items), 1))
    chunks = task_chunks(items, workers, chunk)
    where = str(directory) if directory is not None else None
    journal = RowJournal(directory) if directory is not None else None
    counts = Counter(str(row.get("status")) for row in rows.values())
    began = time.perf_counter()

    def collect(row: dict[str, Any]) -> None:
        rows[int(row["job"])] = row
        counts[str(row.get("status"))] += 1
        if journal is not None:
            journal.append(row)
        if progress is not None:
            progress(len(rows), count, dict(counts), time.perf_counter() - began)

    def crashed(item: Item, reason: str) -> dict[str, Any]:
        return target_row(
            item[0],
            {
                "status": CRASHED,
                "success": False,
                "target": item[1],
                "message": f"not solved: {reason}, twice (the target was retried once)",
                "plugins": plugin_choices(config),
            },
        )

    schedule = Schedule(chunks, collect, crashed)
    try:
        if executor == "ray":
            solve_on_ray(schedule, config, where, warm_start, workers, ray_address)
        elif workers == 1:
            solve_in_process(schedule, config, plugins, where, warm_start)
        else:
            solve_in_processes(schedule, config, where, warm_start, workers, plugins)
    except KeyboardInterrupt:
        print(
            "motionpred-batch: interrupted; the workers are stopped and the targets not solved are listed as missing",
            file=sys.stderr,
        )
    finally:
        if journal is not None:
            journal.close()
    for index in range(count):
        if index not in rows:
            rows[index] = target_row(
                index,
                {
                    "status": MISSING,
                    "success": False,
                    "target": targets[index].tolist(),
                    "message": "not solved: the batch was interrupted",
                    "plugins": plugin_choices(config),
                },
            )
    return summary_table([rows[index] for index in range(count)])


def task_chunks(items: list[Item], workers: int, chunk: int | None = None) -> list[list[Item]]:
    """The batch's tasks: ``items`` in their order, cut into chunks of ``chunk`` targets, or by default of
    decreasing size (guided scheduling).

    A default chunk holds the targets left divided by :data:`CHUNKS_PER_WORKER` times ``workers`` (at most
    :data:`MAX_CHUNK`, at least one): the first chunks are large (few messages, long runs of neighbours for
    warm starts), the last ones single targets, so that no worker is left solving a long chunk while the
    others have nothing to do.
    """
    if chunk is not None:
        return [items[start : start + chunk] for start in range(0, len(items), chunk)]
    chunks, start = [], 0
    while start < len(items):
        size = max(1, min(MAX_CHUNK, math.ceil((len(items) - start) / (CHUNKS_PER_WORKER * workers))))
        chunks.append(items[start : start + size])
        start += size
    return chunks


def summary_table(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The rows as a DataFrame in a sweep summary's column order, with ``git_commit`` and ``versions``."""
    table = pd.DataFrame(rows)
    if table.empty:
        table = pd.DataFrame(columns=["job", "label", "status"])
    table["git_commit"] = git_commit()
    table["versions"] = versions_text(package_versions())
    leading = [column for column in LEADING_COLUMNS if column in table.columns]
    trailing = [column for column in ("folder", "git_commit", "versions") if column in table.columns]
    rest = [column for column in table.columns if column not in leading and column not in trailing]
    return table[leading + rest + trailing]


def write_batch(
    directory: Path,
    summary: pd.DataFrame,
    info: Mapping[str, Any],
    report: bool = True,
    envelope: Mapping[str, Any] | None = None,
    model: KinematicModel | None = None,
) -> Path | None:
    """Write ``summary.csv`` and ``batch_info.json`` (atomically), then the report; returns the report's path.

    The report is the sweep report (report.html); for a reach envelope (``envelope``: its ``mode``
    and the shoulder ``centre``, cm) also the envelope's table and slices
    (:func:`motionpred.framework.report.envelope_plots.write_envelope`) and its isosurface page with
    ``model``'s body (:func:`motionpred.framework.report.envelope_viewer.write_envelope_page`), and in
    ``posture`` mode only those (the sweep report's figures are a motion's): the slices' path is returned then.
    """
    directory = Path(directory)
    write_csv(directory / SUMMARY_FILE, summary)
    write_json(directory / BATCH_INFO_FILE, dict(info))
    if not report:
        return None
    if envelope is not None:
        from motionpred.framework.report.envelope_plots import write_envelope
        from motionpred.framework.report.envelope_viewer import write_envelope_page

        label = f"{envelope.get('model', 'the model')} ({envelope['mode']} mode)"
        slices = write_envelope(
            directory, summary, envelope["centre"], f"Reach zones of {label} through the shoulder centre (+)"
        )[1]
        write_envelope_page(directory, summary, model, f"Reach envelope of {label}")
        if envelope["mode"] == "posture":
            return slices
    from motionpred.framework.report.report import write_report

    return write_report(directory, summary)


def _plain(config: Mapping[str, Any]) -> dict[str, Any]:
    from motionpred.framework.config.loading import plain

    return plain(config)


def default_workers() -> int:
    """The CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
