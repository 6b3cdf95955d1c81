"""What the hand carries: a mass held in the hand and an external force at the hand."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from motionpred.framework.checks import vector3
from motionpred.framework.errors import UserError

#: The heaviest load accepted in one hand, kg.
MAX_LOAD_KG = 50.0


@dataclass(frozen=True)
class Load:
    """A load in the hand.

    Attributes
    ----------
    mass_kg : float
        A point mass held at the grip (a DH model's: the hand's centre of mass; a URDF model's: the tool point), kg.
    force_n : ndarray, shape (3,)
        A force the surroundings apply at the hand point, base coordinates, N.
    """

    mass_kg: float = 0.0
    force_n: np.ndarray | None = None

    @property
    def empty(self) -> bool:
        """True when the hand carries nothing."""
        return self.mass_kg == 0.0 and (self.force_n is None or not np.any(self.force_n))


def load_from_config(node: Mapping[str, Any] | None) -> Load:
    """The ``load`` config node as a :class:`Load` (nothing in the hand where None).

    Raises
    ------
    UserError
        Where ``load.mass_kg`` is not in [0, 50] kg or ``load.force_n`` is not 3 finite numbers (N).
    """
    if node is None:
        return Load()
    if not isinstance(node, Mapping):
        raise UserError(f"load must be a mapping with mass_kg and force_n; got {node!r}")
    mass = node.get("mass_kg", 0.0)
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not np.isfinite(mass):
        raise UserError(f"load.mass_kg must be a number in [0, {MAX_LOAD_KG:g}] kg; got {mass!r}")
    if not 0.0 <= mass <= MAX_LOAD_KG:
        raise UserError(f"load.mass_kg must lie in [0, {MAX_LOAD_KG:g}] kg; got {mass!r}")
    force = node.get("force_n")
    return Load(mass_kg=float(mass), force_n=None if force is None else vector3("load.force_n", force, unit="N"))
