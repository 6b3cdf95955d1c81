"""Solving a batch's targets: one target's result record, one task's summary rows.

This is what runs in a batch's workers (worker processes, Ray tasks, or the
batch's own process): the plugins are built once per worker, each target's
problem is assembled, solved and timed in turn by the same
:func:`motionpred.framework.run.pipeline.solve_config` as ``motionpred``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np
import yaml
from motionpred.framework.config.settings import Settings
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.kernel_timing import kernel_seconds
from motionpred.framework.problem import MotionProblem
from motionpred.framework.results.aggregate import flatten_result
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.results.files import error_record, result_record, summary_record, write_run
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings
from motionpred.framework.run.batch.envelope import EnvelopeSettings, posture_rows
from motionpred.framework.run.batch.warm_start import COLD, COLD_AFTER_WARM, WARM, WarmStarts, with_start
from motionpred.framework.run.pipeline import solve_config
from motionpred.framework.run.threads import limited_threads
from motionpred.framework.run_record import Plugins
from motionpred.framework.solve_strategy import SolveStrategy
from motionpred.framework.solver import SolveResult

#: Folder (inside the batch folder) of the per-target run files.
TARGETS_DIR = "targets"
#: One target of a task: its index in the batch, the target (cm) and whether it gets its run files.
Item = tuple[int, list[float], bool]


def solve_target(
    config: Mapping[str, Any],
    plugins: Plugins,
    target: Sequence[float],
    folder: Path | None = None,
    warm: WarmStarts | None = None,
) -> dict[str, Any]:
    """Solve ``config`` for one target with already built plugins; returns its record.

    The record is what ``motionpred`` writes to result.json (:func:`motionpred.framework.results.files.result_record`)
    where the target gets run files (``folder``), else the part of it a summary row reads
    (:func:`~motionpred.framework.results.files.summary_record`); plus ``target``; a :class:`UserError` (e.g. an unreachable target) gives an ``error`` record with
    its message, and so does any other exception (``internal error: ...``), so that no target
    is lost. The problem is built, solved and timed by
    :func:`~motionpred.framework.run.pipeline.solve_config`, as a run's; ``total_seconds`` counts this
    target's problem assembly and solve (the plugins are built once per worker). With ``folder``, the run's files are written there.

    With ``warm``, the solve starts from the nearest target solved before it
    (:class:`~motionpred.framework.run.batch.warm_start.WarmStarts`), and again from the cold start where
    that fails; the record's ``start`` says which start the reported solve came from
    (``cold``, ``warm``, ``cold_after_warm``) and the metric ``discarded_iterations`` the iterations of
    the attempt that was not kept (its time is in ``solve_seconds`` too). A success is added to ``warm``.
    """
    began, loaded = time.perf_counter(), kernel_seconds()
    job = {**config, "target": [float(value) for value in target]}
    try:
        settings = Settings.parse(job)
        if warm is None:
            solved, start, discarded = solve_config(job, plugins, settings, began, loaded), None, 0
        else:
            attempt = WarmSolve(warm, job["target"])
            solved = solve_config(job, plugins, settings, began, loaded, attempt)
            start, discarded = attempt.start, attempt.discarded
        metrics = compute_metrics(solved, dense_trajectory(solved), realism_settings(settings))
        if start is not None:
            metrics["discarded_iterations"] = discarded
        record = summary_record(solved, metrics, job) if folder is None else result_record(solved, metrics, job)
        if start is not None:
            record["start"] = start
        if folder is not None:
            write_run(folder, solved, metrics, job)
            write_job_config(folder, job)
    except UserError as error:
        record = error_record(str(error), job)
    except Exception as error:  # noqa: BLE001 - every target must be reported; the message says what broke
        record = error_record(f"internal error: {type(error).__name__}: {error}", job)
    record["target"] = job["target"]
    return record


class WarmSolve:
    """A batch target's :data:`~motionpred.framework.run.pipeline.Solve` with a warm start.

    The solve starts from the nearest target solved before it in ``warm``, and again from the cold start
    where that fails (:meth:`SolveStrategy.solve_warm`); afterwards :attr:`start` says which start the
    result kept came from and :attr:`discarded` the iterations of the attempt not kept. A success is
    added to ``warm``.
    """

    def __init__(self, warm: WarmStarts, target: Sequence[float]) -> None:
        self.warm = warm
        self.target = np.asarray(target, dtype=float)
        self.start = COLD
        self.discarded = 0

    def __call__(self, strategy: SolveStrategy, problem: MotionProblem) -> tuple[MotionProblem, SolveResult]:
        """Solve ``problem`` from the warm start (if any), else from its own; returns the problem solved and
        the result kept."""
        z_warm = self.warm.start(self.target, problem.maps)
        cold_problem = problem
        if z_warm is None:
            result = strategy.solve(problem)
        else:
            warm_problem = with_start(problem, z_warm)
            result, from_warm, self.discarded = strategy.solve_warm(problem, warm_problem)
            problem, self.start = (warm_problem, WARM) if from_warm else (problem, COLD_AFTER_WARM)
        if result.success:
            self.warm.add(self.target, cold_problem.maps, result.z)
        return problem, result


def write_job_config(folder: Path, config: Mapping[str, Any]) -> None:
    """``.hydra/config.yaml`` of a target's folder, as a sweep job has (the report rebuilds the model from it)."""
    text = yaml.safe_dump(config, sort_keys=False)
    write_atomic(Path(folder) / ".hydra" / "config.yaml", lambda stream: stream.write(text))


def target_row(index: int, record: Mapping[str, Any], folder: str | None = None) -> dict[str, Any]:
    """The summary row of target ``index``: ``job``, ``label``, then :func:`flatten_result` (and ``start``,
    ``folder``)."""
    target = record.get("target") or [float("nan")] * 3
    row = {"job": index, "label": f"({target[0]:g}, {target[1]:g}, {target[2]:g}) cm"}
    row.update(flatten_result(record))
    if "start" in record:
        row["start"] = record["start"]
    if folder is not None:
        row["folder"] = folder
    return row


def solve_task(
    config: Mapping[str, Any], plugins: Plugins, items: Sequence[Item], directory: str | None, warm: bool
) -> Iterator[dict[str, Any]]:
    """Solve a task's targets in their order, one summary row (:func:`target_row`) as each is solved.

    Parameters
    ----------
    config : mapping
        The batch's config (plain containers).
    plugins : Plugins
        Built from ``config``.
    items : sequence of Item
        ``(index, target (cm), with run files)``; the targets of a grid come in grid order, so
        that with ``warm`` each one starts from a neighbour.
    directory : str, optional
        The batch folder; targets with run files write them to ``targets/<index>/`` there.
    warm : bool
        Start each target from its nearest target solved before it in this task.

    BLAS and OpenMP use at most the config's ``threads`` threads meanwhile, as in a run. A reach
    envelope in ``posture`` mode (an ``envelope`` node, :mod:`motionpred.framework.run.batch.envelope`)
    scores each target's posture instead (:func:`~motionpred.framework.run.batch.envelope.posture_rows`).
    """
    envelope = EnvelopeSettings.from_config(config)
    if envelope is not None and envelope.mode == "posture":
        with limited_threads(Settings.parse(config).threads):
            yield from posture_rows(config, plugins, items)
        return
    starts = WarmStarts() if warm else None
    with limited_threads(Settings.parse(config).threads):
        for index, target, with_files in items:
            relative = f"{TARGETS_DIR}/{index}" if with_files and directory is not None else None
            folder = None if relative is None or directory is None else Path(directory) / relative
            yield target_row(index, solve_target(config, plugins, target, folder, starts), relative)
