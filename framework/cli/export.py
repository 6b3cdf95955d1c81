"""``motionpred-export``: a finished run's motion in the formats of OpenSim, Blender and Mokka.

Usage::

    motionpred-export RUN [--format osim|bvh|c3d|trc|all ...]

Writes into the run folder ``RUN`` (hydra.run.dir, or one job of a multirun): ``osim``
model.osim, motion.mot and markers.trc (OpenSim); ``trc`` markers.trc alone; ``bvh`` motion.bvh;
``c3d`` markers.c3d; ``all`` (the default) every one. A folder that is not a finished run, an
unknown format, or a format whose library is missing (``pip install 'motionpred[export]'``)
print one line on stderr and exit with 2.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from motionpred.framework.cli.errors import run_command

PROG = "motionpred-export"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description=(
            "Write a finished run's motion as an OpenSim model and motion (model.osim, motion.mot, "
            "markers.trc), a BVH file (motion.bvh) or C3D markers (markers.c3d), into its folder."
        ),
    )
    parser.add_argument("run", type=Path, metavar="RUN", help="a motionpred run folder (hydra.run.dir)")
    parser.add_argument(
        "--format",
        action="append",
        metavar="FORMAT",
        help="osim, bvh, c3d, trc or all (the default); repeat it or separate formats by commas",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``motionpred-export``; returns the exit status (0, or 2 on a user error)."""
    return run_command(
        PROG,
        build_parser(),
        argv,
        lambda args: _run(args.run, [name.strip() for value in (args.format or ["all"]) for name in value.split(",")]),
    )


def _run(folder: Path, names: list[str]) -> int:
    # Imported here so that `--help` and argument errors stay fast.
    from motionpred.framework.export.writers import checked_formats, export_run

    formats = checked_formats("--format", names)
    began = time.perf_counter()
    written = export_run(folder, formats)
    seconds = time.perf_counter() - began
    print(f"{PROG}: wrote {', '.join(path.name for path in written)} into {folder} ({seconds:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
