"""Waypoint files: a point or a time span beyond what a float and the path tolerance can hold is one line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.plugins.paths.waypoints import read_waypoints


@pytest.mark.parametrize(
    "rows, message",
    [
        (
            "0,1,2,3\n1,1e308,2,3\n",
            "line 3 has a point beyond 10000 cm of the base (motionpred.framework.config.limits.MAX_POSITION_CM); "
            "give x,y,z in cm",
        ),
        ("-1e308,1,2,3\n1e308,1,2,3\n", "t spans more than a float can hold; give times in s, e.g. from 0 to 1"),
    ],
)
def test_out_of_range_waypoints_are_refused(tmp_path: Path, rows: str, message: str) -> None:
    path = tmp_path / "w.csv"
    path.write_text("t,x,y,z\n" + rows, encoding="utf-8")
    with pytest.raises(UserError) as error:
        read_waypoints(path)
    assert str(error.value) == f"path.file {str(path)!r}: {message}"


def test_waypoints_within_bounds_are_normalized(tmp_path: Path) -> None:
    path = tmp_path / "w.csv"
    path.write_text("t,x,y,z\n2,1,2,3\n4,1e4,2,3\n", encoding="utf-8")
    t, points = read_waypoints(path)
    np.testing.assert_array_equal(t, [0.0, 1.0])
    np.testing.assert_array_equal(points, [[1.0, 2.0, 3.0], [1e4, 2.0, 3.0]])
