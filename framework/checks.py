"""Checks of config values that end a run with one clear line (:class:`UserError`) when they fail."""

from __future__ import annotations

from typing import Any, Collection

import numpy as np
from motionpred.framework.errors import UserError


def vector3(field: str, value: Any, unit: str | None = "cm") -> np.ndarray:
    """Three finite numbers from a config field, shape (3,); ``unit`` is named in the message."""
    units = f" ({unit})" if unit else ""
    try:
        vector = np.array([float(v) for v in value])
    except (TypeError, ValueError):
        raise UserError(f"{field} must be 3 numbers{units}; got {value!r}") from None
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise UserError(f"{field} must be 3 finite numbers{units}; got {list(value)!r}")
    return vector


def positive(field: str, value: Any) -> float:
    """A finite number > 0 from a config field."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
        raise UserError(f"{field} must be a number > 0; got {value!r}")
    return float(value)


def positive_integer(field: str, value: Any) -> int:
    """An integer >= 1 from a config field."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise UserError(f"{field} must be an integer >= 1; got {value!r}")
    return value


def non_negative_integer(field: str, value: Any) -> int:
    """An integer >= 0 from a config field."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise UserError(f"{field} must be an integer >= 0; got {value!r}")
    return value


def one_of(field: str, value: Any, accepted: Collection[str]) -> str:
    """A value that must be one of ``accepted``."""
    if value not in accepted:
        raise UserError(f"{field} {value!r} is not known; accepted: {', '.join(accepted)}")
    return value


def open_fraction(field: str, value: Any) -> float:
    """A number strictly between 0 and 1 from a config field."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
        raise UserError(f"{field} must be a number between 0 and 1 (exclusive); got {value!r}")
    return float(value)
