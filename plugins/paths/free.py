"""A free hand path: the hand starts at rest, ends at rest on the target, and the objectives choose the way."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from motionpred.framework.checks import vector3
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.hand_orientation import parse_orientation
from motionpred.framework.registry import register
from motionpred.plugins.paths.minimum_jerk import MinimumJerkPath

#: How near (normalized time) a via point's time must lie to an instant.
INSTANT_TOLERANCE = 1e-9


@register("path", "free")
class FreePath(MinimumJerkPath):
    """Only the ends (and any via points) are constraints: elsewhere the objectives shape the path.

    The end postures are the start posture and the posture predicted at the target, and
    the trajectory must hold the joints still at both ends (``zero_end_velocity``), so the
    hand reaches the target within eps at the end with zero velocity. A via point holds the
    hand within eps of a point at one instant. Between these no instant is held to a point;
    the points the path gives there are a reference: Flash & Hogan's minimum-jerk timing
    ``s(t) = 10 t^3 - 15 t^4 + 6 t^5`` along the straight segments from the start through
    the via points to the target (each reached at its own ``s(t_k)``). The distance columns
    of trajectory.csv and the plots measure the hand against it, and no constraint does.

    Parameters
    ----------
    via : sequence of mappings, optional
        Via points, each ``{t: time in (0, 1), point: [x, y, z]}`` (cm), in increasing time;
        each time must be one of the instants (``k / (n_time - 1)``).
    orientation : mapping, optional
        ``{axis: fingers|palm|grasp, direction: [x, y, z], tolerance_deg: d}``: at the end the hand
        axis lies within d deg of the direction (base frame), a constraint of the final posture's
        prediction (:mod:`motionpred.framework.kinematics.hand_orientation`); null: free.
    """

    def __init__(self, via: Sequence[Mapping[str, Any]] = (), orientation: Mapping[str, Any] | None = None) -> None:
        self.via_times, self.via_points = _parse_via(via)
        self.orientation = parse_orientation(orientation)

    def constrained(self, times: np.ndarray) -> np.ndarray:
        times = np.asarray(times, dtype=float)
        mask = (times == times[0]) | (times == times[-1])
        for index, at in enumerate(self.via_times):
            nearest = int(np.argmin(np.abs(times - at)))
            if abs(times[nearest] - at) > INSTANT_TOLERANCE:
                raise UserError(
                    f"path.via[{index}].t = {at:g} is not one of the {len(times)} instants (k / {len(times) - 1}); "
                    f"choose such a time or change n_time"
                )
            mask[nearest] = True
        return mask

    def points(self, start: np.ndarray, target: np.ndarray, times: np.ndarray) -> np.ndarray:
        if not self.via_times.size:
            return super().points(start, target, times)
        knots = np.concatenate([[0.0], self.via_times, [1.0]])
        progress = 10 * knots**3 - 15 * knots**4 + 6 * knots**5
        corners = np.vstack([start, self.via_points, target])
        s = 10 * times**3 - 15 * times**4 + 6 * times**5
        return np.column_stack([np.interp(s, progress, corners[:, axis]) for axis in range(3)])


def _parse_via(via: Any) -> tuple[np.ndarray, np.ndarray]:
    """The via points' times (k,) and points (k, 3) cm, checked."""
    if isinstance(via, (str, bytes, Mapping)) or not isinstance(via, Sequence):
        raise UserError(f"path.via must be a list of {{t: time, point: [x, y, z]}} entries; got {via!r}")
    times: list[float] = []
    points: list[np.ndarray] = []
    for index, entry in enumerate(via):
        if not isinstance(entry, Mapping) or set(entry) != {"t", "point"}:
            raise UserError(f"path.via[{index}] must be a mapping with fields t and point; got {entry!r}")
        try:
            at = float(entry["t"])
        except (TypeError, ValueError):
            raise UserError(f"path.via[{index}].t must be a number in (0, 1); got {entry['t']!r}") from None
        if not 0.0 < at < 1.0 or (times and at <= times[-1]):
            raise UserError(f"path.via[{index}].t must lie in (0, 1), after the previous via time; got {entry['t']!r}")
        times.append(at)
        points.append(vector3(f"path.via[{index}].point", entry["point"]))
    return np.array(times), np.array(points).reshape(-1, 3)
