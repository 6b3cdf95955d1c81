"""A hand path read from a user CSV file of waypoints."""

from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np
from motionpred.framework.checks import one_of
from motionpred.framework.config.input_files import require_regular_file
from motionpred.framework.config.limits import MAX_POSITION_CM, MAX_WAYPOINT_FILE_BYTES
from motionpred.framework.errors import UserError
from motionpred.framework.path import Path
from motionpred.framework.registry import register

COLUMNS = ("t", "x", "y", "z")
INTERPOLATIONS = ("linear", "pchip", "cubic")


@register("path", "waypoints")
class WaypointsPath(Path):
    """Waypoints ``t,x,y,z`` (t in any unit, increasing; x, y, z in cm), interpolated at the instants.

    The file's times are mapped onto [0, 1] (first row at 0, last at 1). The
    start and target of the run are ignored: the file is the path.

    Parameters
    ----------
    file : str
        Path of the CSV file, with a header row naming the columns t, x, y, z.
    interpolation : str
        ``"pchip"`` (default: shape preserving, no overshoot), ``"linear"`` or ``"cubic"``.
    """

    uses_endpoints = False

    def __init__(self, file: str, interpolation: str = "pchip") -> None:
        self.interpolation = one_of("path.interpolation", interpolation, INTERPOLATIONS)
        self.file = FilePath(str(file)).expanduser()
        self.t, self.xyz = read_waypoints(self.file)

    def points(self, start: np.ndarray, target: np.ndarray, times: np.ndarray) -> np.ndarray:
        if self.interpolation == "linear":
            return np.stack([np.interp(times, self.t, self.xyz[:, k]) for k in range(3)], axis=1)
        if self.t.shape[0] == 2:
            return self.xyz[0] + times[:, None] * (self.xyz[1] - self.xyz[0])
        from scipy.interpolate import CubicSpline, PchipInterpolator

        method = PchipInterpolator if self.interpolation == "pchip" else CubicSpline
        return method(self.t, self.xyz, axis=0)(times)


def read_waypoints(file: FilePath) -> tuple[np.ndarray, np.ndarray]:
    """Normalized times (K,) in [0, 1] and points (K, 3) cm from a waypoint CSV; bad files raise UserError."""
    import pandas as pd

    where = f"path.file {str(file)!r}"
    require_regular_file(where, file, MAX_WAYPOINT_FILE_BYTES, "give a CSV file with columns t,x,y,z (cm)")
    try:
        table = pd.read_csv(file, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise UserError(f"{where} is not a readable CSV file: {str(error).splitlines()[0]}") from None
    table.columns = [str(name).strip().lower() for name in table.columns]
    missing = [name for name in COLUMNS if name not in table.columns]
    if missing:
        raise UserError(f"{where} lacks column(s) {', '.join(missing)}; the header must name t,x,y,z")
    values = table[list(COLUMNS)].apply(pd.to_numeric, errors="coerce")
    bad = values.isna().any(axis=1).to_numpy()
    if bad.any():
        row = int(np.argmax(bad)) + 2
        raise UserError(f"{where}: line {row} has a missing, non-numeric or NaN value; every t,x,y,z must be a number")
    data = values.to_numpy(dtype=float)
    if not np.all(np.isfinite(data)):
        raise UserError(f"{where}: values must be finite numbers")
    if data.shape[0] < 2:
        raise UserError(f"{where} has {data.shape[0]} waypoint(s); at least 2 are needed")
    t = data[:, 0]
    if np.any(np.diff(t) <= 0):
        row = int(np.argmax(np.diff(t) <= 0)) + 3
        raise UserError(f"{where}: t must increase strictly from row to row; line {row} does not")
    points = data[:, 1:]
    far = np.abs(points) > MAX_POSITION_CM
    if far.any():
        row = int(np.argmax(far.any(axis=1))) + 2
        raise UserError(
            f"{where}: line {row} has a point beyond {MAX_POSITION_CM:g} cm of the base "
            f"(motionpred.framework.config.limits.MAX_POSITION_CM); give x,y,z in cm"
        )
    if not np.isfinite(t[-1] - t[0]):
        raise UserError(f"{where}: t spans more than a float can hold; give times in s, e.g. from 0 to 1")
    return (t - t[0]) / (t[-1] - t[0]), points
