"""Inverse dynamics against an independent Lagrangian (torch autograd) and its derivatives by finite differences."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from motionpred.framework.config.loading import load_model
from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT, Subject, subject_from_config
from motionpred.framework.dynamics.build import body_dynamics, scaled_to_stature
from motionpred.framework.dynamics.load import Load, load_from_config
from motionpred.framework.errors import UserError

pytest.importorskip("pinocchio")

G = 9.81
LOADS = {"empty": Load(), "5 kg": Load(5.0), "5 kg and a push": Load(5.0, np.array([10.0, -20.0, 30.0]))}


def _dh_frames(table, q: torch.Tensor) -> list[torch.Tensor]:
    """World poses (4, 4) of DH frames 0..n, metres, for joint values in SI units (rad, m), from the DH convention."""
    frames = [torch.as_tensor(table.base, dtype=torch.float64).clone()]
    frames[0][:3, 3] = frames[0][:3, 3] * 0.01
    for k in range(table.dof):
        theta = table.theta[k] + (0.0 if table.prismatic[k] else q[k])
        d = table.d[k] * 0.01 + (q[k] if table.prismatic[k] else 0.0)
        ct, st = torch.cos(torch.as_tensor(theta)), torch.sin(torch.as_tensor(theta))
        ca, sa = np.cos(table.alpha[k]), np.sin(table.alpha[k])
        a = table.a[k] * 0.01
        zero, one = torch.zeros(()), torch.ones(())
        link = torch.stack(
            [
                torch.stack([ct, -st * ca, st * sa, a * ct]),
                torch.stack([st, ct * ca, -ct * sa, a * st]),
                torch.stack([zero, zero + sa, zero + ca, zero + d]),
                torch.stack([zero, zero, zero, one]),
            ]
        ).to(torch.float64)
        frames.append(frames[-1] @ link)
    return frames


def _joint_frames(model, q: torch.Tensor) -> list[torch.Tensor]:
    """World poses of the bodies Pinocchio's inertias are given in: the joint frames after their motion."""
    table = getattr(model, "table", None)
    if table is not None:
        frames = _dh_frames(table, q)
        out = []
        for k in range(model.dof):
            motion = torch.eye(4, dtype=torch.float64)
            if table.prismatic[k]:
                motion = motion.index_put((torch.tensor(2), torch.tensor(3)), q[k])
            else:
                c, s = torch.cos(q[k]), torch.sin(q[k])
                motion = torch.stack(
                    [
                        torch.stack([c, -s, torch.zeros(()), torch.zeros(())]),
                        torch.stack([s, c, torch.zeros(()), torch.zeros(())]),
                        torch.tensor([0.0, 0.0, 1.0, 0.0]),
                        torch.tensor([0.0, 0.0, 0.0, 1.0]),
                    ]
                ).to(torch.float64)
            out.append(frames[k] @ motion)
        return out
    return _urdf_frames(model, q)[0]


def _urdf_frames(model, q: torch.Tensor) -> tuple[list[torch.Tensor], torch.Tensor]:
    """World poses of the URDF chain's moving links and of the tip link, metres, composed here from the
    joints' origins and axes (SI joint values)."""
    pose = torch.eye(4, dtype=torch.float64)
    out = []
    for name in model.chain.get_frame_names(exclude_fixed=False):
        joint = model.chain.find_frame(name).joint
        if joint.name is None:
            continue
        offset = joint.offset.get_matrix()[0].to(torch.float64).clone()
        offset[:3, 3] = offset[:3, 3] * 0.01
        pose = pose @ offset
        if joint.name in model.joint_names:
            value = q[model.joint_names.index(joint.name)]
            axis = joint.axis.to(torch.float64)
            motion = torch.eye(4, dtype=torch.float64)
            if joint.joint_type == "prismatic":
                motion = torch.cat(
                    [torch.cat([torch.eye(3, dtype=torch.float64), (axis * value)[:, None]], 1), motion[3:]]
                )
            else:
                skew = torch.stack(
                    [
                        torch.stack([torch.zeros(()), -axis[2], axis[1]]),
                        torch.stack([axis[2], torch.zeros(()), -axis[0]]),
                        torch.stack([-axis[1], axis[0], torch.zeros(())]),
                    ]
                ).to(torch.float64)
                rotation = (
                    torch.eye(3, dtype=torch.float64) + torch.sin(value) * skew + (1 - torch.cos(value)) * skew @ skew
                )
                motion = torch.cat([torch.cat([rotation, torch.zeros(3, 1, dtype=torch.float64)], 1), motion[3:]])
            pose = pose @ motion
            out.append(pose)
    return out, pose


def lagrangian_torques(dynamics, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """tau = d/dt dL/dqd - dL/dq - J^T F for one instant, SI units, by torch autograd on L = T - V.

    The bodies' inertias are Pinocchio's (the same inertials); the kinematics, the
    energies and the equations of motion are computed here, independently of RNEA.
    """
    model = dynamics.model
    inertias = [dynamics.pin_model.inertias[k + 1] for k in range(model.dof)]
    masses = [float(inertia.mass) for inertia in inertias]
    levers = [torch.as_tensor(np.array(inertia.lever), dtype=torch.float64) for inertia in inertias]
    tensors = [torch.as_tensor(np.array(inertia.inertia), dtype=torch.float64) for inertia in inertias]

    def energy(q_t: torch.Tensor, qd_t: torch.Tensor) -> torch.Tensor:
        def centres(qq):
            frames = _joint_frames(model, qq)
            return torch.stack([f[:3, :3] @ c + f[:3, 3] for f, c in zip(frames, levers)]), frames

        (coms, frames) = centres(q_t)
        com_velocity = torch.autograd.functional.jvp(lambda qq: centres(qq)[0], q_t, qd_t, create_graph=True)[1]
        rotations = torch.stack([f[:3, :3] for f in frames])
        rotation_rate = torch.autograd.functional.jvp(
            lambda qq: torch.stack([f[:3, :3] for f in _joint_frames(model, qq)]), q_t, qd_t, create_graph=True
        )[1]
        total = torch.zeros((), dtype=torch.float64)
        for k in range(model.dof):
            skew = rotations[k].T @ rotation_rate[k]  # body angular velocity, skew form
            omega = torch.stack([skew[2, 1], skew[0, 2], skew[1, 0]])
            total = total + 0.5 * masses[k] * com_velocity[k] @ com_velocity[k] + 0.5 * omega @ tensors[k] @ omega
            total = total - masses[k] * G * coms[k][2]
        return total

    q_t = torch.as_tensor(q, dtype=torch.float64)
    qd_t = torch.as_tensor(qd, dtype=torch.float64)
    hessian = torch.autograd.functional.hessian(energy, (q_t, qd_t))
    mass_matrix, mixed = hessian[1][1], hessian[1][0]  # d2L/dqd2, d2L/dqd dq
    gradient_q = torch.autograd.functional.jacobian(lambda qq: energy(qq, qd_t), q_t)
    tau = mass_matrix @ torch.as_tensor(qdd) + mixed @ qd_t - gradient_q
    if dynamics.load.force_n is not None and np.any(dynamics.load.force_n):
        hand = torch.autograd.functional.jacobian(lambda qq: _hand(model, qq), q_t)  # m per SI joint unit
        tau = tau - hand.T @ torch.as_tensor(dynamics.load.force_n)
    return tau.detach().numpy()


def _hand(model, q: torch.Tensor) -> torch.Tensor:
    """The hand point in metres for joint values in SI units."""
    table = getattr(model, "table", None)
    if table is not None:
        pose = _dh_frames(table, q)[-1]
        return pose[:3, :3] @ torch.as_tensor(table.tool * 0.01) + pose[:3, 3]
    tip = _urdf_frames(model, q)[1]
    return tip[:3, :3] @ torch.as_tensor(model.tool * 0.01) + tip[:3, 3]


def random_samples(model, count: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = model.lower + rng.uniform(0.1, 0.9, (count, model.dof)) * (model.upper - model.lower)
    return q, rng.normal(0.0, 2.0, (count, model.dof)), rng.normal(0.0, 8.0, (count, model.dof))


@pytest.mark.parametrize("load", sorted(LOADS))
@pytest.mark.parametrize(
    "name",
    [
        pytest.param("santos15", marks=pytest.mark.slow),
        pytest.param("santos21", marks=pytest.mark.slow),
        "urdf_example",
    ],
)  # the DH models' Lagrangians: 2-12 s a load; the fast subset keeps the URDF arm's
def test_torques_equal_the_lagrangian(name: str, load: str) -> None:
    model = load_model(name)
    duration = 1.3
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS[load], duration)
    q, velocity, acceleration = random_samples(model, 3, seed=11)
    tau = dynamics.torques(q, velocity, acceleration)
    for index in range(q.shape[0]):
        position, speed, accel = (x[None, index] for x in dynamics.physical(q, velocity, acceleration))
        reference = lagrangian_torques(dynamics, position[0], speed[0], accel[0])
        np.testing.assert_allclose(tau[index], reference, rtol=1e-6, atol=1e-6 * np.abs(reference).max())
    assert np.abs(tau).max() > 1.0  # gravity and inertia make real torques


@pytest.mark.parametrize("name", ["santos15", "santos21", "urdf_example"])
def test_torque_derivatives_match_finite_differences(name: str) -> None:
    model = load_model(name)
    dynamics = body_dynamics(model, DEFAULT_SUBJECT, LOADS["5 kg and a push"], 0.8)
    q, velocity, acceleration = random_samples(model, 2, seed=3)
    result = dynamics.derivatives(q, velocity, acceleration)
    np.testing.assert_allclose(result.tau, dynamics.torques(q, velocity, acceleration), rtol=1e-12, atol=1e-9)
    step = 1e-6
    for slot, derivative in enumerate((result.d_q, result.d_velocity, result.d_acceleration)):
        for joint in range(model.dof):
            shifted = [q.copy(), velocity.copy(), acceleration.copy()]
            shifted[slot][:, joint] += step
            up = dynamics.torques(*shifted)
            shifted[slot][:, joint] -= 2 * step
            down = dynamics.torques(*shifted)
            column = (up - down) / (2 * step)
            np.testing.assert_allclose(
                derivative[:, :, joint], column, rtol=1e-5, atol=1e-5 * max(1.0, np.abs(column).max())
            )


def test_static_shoulder_torque_by_hand() -> None:
    """santos21, arm straight out to the side (zero posture): the shoulder holds the arm's weight times its lever."""
    model = load_model("santos21")
    for mass in (0.0, 5.0):
        dynamics = body_dynamics(model, DEFAULT_SUBJECT, Load(mass))
        zero = np.zeros((1, model.dof))
        tau = dynamics.torques(zero, zero, zero)[0]
        lever = {segment.name: segment for segment in dynamics.segments}
        subject = DEFAULT_SUBJECT
        upper, fore = 0.326, 0.256
        hand_com = 0.79 * subject.table_length("hand")
        moment = G * (
            subject.segment_mass("upper_arm") * 0.5772 * upper
            + subject.segment_mass("forearm") * (upper + 0.4574 * fore)
            + (subject.segment_mass("hand") + mass) * (upper + fore + hand_com)
        )
        assert set(lever) >= {"upper_arm", "forearm", "hand", "head", "other_arm"}
        assert abs(tau[model.joint_names.index("shoulder_adduction")]) == pytest.approx(moment, rel=1e-9)


def test_segment_masses_follow_de_leva() -> None:
    subject = Subject(mass_kg=80.0, stature_cm=180.0, sex="female")
    dynamics = body_dynamics(load_model("santos21"), subject)
    masses = {name: mass for name, mass, _ in dynamics.masses()}
    assert masses["upper_arm"] == pytest.approx(0.0255 * 80)
    assert masses["head"] == pytest.approx(0.0668 * 80)
    assert masses["other_arm"] == pytest.approx((0.0255 + 0.0138 + 0.0056) * 80)


def test_scaled_model_lengths() -> None:
    model = load_model("santos21")
    tall = Subject(mass_kg=90.0, stature_cm=193.05, sex="male")
    scaled = scaled_to_stature(model, tall)
    np.testing.assert_allclose(scaled.fk(model.neutral), 1.1 * model.fk(model.neutral), rtol=1e-12)
    assert scaled_to_stature(model, DEFAULT_SUBJECT) is model


@pytest.mark.parametrize(
    "node, message",
    [
        ({"mass_kg": -70.0}, r"subject\.mass_kg"),
        ({"stature_cm": 120.0}, r"subject\.stature_cm must lie in \[140, 200\]"),
        ({"sex": "x"}, r"subject\.sex 'x' is not known; accepted: male, female"),
    ],
)
def test_bad_subject_raises_user_error(node, message) -> None:
    with pytest.raises(UserError, match=message):
        subject_from_config(node)


@pytest.mark.parametrize(
    "node, message",
    [({"mass_kg": -1.0}, r"load\.mass_kg must lie in \[0, 50\]"), ({"force_n": [1, 2]}, r"load\.force_n")],
)
def test_bad_load_raises_user_error(node, message) -> None:
    with pytest.raises(UserError, match=message):
        load_from_config(node)


def test_load_on_a_model_without_a_hand_frame() -> None:
    from motionpred.framework.testing import PlanarArm

    arm = PlanarArm(np.zeros(3), np.ones(3))
    arm.parts = ["shoulder", "elbow", "elbow"]
    with pytest.raises(UserError, match=r"load\.mass_kg: model planar3 has no hand frame"):
        body_dynamics(arm, DEFAULT_SUBJECT, Load(2.0))


@pytest.mark.parametrize("name", ["santos15", "santos21"])
def test_exported_urdf_carries_the_same_inertials(name: str) -> None:
    """The DH -> URDF export with inertials, read back by Pinocchio's URDF parser: the same torques."""
    import pinocchio as pin
    from motionpred.framework.dynamics.segments import body_inertials
    from motionpred.framework.kinematics.dh_urdf import dh_urdf

    model = load_model(name)
    dynamics = body_dynamics(model)
    text = dh_urdf(
        model.table, name, model.lower, model.upper, model.joint_names, body_inertials(dynamics.segments, model.dof)
    )
    exported = pin.buildModelFromXML(text)
    assert list(exported.names)[1:] == model.joint_names
    q, velocity, acceleration = random_samples(model, 2, seed=5)
    tau = dynamics.torques(q, velocity, acceleration)
    data = exported.createData()
    for index, row in enumerate(zip(*dynamics.physical(q, velocity, acceleration))):
        np.testing.assert_allclose(pin.rnea(exported, data, *row), tau[index], rtol=1e-6, atol=1e-6)
