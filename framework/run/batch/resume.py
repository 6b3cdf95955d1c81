"""A batch's rows as they come (``batch_rows.jsonl``), and ``batch.resume=true``: the targets already finished.

Each target's summary row is appended to ``batch_rows.jsonl`` in the batch
folder as soon as it arrives, one JSON object per line, flushed: a batch killed
at any moment (even by SIGKILL, when it writes no summary) leaves the rows of
every target it finished. A resumed batch takes the finished rows (status
``success`` or ``not_converged``, as a resumed sweep does: ``error``, ``crashed``
and ``missing`` targets are solved again) from ``summary.csv`` and this file, the
later line winning, and solves only the other targets.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
from motionpred.framework.errors import UserError
from motionpred.framework.results.aggregate import SUMMARY_FILE
from motionpred.framework.run.resume import COMPLETE_STATUSES

ROWS_FILE = "batch_rows.jsonl"
#: Targets of a resumed row and of the batch count as the same within this distance (cm).
TARGET_TOLERANCE = 1e-9


class RowJournal:
    """Appends rows to ``<directory>/batch_rows.jsonl``, one line each, flushed as written."""

    def __init__(self, directory: Path) -> None:
        Path(directory).mkdir(parents=True, exist_ok=True)
        path = Path(directory) / ROWS_FILE
        self._stream = open(path, "a", encoding="utf-8")
        if path.stat().st_size and not _ends_with_newline(path):  # a row cut short by a kill: start a new line
            self._stream.write("\n")

    def append(self, row: Mapping[str, Any]) -> None:
        self._stream.write(json.dumps(row, default=_json_number) + "\n")
        self._stream.flush()

    def close(self) -> None:
        self._stream.close()


def finished_rows(directory: Path, targets: np.ndarray) -> dict[int, dict[str, Any]]:
    """The rows of a batch folder whose targets are finished, by target index.

    Parameters
    ----------
    directory : Path
        The batch folder (``summary.csv`` and/or ``batch_rows.jsonl``; neither is fine).
    targets : ndarray, shape (N, 3)
        The batch's targets (cm): a row's ``target_x/y/z`` must be the target at its index.

    Raises
    ------
    UserError
        Where a finished row's target is not this batch's target at its index (the folder
        holds another batch).
    """
    rows: dict[int, dict[str, Any]] = {}
    summary = Path(directory) / SUMMARY_FILE
    if summary.is_file():
        table = pd.read_csv(summary, low_memory=False)
        for row in table.to_dict("records"):
            rows[int(row["job"])] = {key: value for key, value in row.items() if not _is_nan(value)}
    journal = Path(directory) / ROWS_FILE
    if journal.is_file():
        with open(journal, encoding="utf-8", errors="replace") as stream:
            for number, line in enumerate(stream, start=1):
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:  # a line cut short by a kill
                    continue
                job = row.get("job") if isinstance(row, dict) else None
                if not isinstance(job, int) or isinstance(job, bool):
                    raise UserError(
                        f"batch.resume: {journal} line {number} is not a batch row (a JSON object with an integer "
                        f"'job'): {' '.join(line.split())[:80]}; remove that line, or give another batch.dir"
                    )
                rows[job] = row
    finished = {}
    for index, row in rows.items():
        if row.get("status") not in COMPLETE_STATUSES:
            continue
        target = [row.get(f"target_{axis}") for axis in "xyz"]
        if (
            not 0 <= index < len(targets)
            or None in target
            or not np.allclose(np.asarray(target, dtype=float), targets[index], rtol=0.0, atol=TARGET_TOLERANCE)
        ):
            raise UserError(
                f"batch.resume: {directory} holds a batch of other targets (target {index}: "
                f"{target} there); give another batch.dir"
            )
        finished[index] = row
    return finished


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as stream:
        stream.seek(-1, 2)
        return stream.read(1) == b"\n"


def _is_nan(value: Any) -> bool:
    return isinstance(value, float) and math.isnan(value)


def _json_number(value: Any) -> Any:
    """numpy scalars as Python numbers (json cannot write them)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")
