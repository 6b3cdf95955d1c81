"""Warm starts for reach studies: each target starts from the solution of its nearest solved neighbour.

Targets of a grid lie a few centimetres apart, and so do their optimal motions.
The neighbour's solution is carried over as its deviation from its own initial
guess: every parameterization's initial guess ``maps.z0`` follows the end
postures (for B-splines, the coefficients on the straight line between them),
so ``z0_new + (z_neighbour - z0_neighbour)`` keeps the neighbour's shape of the
motion and moves its ends to the new target's (re-predicted) end postures. The
start is clipped to the new problem's bounds. Where the solve from it fails, the
batch solves again from the cold start (:func:`motionpred.framework.run.batch.solve.solve_target`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from motionpred.framework.problem import MotionProblem
from motionpred.framework.trajectory import TrajectoryMaps

#: The ``start`` column of a batch row: which start the reported solve came from.
COLD, WARM, COLD_AFTER_WARM = "cold", "warm", "cold_after_warm"


@dataclass
class WarmStarts:
    """The solved targets of one batch task and the warm start each new target takes from them.

    Attributes
    ----------
    targets : list of ndarray, shape (3,)
        The solved targets (cm), in the order solved.
    deviations : list of ndarray, shape (N,)
        Each one's solution less its initial guess, ``z - z0``.
    """

    targets: list[np.ndarray] = field(default_factory=list)
    deviations: list[np.ndarray] = field(default_factory=list)

    def add(self, target: np.ndarray, maps: TrajectoryMaps, z: np.ndarray) -> None:
        """Record a successfully solved target (cm), its problem's maps and its solution z (N,)."""
        self.targets.append(np.asarray(target, dtype=float))
        self.deviations.append(np.asarray(z, dtype=float) - maps.z0)

    def start(self, target: np.ndarray, maps: TrajectoryMaps) -> np.ndarray | None:
        """The warm start (N,) for ``target`` (cm) from its nearest solved target, or None where none is solved."""
        if not self.targets:
            return None
        distances = np.linalg.norm(np.asarray(self.targets) - np.asarray(target, dtype=float), axis=1)
        deviation = self.deviations[int(np.argmin(distances))]
        if deviation.shape != maps.z0.shape:
            return None
        return np.clip(maps.z0 + deviation, maps.lower, maps.upper)


def with_start(problem: MotionProblem, z0: np.ndarray) -> MotionProblem:
    """The same problem with initial guess ``z0`` (N,): solvers and restarts start from ``maps.z0``."""
    return replace(problem, maps=replace(problem.maps, z0=np.asarray(z0, dtype=float)))
