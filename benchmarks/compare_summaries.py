"""Whether two summary tables of the same targets report the same numbers (timings and provenance aside).

Compares two ``summary.csv`` files (of a batch or a sweep, e.g. from ``bench_target_overhead.py --summary``
before and after a change): the same rows and columns; every column but the ``*_seconds`` timings,
``git_commit`` and ``versions`` equal, numbers to ``--rtol`` relative (and ``--atol`` absolute, for
values near zero), text exactly. Prints each column that differs with its largest difference;
exits 1 where any does.

Run::

    python benchmarks/compare_summaries.py BEFORE.csv AFTER.csv [--rtol 1e-9] [--atol 1e-12]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

#: Columns that differ between two runs of the same numbers.
IGNORED = ("git_commit", "versions")


def differences(before: pd.DataFrame, after: pd.DataFrame, rtol: float, atol: float) -> list[str]:
    """One line per column (or shape) in which ``after`` differs from ``before``; empty where they agree."""
    if list(before.columns) != list(after.columns):
        return [f"columns differ: {sorted(set(before.columns) ^ set(after.columns)) or 'order'}"]
    if len(before) != len(after):
        return [f"row counts differ: {len(before)} and {len(after)}"]
    lines = []
    for column in before.columns:
        if column.endswith("_seconds") or column in IGNORED:
            continue
        old, new = before[column], after[column]
        if pd.api.types.is_numeric_dtype(old) and pd.api.types.is_numeric_dtype(new):
            a, b = old.to_numpy(dtype=float), new.to_numpy(dtype=float)
            same = np.isclose(a, b, rtol=rtol, atol=atol, equal_nan=True)
            if not same.all():
                worst = int(np.nanargmax(np.where(same, 0.0, np.abs(a - b))))
                lines.append(
                    f"{column}: {np.count_nonzero(~same)} rows differ, e.g. row {worst}: {a[worst]!r} -> {b[worst]!r}"
                )
        else:
            same = (old.fillna("<NA>").astype(str) == new.fillna("<NA>").astype(str)).to_numpy()
            if not same.all():
                row = int(np.flatnonzero(~same)[0])
                lines.append(
                    f"{column}: {np.count_nonzero(~same)} rows differ, e.g. row {row}: {old[row]!r} -> {new[row]!r}"
                )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--rtol", type=float, default=1e-9)
    parser.add_argument("--atol", type=float, default=1e-12)
    args = parser.parse_args()
    before, after = pd.read_csv(args.before), pd.read_csv(args.after)
    lines = differences(before, after, args.rtol, args.atol)
    compared = [c for c in before.columns if not c.endswith("_seconds") and c not in IGNORED]
    for line in lines:
        print(line)
    print(
        f"{len(before)} rows, {len(compared)} columns compared (rtol {args.rtol:g}, atol {args.atol:g}): "
        + ("all equal" if not lines else f"{len(lines)} differ")
    )
    sys.exit(1 if lines else 0)


if __name__ == "__main__":
    main()
