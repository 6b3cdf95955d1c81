"""The joint coordinates of a run as an OpenSim motion file (.mot): seconds, degrees, metres."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from motionpred.framework.export.run_motion import RunMotion
from motionpred.framework.results.atomic import write_atomic

#: OpenSim's lengths are in metres; the project's in centimetres.
CM_PER_METRE = 100.0


def coordinate_values(motion: RunMotion) -> np.ndarray:
    """The joint values in OpenSim's units, shape (T, n): degrees for revolute, metres for prismatic joints."""
    return np.where(motion.prismatic, motion.q / CM_PER_METRE, np.degrees(motion.q))


def write_mot(path: Path, motion: RunMotion) -> None:
    """Write the motion as a .mot file: a ``time`` column (s) and one column per joint, named after it
    (the coordinate names of :func:`~motionpred.framework.export.opensim_model.write_osim`), with the
    header ``inDegrees=yes`` (rotations in degrees; translations in metres)."""
    values = coordinate_values(motion)
    lines = [
        motion.label,
        "version=1",
        f"nRows={values.shape[0]}",
        f"nColumns={values.shape[1] + 1}",
        "inDegrees=yes",
        "endheader",
        "\t".join(["time", *motion.joint_names]),
    ]
    lines += ["\t".join(repr(float(x)) for x in (time, *row)) for time, row in zip(motion.times, values)]
    write_atomic(path, lambda stream: stream.write("\n".join(lines) + "\n"))
