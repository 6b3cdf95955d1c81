"""``resume=true``: skip a job whose output folder already holds its complete result.

A result counts as complete when ``result.json`` is valid JSON with status
``success`` or ``not_converged`` (a run that finished; ``error`` runs are
tried again) and was made from the same config: result.json keeps a digest
of the config (:func:`~motionpred.framework.results.provenance.config_digest`), so a folder reused by a different
sweep (job numbers are positions in the sweep, not configs) is run again
rather than silently taken for the new job's result.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

from motionpred.framework.results.provenance import config_digest

#: The statuses of a finished run.
COMPLETE_STATUSES = ("success", "not_converged")
#: The reason :func:`completed` gives for a folder without result.json.
NO_RESULT = "no result.json yet"


def completed(result_file: Path, config: Mapping[str, Any]) -> tuple[dict[str, Any] | None, str]:
    """The record in ``result_file`` if it is the complete result of ``config``, else None and why not.

    Returns
    -------
    (dict or None, str)
        ``(record, "")`` for a complete result of this config; otherwise None and
        the reason (no file, not valid JSON, its status, another config).
    """
    try:
        record = json.loads(Path(result_file).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, NO_RESULT
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        return None, f"its result.json is unreadable ({type(error).__name__})"
    if not isinstance(record, dict) or record.get("status") not in COMPLETE_STATUSES:
        status = record.get("status") if isinstance(record, dict) else None
        return None, f"its result.json has status {status!r}"
    if record.get("config_digest") != config_digest(config):
        return None, "its result.json was made from another config"
    return record, ""
