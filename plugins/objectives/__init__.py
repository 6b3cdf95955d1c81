"""Objective plugins."""

from motionpred.plugins.objectives import (  # noqa: F401
    derivative_energy,
    discomfort,
    displacement,
    effort,
    inconsistency,
    noncontinuity,
    path_penalty,
    torque,
)
