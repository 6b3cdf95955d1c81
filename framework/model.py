"""The kinematic model interface: a serial chain from the torso centre to the hand."""

from __future__ import annotations

from abc import ABC, abstractmethod
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

#: Body parts a joint may belong to; the realism metrics (docs/realism.md) and plots group joints by them.
BODY_PARTS = ("torso", "clavicle", "shoulder", "elbow", "forearm", "wrist")
#: Step (rad, or cm for prismatic joints) of the finite-difference default of :meth:`KinematicModel.fk_hessian`.
HESSIAN_STEP = 1e-5


class KinematicModel(ABC):
    """A serial kinematic chain with joint limits and a neutral posture.

    Positions are in cm; revolute joint values in rad, prismatic ones in cm.
    Postures ``q`` may be one posture, shape (n,), or a batch, shape (T, n);
    results keep the batch axis only when it was given.

    Attributes
    ----------
    label : str
        The model's name (e.g. ``"santos21"``).
    joint_names : list of str, length n
    joint_types : list of str, length n
        ``"revolute"`` or ``"prismatic"``.
    parts : list of str, length n
        The body part of each joint, one of :data:`BODY_PARTS` (or ``"other"``).
    lower, upper, neutral, weights : ndarray, shape (n,)
        Joint limits, the neutral (least discomfort) posture and per-joint
        discomfort weights.
    tool : ndarray, shape (3,)
        The end-effector point in the last frame, cm.
    postures : mapping of str to ndarray, shape (n,)
        Named postures (rad/cm) that ``initial_posture`` may name, e.g. ``rest`` and
        ``hanging``; none unless the model declares them.
    """

    label: str
    joint_names: list[str]
    joint_types: list[str]
    parts: list[str]
    lower: np.ndarray
    upper: np.ndarray
    neutral: np.ndarray
    weights: np.ndarray
    tool: np.ndarray
    postures: Mapping[str, np.ndarray] = MappingProxyType({})

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def revolute(self) -> np.ndarray:
        """Boolean mask, shape (n,), True for revolute joints."""
        return np.array([kind == "revolute" for kind in self.joint_types])

    @property
    @abstractmethod
    def dh(self) -> pd.DataFrame:
        """The chain as a table with columns ``joint, type, theta, d, a, alpha`` (rad, cm)."""

    def dh_rows(self) -> list[dict[str, Any]]:
        """:attr:`dh` as one dict a joint (``joint, type, theta, d, a, alpha``; Python str and float)."""
        return self.dh.to_dict(orient="records")

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Hand positions, shape (3,) or (T, 3), cm."""
        batch, single = self._as_batch(q)
        x = self._hand_positions(batch)
        return x[0] if single else x

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hand positions (T, 3) cm and position Jacobians (T, 3, n); batch axis dropped for one posture."""
        batch, single = self._as_batch(q)
        x, jac = self._hand_jacobians(batch)
        return (x[0], jac[0]) if single else (x, jac)

    def fk_hessian(self, q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        """Second derivatives of the hand position, ``H[t, a, i, j] = d2 x_a / dq_i dq_j``.

        Parameters
        ----------
        q : ndarray, shape (n,) or (T, n)
        weights : ndarray, shape (3,) or (T, 3), optional
            When given, the contraction ``sum_a w_ta H[t, a]`` (e.g. ``w = 2 (x - p)``:
            the Hessian of ``||x - p||^2`` is ``2 J^T J`` plus it).

        Returns
        -------
        ndarray, shape (T, 3, n, n) (cm/rad^2; prismatic rows per cm), (T, n, n) with
        ``weights``; the batch axis is dropped for one posture. Symmetric in i, j.
        """
        batch, single = self._as_batch(q)
        if weights is not None:
            weights = np.asarray(weights, dtype=float)
            weights = weights[None, :] if single and weights.ndim == 1 else weights
            if weights.shape != (batch.shape[0], 3):
                raise ValueError(f"weights must have shape (3,) or (T, 3) matching the postures; got {weights.shape}")
        hessian = self._hand_hessians(batch, weights)
        return hessian[0] if single else hessian

    def fk_derivatives(self, q: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What :meth:`fk_jacobian` and ``fk_hessian(q, weights)`` return, together: hand positions (T, 3) cm,
        Jacobians (T, 3, n) and the Hessians contracted with ``weights`` (T, 3), (T, n, n); the batch axis
        is dropped for one posture (``weights`` then (3,)). A model whose chain gives all three from one
        pass says so in :meth:`_hand_derivatives`."""
        batch, single = self._as_batch(q)
        weights = np.asarray(weights, dtype=float)
        weights = weights[None, :] if single and weights.ndim == 1 else weights
        if weights.shape != (batch.shape[0], 3):
            raise ValueError(f"weights must have shape (3,) or (T, 3) matching the postures; got {weights.shape}")
        x, jac, hessian = self._hand_derivatives(batch, weights)
        return (x[0], jac[0], hessian[0]) if single else (x, jac, hessian)

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Origins of frames 0..n, shape (n+1, 3) or (T, n+1, 3), cm, for drawing."""
        batch, single = self._as_batch(q)
        origins = self._frame_origins(batch)
        return origins[0] if single else origins

    def describe(self) -> str:
        """A printable table of the joints, every column with its unit in its header.

        The DH angles ``theta`` and ``alpha`` in degrees, the lengths ``d`` and ``a`` in cm; the limits
        and the neutral posture in the joint's own unit (column ``unit``: deg for a revolute joint,
        cm for a prismatic one); the discomfort weight and the body part without unit.
        """
        import pandas as pd

        dh = self.dh
        scale = np.where(self.revolute, 180.0 / np.pi, 1.0)
        table = pd.DataFrame(
            {
                "joint": dh["joint"],
                "type": dh["type"],
                "theta (deg)": np.degrees(dh["theta"].to_numpy(dtype=float)),
                "d (cm)": dh["d"],
                "a (cm)": dh["a"],
                "alpha (deg)": np.degrees(dh["alpha"].to_numpy(dtype=float)),
                "unit": np.where(self.revolute, "deg", "cm"),
                "lower": self.lower * scale,
                "upper": self.upper * scale,
                "neutral": self.neutral * scale,
                "weight": self.weights,
                "part": self.parts,
            }
        )
        return table.to_string(float_format=lambda v: f"{v:.4g}")

    def _as_batch(self, q: np.ndarray) -> tuple[np.ndarray, bool]:
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            q = q[None, :]
            single = True
        else:
            single = False
        if q.ndim != 2 or q.shape[1] != self.dof:
            raise ValueError(f"postures must have shape (n,) or (T, n) with n = {self.dof}; got {q.shape}")
        return q, single

    @abstractmethod
    def _hand_positions(self, q: np.ndarray) -> np.ndarray:
        """(T, n) -> (T, 3)."""

    @abstractmethod
    def _hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T, n) -> (T, 3), (T, 3, n)."""

    @abstractmethod
    def _frame_origins(self, q: np.ndarray) -> np.ndarray:
        """(T, n) -> (T, n+1, 3)."""

    def _hand_derivatives(self, q: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, n), (T, 3) -> (T, 3), (T, 3, n), (T, n, n): :meth:`_hand_jacobians`, then :meth:`_hand_hessians`."""
        x, jac = self._hand_jacobians(q)
        return x, jac, self._hand_hessians(q, weights)

    def _hand_hessians(self, q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        """(T, n) -> (T, 3, n, n), or (T, n, n) contracted with ``weights`` (T, 3).

        This default differentiates :meth:`_hand_jacobians` by central differences
        (step :data:`HESSIAN_STEP` rad or cm, all 2 n shifted postures in one
        batch; error about 1e-8 relative) and symmetrizes; a model with an exact
        Hessian overrides it.
        """
        count, n = q.shape
        shifts = HESSIAN_STEP * np.eye(n)
        shifted = np.concatenate([(q[:, None, :] + shifts).reshape(-1, n), (q[:, None, :] - shifts).reshape(-1, n)])
        _, jac = self._hand_jacobians(shifted)
        jac = jac.reshape(2, count, n, 3, n)  # (+/-, t, shifted joint k, a, column j)
        hessian = ((jac[0] - jac[1]) / (2.0 * HESSIAN_STEP)).transpose(0, 2, 3, 1)  # (t, a, j, k)
        hessian = 0.5 * (hessian + hessian.swapaxes(-1, -2))
        if weights is not None:
            hessian = np.einsum("ta,taij->tij", weights, hessian)
        return hessian
