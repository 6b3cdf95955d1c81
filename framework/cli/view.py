"""``motionpred-view``: open a run's or a sweep's interactive viewer in the web browser.

Usage::

    motionpred-view RUN_OR_SWEEP [--no-open]

For a run folder (one holding ``viewer.html``, written by a run with
``plots=true``) it opens that page. For a sweep folder (job folders below it
holding their own ``viewer.html``) it first writes the sweep's ``viewer.html``,
one page that switches between the jobs or overlays several. A folder that is neither prints one
line on stderr and exits with 2.
"""

from __future__ import annotations

import argparse
import sys
import webbrowser
from pathlib import Path
from typing import Sequence

from motionpred.framework.cli.errors import run_command
from motionpred.framework.errors import UserError

PROG = "motionpred-view"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Open the interactive 3-D viewer (viewer.html) of a run folder, or write and open one that "
        "switches between the jobs of a sweep folder (or overlays several).",
    )
    parser.add_argument(
        "folder", type=Path, metavar="RUN_OR_SWEEP", help="a run folder (hydra.run.dir) or a multirun folder"
    )
    parser.add_argument("--no-open", action="store_true", help="write the page and print its path; open no browser")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``motionpred-view``; returns the exit status (0, or 2 on a user error)."""
    return run_command(PROG, build_parser(), argv, _show)


def _show(args: argparse.Namespace) -> int:
    """Write (for a sweep) and open the page of ``args.folder``, printing its path."""
    page = viewer_page(args.folder)
    print(f"{PROG}: {page}")
    shown = _jobs_left_out(args.folder)
    if shown:
        print(f"{PROG}: the page holds the first {shown[0]} of the sweep's {shown[1]} jobs with a viewer")
    if not args.no_open and not webbrowser.open(page.resolve().as_uri()):
        print(f"{PROG}: no web browser found; open the file above in one")
    return 0


def viewer_page(folder: Path) -> Path:
    """The page to open for ``folder``: a run's own ``viewer.html``, or a sweep's, written now."""
    from motionpred.framework.report.viewer import VIEWER_FILE, write_sweep_viewer
    from motionpred.framework.results.aggregate import job_folders

    if not folder.is_dir():
        raise UserError(f"RUN_OR_SWEEP: {folder} is not a folder; give a run folder or a multirun folder")
    if (folder / VIEWER_FILE).is_file() and not job_folders(folder):
        return folder / VIEWER_FILE
    return write_sweep_viewer(folder)


def _jobs_left_out(folder: Path) -> tuple[int, int] | None:
    """(jobs on the page, jobs with a viewer) for a sweep with more than the page holds, else None."""
    from motionpred.framework.report.viewer import MAX_SWEEP_JOBS, sweep_viewer_jobs

    count = len(sweep_viewer_jobs(folder))
    return (MAX_SWEEP_JOBS, count) if count > MAX_SWEEP_JOBS else None


if __name__ == "__main__":
    sys.exit(main())
