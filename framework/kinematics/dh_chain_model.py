"""A kinematic model whose chain is a DH table: the table's kinematics behind the model interface."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from motionpred.framework.kinematics.dh import DHTable, hand_hessian
from motionpred.framework.model import KinematicModel

if TYPE_CHECKING:
    import pandas as pd


class DHChainModel(KinematicModel):
    """The model interface for a chain given by a :class:`~motionpred.framework.kinematics.dh.DHTable`.

    A subclass sets the attributes of :class:`~motionpred.framework.model.KinematicModel`,
    ``table`` and ``kinematics``: the backend that evaluates the table
    (:class:`~motionpred.framework.kinematics.dh.NumpyKinematics`, or the torch one), with
    ``hand_positions``, ``hand_jacobians``, ``frame_origins`` and optionally ``hand_hessians`` and
    ``hand_derivatives`` (the hand, its Jacobian and contracted Hessian from one pass).

    Attributes
    ----------
    table : DHTable
    kinematics : object
    """

    table: DHTable
    kinematics: Any

    @property
    def dh(self) -> pd.DataFrame:
        import pandas as pd

        return pd.DataFrame(
            {
                "joint": self.joint_names,
                "type": self.joint_types,
                "theta": self.table.theta,
                "d": self.table.d,
                "a": self.table.a,
                "alpha": self.table.alpha,
            }
        )

    def dh_rows(self) -> list[dict[str, Any]]:
        """:attr:`dh` as one dict a joint, built from the table without pandas."""
        columns = zip(self.table.theta, self.table.d, self.table.a, self.table.alpha)
        return [
            {"joint": joint, "type": kind, "theta": float(theta), "d": float(d), "a": float(a), "alpha": float(alpha)}
            for joint, kind, (theta, d, a, alpha) in zip(self.joint_names, self.joint_types, columns)
        ]

    def _hand_positions(self, q: np.ndarray) -> np.ndarray:
        return self.kinematics.hand_positions(q)

    def _hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.kinematics.hand_jacobians(q)

    def _frame_origins(self, q: np.ndarray) -> np.ndarray:
        return self.kinematics.frame_origins(q)

    def _hand_derivatives(self, q: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        backend = getattr(self.kinematics, "hand_derivatives", None)
        return backend(q, weights) if backend is not None else super()._hand_derivatives(q, weights)

    def _hand_hessians(self, q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        # exact for every backend: the DH table gives the axes and columns (dh.hand_hessian)
        backend = getattr(self.kinematics, "hand_hessians", None)
        return backend(q, weights) if backend is not None else hand_hessian(self.table, q, weights)
