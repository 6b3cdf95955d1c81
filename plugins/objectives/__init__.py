"""Objective plugins."""

from motionpred.plugins.objectives import (  # noqa: F401
    clearance,
    derivative_energy,
    discomfort,
    displacement,
    effort,
    hand_jerk,
    inconsistency,
    noncontinuity,
    path_penalty,
    torque,
)
