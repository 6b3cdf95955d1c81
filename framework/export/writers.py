"""The export formats, the check of a list of them, and the writing of their files into a run folder."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from motionpred.framework.errors import UserError
from motionpred.framework.export.run_motion import RunMotion, load_run_motion

#: The format name that stands for every format.
ALL = "all"
#: What installs the optional libraries.
EXTRA = "pip install 'motionpred[export]'"


@dataclass(frozen=True)
class ExportFile:
    """One file of an export: its name in the run folder, the module of this package whose function
    ``writer(path, motion)`` writes it (imported when it does), and the Python package that function
    needs (None: none beyond the project's own)."""

    name: str
    module: str
    writer: str
    package: str | None = None

    def write(self, path: Path, motion: RunMotion) -> None:
        """Write the file to ``path``."""
        getattr(importlib.import_module(f"{__package__}.{self.module}"), self.writer)(path, motion)


_TRC = ExportFile("markers.trc", "trc", "write_trc")
#: Each format's files: OpenSim's model, motion and markers; the markers alone; BVH; C3D.
FORMATS: dict[str, tuple[ExportFile, ...]] = {
    "osim": (
        ExportFile("model.osim", "opensim_model", "write_osim", "opensim"),
        ExportFile("motion.mot", "mot", "write_mot"),
        _TRC,
    ),
    "trc": (_TRC,),
    "bvh": (ExportFile("motion.bvh", "bvh", "write_bvh"),),
    "c3d": (ExportFile("markers.c3d", "c3d", "write_c3d", "ezc3d"),),
}


def checked_formats(field: str, value: Any) -> list[str]:
    """The formats a setting names, in the order of :data:`FORMATS`, once each.

    Parameters
    ----------
    field : str
        The setting's name for the error message (``export``, ``--format``).
    value : str or list of str
        Format names (``osim``, ``bvh``, ``c3d``, ``trc``) or ``all``; empty: none.

    Raises
    ------
    UserError
        For a name that is not a format, or a format whose library is not installed.
    """
    names = [value] if isinstance(value, str) else value
    if names is None:
        names = []
    accepted = f"{', '.join(FORMATS)} or {ALL}"
    if not isinstance(names, (list, tuple)) or not all(isinstance(name, str) for name in names):
        raise UserError(f"{field}: give a list of formats ({accepted}); got {value!r}")
    unknown = [name for name in names if name != ALL and name not in FORMATS]
    if unknown:
        raise UserError(f"{field}: unknown format {unknown[0]!r}; accepted: {accepted}")
    chosen = [name for name in FORMATS if name in names or ALL in names]
    for name in chosen:
        for file in FORMATS[name]:
            if file.package is not None and importlib.util.find_spec(file.package) is None:
                raise UserError(
                    f"{field}: the {name} export needs the Python package {file.package}, which is not "
                    f"installed; {EXTRA}"
                )
    return chosen


def write_exports(folder: Path, motion: RunMotion, formats: list[str]) -> list[Path]:
    """Write the files of ``formats`` (checked by :func:`checked_formats`) into ``folder``; returns their paths."""
    folder = Path(folder)
    files = {file.name: file for name in formats for file in FORMATS[name]}
    written = []
    for name, file in files.items():
        file.write(folder / name, motion)
        written.append(folder / name)
    return written


def export_run(folder: Path, formats: list[str]) -> list[Path]:
    """Write the files of ``formats`` for the run in ``folder`` (:func:`load_run_motion`); returns their paths."""
    return write_exports(folder, load_run_motion(folder), formats)
