"""The old solver names ``sqp`` and ``penalty`` (a formulation, with the algorithm in ``library``): each reports
the solver plugin that replaced it, in one line."""

from __future__ import annotations

from typing import Any

from motionpred.framework.errors import UserError
from motionpred.framework.registry import register
from motionpred.framework.solver import Solver

#: (old solver, its library) -> the solver plugin of that algorithm; library None is the old default.
REPLACEMENTS: dict[tuple[str, str | None], str] = {
    ("sqp", None): "interior_point",
    ("sqp", "interior_point"): "interior_point",
    ("sqp", "gauss_newton"): "gauss_newton_sqp",
    ("sqp", "ipopt"): "ipopt",
    ("sqp", "nlopt"): "nlopt_slsqp",
    ("sqp", "scipy"): "scipy_slsqp",
    ("penalty", None): "levenberg_marquardt",
    ("penalty", "gauss_newton"): "levenberg_marquardt",
    ("penalty", "scipy"): "scipy_lbfgsb",
    ("penalty", "nlopt"): "nlopt_lbfgs",
}


def replaced(old: str, library: Any) -> UserError:
    """The error for ``solver=<old>`` with ``solver.library=<library>``: the solver to write instead."""
    choices = {key: new for (name, key), new in REPLACEMENTS.items() if name == old and key is not None}
    if library is not None and library not in choices:
        return UserError(f"solver.library {library!r} is not known; accepted: {', '.join(choices)}")
    new = REPLACEMENTS[(old, library)]
    spelled = f"solver={old}" + (f" solver.library={library}" if library is not None else "")
    moved = "; retries, retry_scale, fallback, path_fit, objective_scales moved to strategy.*" if old == "sqp" else ""
    return UserError(
        f"{spelled} is now solver={new} (one solver per algorithm: "
        + ", ".join(f"library {key} -> {value}" for key, value in choices.items())
        + f"{moved}); see docs/solvers.md"
    )


@register("solver", "sqp")
class RenamedSQP(Solver):
    """``solver=sqp``: replaced by one solver per algorithm; building it raises the one-line :class:`UserError`
    that names the replacement."""

    def __init__(self, library: str | None = None, **old_fields: Any) -> None:
        raise replaced("sqp", library)

    def solve(self, problem: Any, z0: Any = None, callback: Any = None) -> Any:  # pragma: no cover - never built
        raise NotImplementedError


@register("solver", "penalty")
class RenamedPenalty(Solver):
    """``solver=penalty``: replaced by one solver per algorithm of the penalty formulation; building it raises
    the one-line :class:`UserError` that names the replacement."""

    def __init__(self, library: str | None = None, **old_fields: Any) -> None:
        raise replaced("penalty", library)

    def solve(self, problem: Any, z0: Any = None, callback: Any = None) -> Any:  # pragma: no cover - never built
        raise NotImplementedError
