"""Per-joint weights given by body part: of the derivative objective terms and of the final posture."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from motionpred.framework.errors import UserError
from motionpred.framework.model import BODY_PARTS
from motionpred.framework.objective import MotionContext

#: The names a part-weight mapping may use: the body parts, ``other`` and ``default`` (parts not named).
ACCEPTED = BODY_PARTS + ("other", "default")
#: The value that takes each joint's weight from the model's discomfort weights.
MODEL = "model"

PartWeights = dict[str, float] | str | None


def checked_part_weights(field: str, weights: Mapping[str, Any] | str | None) -> PartWeights:
    """Part weights with their values as floats, None for none; UserError naming ``field`` if malformed.

    Parameters
    ----------
    field : str
        The config field, for the message (e.g. ``objective.jerk.part_weights``).
    weights : mapping of str to number, ``"model"`` or None
        Weight by body part (:data:`ACCEPTED`), ``default`` (1 unless given) for parts
        not named; ``"model"``: each joint's discomfort weight of the model (santos21:
        spine 40, clavicle 5, arm 1).
    """
    if weights is None or weights == MODEL:
        return weights
    if not isinstance(weights, Mapping):
        raise UserError(
            f"{field} must be 'model' or map body parts to weights, e.g. "
            f"{{torso: 40, clavicle: 5, default: 1}}; got {weights!r}"
        )
    checked = {}
    for part, value in weights.items():
        if part not in ACCEPTED:
            raise UserError(f"{field}: {part!r} is not a body part; accepted: {', '.join(ACCEPTED)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
            raise UserError(f"{field}.{part} must be a number >= 0; got {value!r}")
        checked[str(part)] = float(value)
    return checked


def joint_weights(weights: PartWeights, context: MotionContext) -> np.ndarray:
    """The weight of each joint, shape (n,): its part's, else ``default`` (1); all ones for None.

    ``"model"`` gives the model's discomfort weights, ``context.weights``.
    """
    return weights_by_part(weights, context.parts, context.weights, np.ones(len(context.parts)))


def weights_by_part(
    weights: PartWeights, parts: Sequence[str], model_weights: np.ndarray, unset: np.ndarray
) -> np.ndarray:
    """Each joint's weight, shape (n,), from checked part weights.

    Parameters
    ----------
    weights : dict, ``"model"`` or None
        As :func:`checked_part_weights` returns them.
    parts : sequence of n str
        Each joint's body part.
    model_weights : ndarray, shape (n,)
        The model's discomfort weights, for ``"model"``.
    unset : ndarray, shape (n,)
        The weights for None.
    """
    if weights is None:
        return np.asarray(unset, dtype=float)
    if isinstance(weights, str):  # MODEL, the one string checked_part_weights lets through
        return np.asarray(model_weights, dtype=float)
    default = weights.get("default", 1.0)
    return np.array([weights.get(part, default) for part in parts])
