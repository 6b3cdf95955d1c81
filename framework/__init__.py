"""The motionpred framework: what a plugin author imports, in one place.

A plugin subclasses one of the interfaces below, registers itself with :func:`register` and raises
:class:`UserError` for a bad config value::

    from motionpred.framework import Objective, SampleGradient, Samples, register

The names are loaded on first use, so that importing one module of the framework (the command line's
entry points do) does not import them all. Each also stays importable from its own module
(``motionpred.framework.solver.Solver``).
"""

from __future__ import annotations

import importlib
from typing import Any

#: The module (below ``motionpred.framework``) of each public name.
_MODULES = {
    "UserError": "errors",
    "register": "registry",
    "BODY_PARTS": "model",
    "KinematicModel": "model",
    "Path": "path",
    "ORDERS": "trajectory",
    "Trajectory": "trajectory",
    "TrajectoryMaps": "trajectory",
    "MotionContext": "objective",
    "Objective": "objective",
    "SampleGradient": "objective",
    "SampleHessian": "objective",
    "SampleInequalities": "objective",
    "Samples": "objective",
    "MotionProblem": "problem",
    "FEASIBILITY_SLACK": "solver",
    "Iteration": "solver",
    "IterationCallback": "solver",
    "SolveResult": "solver",
    "SolveStatus": "solver",
    "Solver": "solver",
    "SolverOutcome": "solver",
    "make_result": "solver",
}

__all__ = sorted(_MODULES)


def __getattr__(name: str) -> Any:
    """The public ``name``, imported from its module on first use (PEP 562)."""
    if name not in _MODULES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_MODULES[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names, the public ones included."""
    return sorted({*globals(), *__all__})
