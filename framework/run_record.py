"""The record of a solved run: the plugins a config selects, the problem and the solver's result.

This module imports nothing at run time, so that the run flow (:mod:`motionpred.framework.run`), the
results (:mod:`motionpred.framework.results`) and the report (:mod:`motionpred.framework.report`) can
all use it without importing one another.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from motionpred.framework.model import KinematicModel
    from motionpred.framework.objective import Objective
    from motionpred.framework.path import Path
    from motionpred.framework.problem import MotionProblem
    from motionpred.framework.solver import Solver, SolveResult
    from motionpred.framework.trajectory import Trajectory


@dataclass
class Plugins:
    """The plugins a config selects."""

    model: KinematicModel
    path: Path
    trajectory: Trajectory
    objectives: list[Objective]
    solver: Solver


@dataclass
class Run:
    """A solved run: the problem, the plugins, the solver's result and the target (3,) cm."""

    plugins: Plugins
    problem: MotionProblem
    result: SolveResult
    target: np.ndarray
