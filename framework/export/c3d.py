"""The virtual markers of a run as a C3D file (Mokka, Visual3D, Vicon Nexus), written with ezc3d:
millimetres, the project's base frame (x forward, y left, z up)."""

from __future__ import annotations

import secrets
from pathlib import Path

import numpy as np
from motionpred.framework.export.markers import virtual_markers
from motionpred.framework.export.run_motion import RunMotion

#: C3D point coordinates are in millimetres; the project's in centimetres.
MM_PER_CM = 10.0


def write_c3d(path: Path, motion: RunMotion) -> None:
    """Write the virtual markers (:func:`~motionpred.framework.export.markers.virtual_markers`) as a C3D
    file: POINT:RATE the run's frame rate (Hz), POINT:LABELS the marker names, POINT:UNITS ``mm``."""
    import ezc3d

    labels, positions = virtual_markers(motion)
    points = np.ones((4, len(labels), len(motion.times)))
    points[:3] = MM_PER_CM * positions.transpose(2, 1, 0)
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [motion.rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = labels
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c3d["data"]["points"] = points
    path = Path(path)
    temporary = path.parent / f".{path.stem}.{secrets.token_hex(6)}.tmp{path.suffix}"
    try:
        c3d.write(str(temporary))
        temporary.replace(path)
    finally:
        temporary.unlink(missing_ok=True)
