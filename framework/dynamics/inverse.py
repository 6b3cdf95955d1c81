"""Joint torques along a sampled trajectory and their derivatives (Pinocchio's RNEA and its analytical derivatives).

The trajectory's samples are per unit normalized time; a movement lasting
``duration`` seconds has joint velocities ``q' / duration`` and accelerations
``q'' / duration^2``. Torques are N m for revolute joints and N for prismatic
ones; derivatives are with respect to the samples in the model's units (rad, or
cm for prismatic joints, per unit normalized time).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from motionpred.framework.dynamics.anthropometry import Subject
from motionpred.framework.dynamics.load import Load
from motionpred.framework.dynamics.segments import CM, PlacedSegment, lumped
from motionpred.framework.model import KinematicModel


@dataclass
class TorqueDerivatives:
    """Torques at the instants and their derivatives with respect to the samples.

    Attributes
    ----------
    tau : ndarray, shape (T, n)
        N m (N for prismatic joints).
    d_q, d_velocity, d_acceleration : ndarray, shape (T, n, n)
        ``d tau_i / d q_j``, ``d tau_i / d q'_j``, ``d tau_i / d q''_j`` (normalized-time samples).
    """

    tau: np.ndarray
    d_q: np.ndarray
    d_velocity: np.ndarray
    d_acceleration: np.ndarray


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
    """

    model: KinematicModel
    pin_model: Any
    subject: Subject | None
    load: Load
    duration: float
    strength: np.ndarray
    segments: list[PlacedSegment] = field(default_factory=list)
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
        import pinocchio as pin

        position, speed, accel = self.physical(q, velocity, acceleration)
        tau = np.array([pin.rnea(self.pin_model, self._data, *row) for row in zip(position, speed, accel)])
        if self._has_force:
            _, jacobian = self.model.fk_jacobian(q)
            tau -= self._arm * np.einsum("tan,a->tn", jacobian, self.load.force_n)
        return tau

    def derivatives(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> TorqueDerivatives:
        """Torques (T, n) and their derivatives (T, n, n) with respect to the normalized-time samples."""
        import pinocchio as pin

        position, speed, accel = self.physical(q, velocity, acceleration)
        count, n = q.shape
        tau = np.empty((count, n))
        d_q, d_v, d_a = np.empty((3, count, n, n))
        for index in range(count):
            dq, dv, da = pin.computeRNEADerivatives(
                self.pin_model, self._data, position[index], speed[index], accel[index]
            )
            tau[index], d_q[index], d_v[index], d_a[index] = self._data.tau, dq, dv, da
        d_a = np.where(self._upper, d_a, d_a.swapaxes(1, 2))  # Pinocchio fills the upper triangle of M
        d_q *= self._si
        d_v *= self._si / self.duration
        d_a *= self._si / self.duration**2
        if self._has_force:
            force = self.load.force_n
            _, jacobian = self.model.fk_jacobian(q)
            tau -= self._arm * np.einsum("tan,a->tn", jacobian, force)
            d_q -= self._arm[:, None] * self.model.fk_hessian(q, np.broadcast_to(force, (count, 3)))
        return TorqueDerivatives(tau=tau, d_q=d_q, d_velocity=d_v, d_acceleration=d_a)

    @property
    def _has_force(self) -> bool:
        return self.load.force_n is not None and bool(np.any(self.load.force_n))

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
