"""The virtual markers of a run as a .trc file (OpenSim's marker format): metres, Y up."""

from __future__ import annotations

from pathlib import Path

from motionpred.framework.export.axes import Y_UP
from motionpred.framework.export.markers import virtual_markers
from motionpred.framework.export.mot import CM_PER_METRE
from motionpred.framework.export.run_motion import RunMotion
from motionpred.framework.results.atomic import write_atomic


def write_trc(path: Path, motion: RunMotion) -> None:
    """Write the virtual markers (:func:`~motionpred.framework.export.markers.virtual_markers`) as a .trc
    file: ``Frame#``, ``Time`` (s) and X, Y, Z of each marker in metres, in OpenSim's ground frame
    (X forward, Y up, Z to the right), at the run's frame rate."""
    labels, positions = virtual_markers(motion)
    turned = positions @ Y_UP.T / CM_PER_METRE
    count = len(motion.times)
    rate = f"{motion.rate:.17g}"
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{Path(path).name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        "\t".join([rate, rate, str(count), str(len(labels)), "m", rate, "1", str(count)]),
        "\t".join(["Frame#", "Time", *(f"{label}\t\t" for label in labels)]).rstrip("\t"),
        "\t".join(["", "", *(f"X{k}\tY{k}\tZ{k}" for k in range(1, len(labels) + 1))]),
        "",
    ]
    for frame, (time, row) in enumerate(zip(motion.times, turned.reshape(count, -1)), start=1):
        lines.append("\t".join([str(frame), repr(float(time)), *(repr(float(x)) for x in row)]))
    write_atomic(path, lambda stream: stream.write("\n".join(lines) + "\n"))
