"""The Hydra callback of a sweep: a progress line per finished job, then summary.csv and the report.

Configured in ``conf/config.yaml`` under ``hydra.callbacks``. Hydra calls
``on_multirun_start`` and ``on_multirun_end`` in the process that launches the sweep
and ``on_job_end`` in the process that ran the job (the same one with the basic
launcher; a joblib worker, a Ray actor or a SLURM task otherwise), so the planned job
count passes between them through the sweep folder's sweep_info.json and the count of
finished jobs through its ``.progress`` folder.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobReturn, JobStatus
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from motionpred.framework.config.containers import list_of
from omegaconf import DictConfig

#: The sweep folder's counter of finished jobs (see :func:`finished_count`).
PROGRESS_DIR = ".progress"


def planned_jobs(config: DictConfig) -> int | None:
    """How many jobs the sweep will launch: the grid size for the basic sweeper, ``n_trials`` for Optuna.

    None for a sweeper whose job count is not known beforehand.
    """
    sweeper = config.hydra.sweeper
    if str(sweeper.get("_target_", "")).endswith(".BasicSweeper"):
        from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

        params = sweeper.get("params") or {}
        arguments = [f"{key}={value}" for key, value in params.items()]
        arguments += list_of(config.hydra.overrides.task)
        try:
            overrides = OverridesParser.create().parse_overrides(arguments)
            return sum(len(batch) for batch in BasicSweeper.split_arguments(overrides, None))
        except Exception:  # the sweeper reports a malformed sweep itself
            return None
    trials = sweeper.get("n_trials")
    return int(trials) if isinstance(trials, int) else None


def progress_line(
    done: int, planned: int | None, number: Any, row: dict[str, Any], overrides: str, score: str | None = None
) -> str:
    """``[done/planned] job N status: key metrics (overrides)``.

    The key metrics of a finished solve are the largest hand-to-path distance at the instants
    (mm), the displacement, the solve time (s) and the ``score`` metric where one is named; an
    error's line gives its message.
    """
    head = f"[{done}/{planned if planned else '?'}] job {number} {row.get('status')}"
    if row.get("status") in ("success", "not_converged") and row.get("max_distance_cm") is not None:
        detail = (
            f"max distance {10 * row['max_distance_cm']:.4g} mm, "
            f"displacement {row.get('displacement', float('nan')):.4g} rad^2, "
            f"solve {row.get('solve_seconds', float('nan')):.3g} s"
        )
        if score and isinstance(row.get(score), (int, float)):
            detail += f", {score} {row[score]:.6g}"
    else:
        detail = str(row.get("message") or "")
    return f"{head}: {detail}" + (f"  ({overrides})" if overrides else "")


def finished_count(sweep_dir: Path) -> int:
    """Count one more finished job of the sweep; returns the new count.

    The count is the number of files in ``<sweep_dir>/.progress``: each finished job creates the
    next one, with an exclusive create, so jobs finishing at once in different processes (or on
    different machines sharing the folder) never take the same number.
    """
    folder = sweep_dir / PROGRESS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    number = len(os.listdir(folder))
    while True:
        number += 1
        try:
            os.close(os.open(folder / str(number), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            return number
        except FileExistsError:
            continue


class SweepReport(Callback):
    """Prints each finished job's line; writes summary.csv and report.html when the multirun ends.

    Hydra builds it for single runs too, which never use it: the summary's modules (pandas) are imported in the
    methods that need them, so that a single run does not wait for them before its config is checked.
    """

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from motionpred.framework.results.aggregate import write_sweep_info
        from motionpred.framework.run.run_lock import FolderRefused

        if "optuna" in str(config.hydra.sweeper.get("_target_", "")).lower() and config.get("score") is None:
            raise FolderRefused(
                "score: null, but the Optuna sweeper optimizes the metric each job returns; give score=METRIC, "
                "e.g. score=integrated_sq_jerk (a numeric metric of result.json)"
            )
        sweep_dir = Path(config.hydra.sweep.dir)
        shutil.rmtree(sweep_dir / PROGRESS_DIR, ignore_errors=True)
        write_sweep_info(sweep_dir, planned_jobs(config), list(sys.argv))

    def on_job_end(self, config: DictConfig, job_return: JobReturn, **kwargs: Any) -> None:
        hydra = HydraConfig.get()
        if hydra.mode != RunMode.MULTIRUN:
            return
        from motionpred.framework.results.aggregate import flatten_result, read_result, read_sweep_info
        from motionpred.framework.results.files import RESULT_FILE, error_record, write_json

        directory = Path(hydra.runtime.output_dir)
        record = read_result(directory)
        if record is None and job_return.status == JobStatus.FAILED:
            error = job_return._return_value
            record = error_record(f"the job crashed: {type(error).__name__}: {error}", None)
            write_json(directory / RESULT_FILE, record)
        row = flatten_result(record) if record else {"status": "missing", "message": "no result.json"}
        sweep_dir = Path(hydra.sweep.dir)
        info = read_sweep_info(sweep_dir)
        done = finished_count(sweep_dir)
        overrides = " ".join(map(str, hydra.overrides.task))
        print(
            progress_line(done, info.get("planned_jobs"), hydra.job.num, row, overrides, config.get("score")),
            flush=True,
        )

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from motionpred.framework.report.report import write_report
        from motionpred.framework.results.aggregate import collect_summary, status_counts, write_summary

        sweep_dir = Path(config.hydra.sweep.dir)
        summary = collect_summary(sweep_dir)
        summary_path = write_summary(sweep_dir, summary)
        report = write_report(sweep_dir, summary)
        counts = ", ".join(f"{count} {status}" for status, count in status_counts(summary).items())
        print(f"motionpred: sweep finished: {len(summary)} jobs ({counts}); summary: {summary_path}", flush=True)
        print(f"motionpred: report: {report}", flush=True)
