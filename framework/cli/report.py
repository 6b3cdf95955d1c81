"""``motionpred-report``: summary.csv and report.html for an existing sweep folder.

Usage::

    motionpred-report SWEEP_DIR [--pdf]

For a sweep whose report was not written at its end: one run on a cluster (the
jobs finished on other machines), one interrupted, or one still running. It uses
the jobs that finished and lists the others (no complete result.json, or planned
in sweep_info.json but never started) as ``missing``. A folder that does not exist
or holds no job, and a finished job whose trajectory.csv cannot be read (empty,
truncated), print one line on stderr and exit with 2. ``--pdf`` also writes report.pdf (the setup
and the compact table, then every figure, one a page).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from motionpred.framework.cli.errors import run_command
from motionpred.framework.errors import UserError

if TYPE_CHECKING:
    import pandas as pd

PROG = "motionpred-report"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Collect a sweep folder's result.json files into summary.csv and write report.html."
    )
    parser.add_argument(
        "sweep_dir",
        type=Path,
        metavar="SWEEP_DIR",
        help="a motionpred multirun folder (hydra.sweep.dir), e.g. multirun/2026-01-31/12-00-00",
    )
    parser.add_argument(
        "--pdf", action="store_true", help="also write report.pdf: the setup and key tables, then one figure a page"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``motionpred-report``; returns the exit status (0, or 2 on a user error)."""
    return run_command(PROG, build_parser(), argv, lambda args: _run(args.sweep_dir, args.pdf))


def _run(sweep_dir: Path, pdf: bool = False) -> int:
    # Imported here so that `--help` and argument errors stay fast.
    from motionpred.framework.report.report import PDF_FILE, write_report
    from motionpred.framework.results.aggregate import (
        MISSING,
        collect_summary,
        job_folders,
        status_counts,
        write_summary,
    )

    if not sweep_dir.is_dir():
        raise UserError(f"SWEEP_DIR: {sweep_dir} is not a folder; give a multirun folder (hydra.sweep.dir)")
    if not job_folders(sweep_dir):
        raise UserError(
            f"SWEEP_DIR: {sweep_dir} holds no job folder (none with .hydra/overrides.yaml); "
            "give a multirun folder (hydra.sweep.dir)"
        )
    summary = collect_summary(sweep_dir)
    check_trajectories(sweep_dir, summary)
    summary_path = write_summary(sweep_dir, summary)
    report = write_report(sweep_dir, summary, pdf=pdf)
    counts = ", ".join(f"{count} {status}" for status, count in status_counts(summary).items())
    print(f"{PROG}: {len(summary)} jobs ({counts}); summary: {summary_path}")
    missing = summary.loc[summary["status"] == MISSING, "job"].tolist()
    if missing:
        print(f"{PROG}: unfinished jobs (no result.json): {', '.join(str(job) for job in missing)}")
    print(f"{PROG}: report: {report}" + (f"; PDF: {report.with_name(PDF_FILE)}" if pdf else ""))
    return 0


def check_trajectories(sweep_dir: Path, summary: pd.DataFrame) -> None:
    """Refuse a finished job whose trajectory.csv the report would draw but cannot read (one line naming the file)."""
    import pandas as pd
    from motionpred.framework.results.files import TRAJECTORY_FILE

    finished = summary[summary["status"].isin(["success", "not_converged"])] if "folder" in summary else summary[:0]
    for folder in finished["folder"].dropna():
        path = sweep_dir / str(folder) / TRAJECTORY_FILE
        if not path.is_file():
            continue
        try:
            columns = pd.read_csv(path, nrows=1).columns
        except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as error:
            reason = " ".join(str(error).split()) or type(error).__name__
            raise UserError(
                f"SWEEP_DIR: {path} cannot be read as a trajectory table ({reason}); run that job "
                f"again (or remove its folder)"
            ) from None
        if "t" not in columns:
            raise UserError(
                f"SWEEP_DIR: {path} has no column t; it is not a motionpred trajectory.csv; run that job "
                f"again (or remove its folder)"
            )


if __name__ == "__main__":
    sys.exit(main())
