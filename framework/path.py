"""The hand path interface: where the hand must be at each normalized instant."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from motionpred.framework.kinematics.hand_orientation import HandOrientation


class Path(ABC):
    """A Cartesian path for the hand, t in [0, 1]."""

    plugin_name: str
    #: False for paths that ignore the start and target they are given (e.g. read from a file).
    uses_endpoints: bool = True
    #: The hand's orientation at the end (the final posture's prediction holds it), or None: free.
    orientation: "HandOrientation | None" = None

    @abstractmethod
    def points(self, start: np.ndarray, target: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Path points at the instants.

        Parameters
        ----------
        start : ndarray, shape (3,)
            Hand position at the initial posture, cm.
        target : ndarray, shape (3,)
            Target point, cm.
        times : ndarray, shape (T,)
            Normalized instants in [0, 1].

        Returns
        -------
        ndarray, shape (T, 3)
            Points in cm.
        """

    def constrained(self, times: np.ndarray) -> np.ndarray:
        """Which instants hold the hand within eps of its path point, shape (T,) bool, for ``times`` (T,).

        Every instant by default (the path is a constraint); a path that leaves the way
        to the objectives (``free``) constrains its ends only, and its points between
        them are a reference, not a constraint.
        """
        return np.ones(len(times), dtype=bool)

    def end_points(self, start: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The first and last point of the path (where the end postures are predicted), each (3,) cm."""
        ends = self.points(start, target, np.array([0.0, 1.0]))
        return ends[0], ends[1]
