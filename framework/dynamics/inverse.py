"""Joint torques along a sampled trajectory and their derivatives.

Pinocchio's RNEA and its analytical derivatives give the Jacobians; a DH chain's
torques and weighted gradients come from the compiled Newton-Euler kernel
(:mod:`motionpred.framework.dynamics.dh_rnea`), which equals Pinocchio to rounding.

The trajectory's samples are per unit normalized time; a movement lasting
``duration`` seconds has joint velocities ``q' / duration`` and accelerations
``q'' / duration^2``. Torques are N m for revolute joints and N for prismatic
ones; derivatives are with respect to the samples in the model's units (rad, or
cm for prismatic joints, per unit normalized time).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from motionpred.framework.dynamics.anthropometry import Subject
from motionpred.framework.dynamics.load import Load
from motionpred.framework.dynamics.segments import CM, PlacedSegment, lumped
from motionpred.framework.model import KinematicModel

if TYPE_CHECKING:  # numba: imported where the body is built (framework.dynamics.build), not with the plugins
    from motionpred.framework.dynamics.dh_rnea import CompiledDHDynamics


@dataclass
class TorqueDerivatives:
    """Torques at the instants and their derivatives with respect to the samples.

    Attributes
    ----------
    tau : ndarray, shape (T, n)
        N m (N for prismatic joints).
    jacobian : ndarray, shape (T, n, 3, n)
        ``jacobian[j, i, k, l] = d tau_i(t_j) / d q^(k)_l(t_j)`` for the orders k = 0 (position), 1, 2
        (normalized-time samples).
    """

    tau: np.ndarray
    jacobian: np.ndarray

    @property
    def d_q(self) -> np.ndarray:
        """``d tau_i / d q_j`` (T, n, n)."""
        return self.jacobian[:, :, 0]

    @property
    def d_velocity(self) -> np.ndarray:
        """``d tau_i / d q'_j`` (T, n, n)."""
        return self.jacobian[:, :, 1]

    @property
    def d_acceleration(self) -> np.ndarray:
        """``d tau_i / d q''_j`` (T, n, n): the mass matrix, its columns scaled to the samples."""
        return self.jacobian[:, :, 2]


@dataclass
class InverseDynamics:
    """The body of one motion problem: its Pinocchio model, the subject, the load and the duration.

    Attributes
    ----------
    model : KinematicModel
        The kinematic model (for the hand Jacobian the external force acts through).
    pin_model : pinocchio.Model
    subject : Subject or None
        None for a URDF model (its own inertials).
    load : Load
    duration : float
        The movement's duration, s.
    strength : ndarray, shape (n,)
        Joint strength, N m (N for prismatic joints).
    segments : list of PlacedSegment
        The segments a DH model carries (empty for a URDF model).
    compiled : CompiledDHDynamics or None
        A DH chain's compiled Newton-Euler (torques and weighted gradients); None for a URDF model, whose
        torques and gradients come from Pinocchio.
    """

    model: KinematicModel
    pin_model: Any
    subject: Subject | None
    load: Load
    duration: float
    strength: np.ndarray
    segments: list[PlacedSegment] = field(default_factory=list)
    compiled: CompiledDHDynamics | None = None
    _data: Any = field(default=None, init=False, repr=False)
    #: The last samples' torques and Jacobians (framework.dynamics.sampled.torque_jacobians).
    _sampled: tuple | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self._data = self.pin_model.createData()
        self._si = np.where(self.model.revolute, 1.0, CM)  # model unit -> SI unit, per joint
        self._arm = np.where(self.model.revolute, CM, 1.0)  # hand Jacobian cm -> m (per rad), or m per m
        self._upper = np.triu(np.ones((self.model.dof, self.model.dof), dtype=bool))

    @property
    def velocity_scale(self) -> np.ndarray:
        """d qdot / d q' (n,): SI units per model unit, over the duration (1/s)."""
        return self._si / self.duration

    def physical(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> tuple[np.ndarray, ...]:
        """The samples (T, n) in SI units and seconds: positions, velocities (/s), accelerations (/s^2)."""
        return q * self._si, velocity * self._si / self.duration, acceleration * self._si / self.duration**2

    def torques(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
        """Joint torques (T, n) for samples (T, n) of position, velocity and acceleration (normalized time)."""
        if self.compiled is not None:
            return self.compiled.torques(*self.physical(q, velocity, acceleration))
        return self.pinocchio_torques(q, velocity, acceleration)

    def pinocchio_torques(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
        """:meth:`torques` by Pinocchio's RNEA, one call per instant (the reference of the compiled kernel)."""
        import pinocchio as pin

        position, speed, accel = self.physical(q, velocity, acceleration)
        tau = np.array([pin.rnea(self.pin_model, self._data, *row) for row in zip(position, speed, accel)])
        force = self._hand_force
        if force is not None:
            _, jacobian = self.model.fk_jacobian(q)
            tau -= self._arm * np.einsum("tan,a->tn", jacobian, force)
        return tau

    def weighted_gradient(
        self,
        q: np.ndarray,
        velocity: np.ndarray,
        acceleration: np.ndarray,
        weights: np.ndarray,
        tau_scale: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Torques (T, n) and the gradient (T, 3, n) of ``sum_i w_i tau_i`` in each instant's samples (q, q', q'').

        ``w = weights + tau_scale * tau`` (weights (T, n), tau_scale (n,), default zero): with
        ``tau_scale = 2 / S^2`` the gradient of ``sum_i (tau_i / S_i)^2``. The compiled kernel's one
        reverse sweep for a DH chain; Pinocchio's full derivatives, contracted, for a URDF model.
        """
        scale = np.zeros(q.shape[1]) if tau_scale is None else tau_scale
        units = self._si * np.array([1.0, 1.0 / self.duration, 1.0 / self.duration**2])[:, None]  # (3, n)
        if self.compiled is not None:
            position, speed, accel = self.physical(q, velocity, acceleration)
            tau, gradient = self.compiled.gradients(position, speed, accel, weights, scale)
            return tau, gradient * units
        result = self.derivatives(q, velocity, acceleration)
        total = weights + scale * result.tau
        return result.tau, np.matmul(total[:, None, :], result.jacobian.reshape(q.shape[0], q.shape[1], -1)).reshape(
            q.shape[0], 3, q.shape[1]
        )

    def shifted_gradients(
        self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, weights: np.ndarray, step: float
    ) -> np.ndarray:
        """The gradient of ``sum_i w_i tau_i`` in each instant's samples (q, q', q'') at the samples and with each
        joint's position moved by ``step`` in turn, shape (T, n + 1, 3, n): ``[:, 0]`` as
        :meth:`weighted_gradient`'s, ``[:, j + 1]`` with q_j + step (rad, or cm), weights (T, n) fixed.

        A DH chain's n + 1 gradients an instant come from one call of the compiled kernel; a URDF model's from
        Pinocchio's derivatives at the n + 1 shifted copies of the samples.
        """
        count, n = q.shape
        if self.compiled is not None:
            units = self._si * np.array([1.0, 1.0 / self.duration, 1.0 / self.duration**2])[:, None]  # (3, n)
            position, speed, accel = self.physical(q, velocity, acceleration)
            return self.compiled.shifted_gradients(position, speed, accel, weights, (q + step) * self._si) * units
        _, gradient = self.weighted_gradient(q, velocity, acceleration, weights)
        shifted = np.broadcast_to(q, (n, count, n)).copy()
        shifted[np.arange(n), :, np.arange(n)] += step  # batch j: joint j moved at every instant
        _, moved = self.weighted_gradient(
            shifted.reshape(n * count, n), *(np.tile(x, (n, 1)) for x in (velocity, acceleration, weights))
        )
        return np.concatenate([gradient[:, None], moved.reshape(n, count, 3, n).transpose(1, 0, 2, 3)], axis=1)

    def derivatives(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> TorqueDerivatives:
        """Torques (T, n) and their derivatives (T, n, 3, n) with respect to the normalized-time samples."""
        import pinocchio as pin

        position, speed, accel = self.physical(q, velocity, acceleration)
        count, n = q.shape
        tau = np.empty((count, n))
        jacobian = np.empty((count, n, 3, n))
        for index in range(count):
            jacobian[index, :, 0], jacobian[index, :, 1], jacobian[index, :, 2] = pin.computeRNEADerivatives(
                self.pin_model, self._data, position[index], speed[index], accel[index]
            )
            tau[index] = self._data.tau
        d_a = jacobian[:, :, 2]
        d_a[...] = np.where(self._upper, d_a, d_a.swapaxes(1, 2))  # Pinocchio fills the upper triangle of M
        jacobian *= self._si * np.array([1.0, 1.0 / self.duration, 1.0 / self.duration**2])[:, None]
        force = self._hand_force
        if force is not None:
            _, hand_jacobian = self.model.fk_jacobian(q)
            tau -= self._arm * np.einsum("tan,a->tn", hand_jacobian, force)
            jacobian[:, :, 0] -= self._arm[:, None] * self.model.fk_hessian(q, np.broadcast_to(force, (count, 3)))
        return TorqueDerivatives(tau=tau, jacobian=jacobian)

    def mass_matrices(self, q: np.ndarray) -> np.ndarray:
        """``d tau_i / d q''_j`` (T, n, n) at postures ``q`` (T, n): the mass matrix (Pinocchio's CRBA), its
        columns scaled to the normalized-time samples as in :meth:`derivatives`."""
        import pinocchio as pin

        mass = np.empty((q.shape[0], q.shape[1], q.shape[1]))
        for index, position in enumerate(q * self._si):
            mass[index] = pin.crba(self.pin_model, self._data, position)
        mass = np.where(self._upper, mass, mass.swapaxes(1, 2))
        return mass * (self._si / self.duration**2)

    @property
    def _hand_force(self) -> np.ndarray | None:
        """The external force on the hand (3,), N in base coordinates; None where there is none."""
        force = self.load.force_n
        return force if force is not None and np.any(force) else None

    def frame_bodies(self) -> list[tuple[float, np.ndarray, np.ndarray] | None]:
        """The rigid body each DH frame 0..n carries: its segments lumped, and the load as a point mass at the
        hand's centre of mass (the grip, as the torques hold it).

        Returns
        -------
        list of n + 1 (mass kg, centre of mass (3,) m, inertia about it (3, 3) kg m^2, in the frame's axes), or
        None for a frame that carries nothing; empty for a URDF model (its own inertials).
        """
        parts: list[list[tuple[float, np.ndarray, np.ndarray]]] = [[] for _ in range(self.model.dof + 1)]
        for segment in self.segments:
            parts[segment.body].append((segment.mass_kg, segment.com, segment.inertia))
            if segment.name == "hand" and self.load.mass_kg > 0:
                parts[segment.body].append((self.load.mass_kg, segment.com, np.zeros((3, 3))))
        return [lumped(frame) if frame else None for frame in parts] if self.segments else []

    def masses(self) -> list[tuple[str, float, str]]:
        """The segments with their masses (kg) and the joint whose body carries them ("base" for none)."""
        rows = [
            (segment.name, segment.mass_kg, self.model.joint_names[segment.body - 1] if segment.body else "base")
            for segment in self.segments
        ]
        if self.load.mass_kg > 0:
            rows.append(("load", self.load.mass_kg, self.model.joint_names[-1]))
        return rows
