"""A free hand path: the hand starts at rest, ends at rest on the target, and the objectives choose the way."""

from __future__ import annotations

import numpy as np
from motionpred.framework.registry import register
from motionpred.plugins.paths.minimum_jerk import MinimumJerkPath


@register("path", "free")
class FreePath(MinimumJerkPath):
    """Only the ends are constraints: the hand at its start and within eps of the target at the end, at rest.

    The end postures are the start posture and the posture predicted at the target, and
    the trajectory must hold the joints still at both ends (``zero_end_velocity``), so the
    hand reaches the target within eps at the end with zero velocity; between the ends no
    instant is held to a point, and the objectives (``hand_jerk``, ``jerk``, ...) shape the
    path. The points it gives between the ends, Flash & Hogan's minimum-jerk straight line,
    are a reference: the distance columns of trajectory.csv and the plots measure the hand
    against it, and no constraint does.
    """

    def constrained(self, times: np.ndarray) -> np.ndarray:
        times = np.asarray(times, dtype=float)
        return (times == times[0]) | (times == times[-1])
