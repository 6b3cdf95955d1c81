"""Limits on a batch's inputs, checked before anything is allocated or read.

A batch's targets come from the command line (a grid of axis ranges) or a CSV
file. A range like ``batch.x=0:1e12:1`` would otherwise ask for terabytes, and a
``batch.targets`` path naming a FIFO, a device or a folder would hang the command,
read without end or fail with a misleading message. Each limit below is a
constant with the reason for its value; an input beyond it ends the command with
one line naming the field, the size asked for and the limit. A targets file is checked by
:func:`motionpred.framework.config.input_files.require_regular_file` (regular files only, at most
:data:`MAX_TARGET_FILE_BYTES`).
"""

from __future__ import annotations

from motionpred.framework.errors import UserError

#: Targets one batch may hold (a grid's product of axis counts, or a CSV file's rows). The batch
#: keeps every target's row in memory until it writes the summary (a few kB per row as a dict,
#: 4.5 kB at 42 columns; 1.4-1.8 kB in the summary table, printed by benchmarks/bench_load.py:
#: under 1 GB at this limit), and at 0.1-0.4 s of one core per target a batch of this size is
#: already 3-11 core-hours; a larger study is several batches.
MAX_TARGETS = 100_000
#: Values one grid axis may give: a grid of one axis at the limit already holds MAX_TARGETS targets.
MAX_AXIS_VALUES = MAX_TARGETS
#: Size of a targets CSV file (bytes). Three numbers per row take 20-40 bytes, so 16 MiB holds
#: MAX_TARGETS rows with room for a few extra columns (names, notes); a bigger file is not a target list.
MAX_TARGET_FILE_BYTES = 16 * 1024 * 1024


def target_count(field: str, count: int) -> int:
    """``count`` when it is at most :data:`MAX_TARGETS`; else a :class:`UserError` naming ``field``."""
    if count > MAX_TARGETS:
        raise UserError(
            f"{field}: {count:,} targets asked for; a batch holds at most {MAX_TARGETS:,} "
            f"(split the study into several batches)"
        )
    return count
