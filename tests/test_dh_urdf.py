"""The DH -> URDF exporter: the exported chain, loaded by the URDF model plugin, is the DH model's chain."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.cli.model import main as model_command
from motionpred.framework.config.loading import load_model
from motionpred.framework.kinematics.dh_urdf import BASE_LINK, HAND_LINK, dh_urdf
from motionpred.framework.model import KinematicModel

#: A chain with prismatic joints, angles off the quarter turns and a base pose (deg and cm).
MIXED = {
    "name": "dh",
    "label": "mixed",
    "tool": [3.0, -1.5, 4.0],
    "base_xyz": [2.0, -7.0, 11.0],
    "base_rpy": [20.0, -35.0, 110.0],
    "joints": [
        {"name": "swing", "theta": 10.0, "d": 4.0, "a": 12.0, "alpha": 90.0, "lower": -80.0, "upper": 80.0},
        {
            "name": "slide",
            "type": "prismatic",
            "theta": 35.0,
            "d": 2.0,
            "a": 5.0,
            "alpha": -60.0,
            "lower": -3.0,
            "upper": 6.0,
        },
        {"name": "twist", "theta": -20.0, "d": 0.0, "a": 20.0, "alpha": 37.0, "lower": -150.0, "upper": 10.0},
        {
            "name": "reach",
            "type": "prismatic",
            "theta": 0.0,
            "d": 0.0,
            "a": 0.0,
            "alpha": 180.0,
            "lower": 0.0,
            "upper": 15.0,
        },
        {"name": "flex", "theta": 90.0, "d": 8.0, "a": 0.0, "alpha": -90.0, "lower": -45.0, "upper": 120.0},
    ],
}
#: The same chain with its base pitched by 90 deg, where roll and yaw are not separable.
UPRIGHT = {**MIXED, "label": "upright", "base_rpy": [30.0, 90.0, -50.0]}


def exported(model: KinematicModel, folder: Path) -> KinematicModel:
    """The DH model written as a URDF and read back by the URDF plugin (pytorch-kinematics)."""
    path = folder / f"{model.label}.urdf"
    path.write_text(dh_urdf(model.table, model.label, model.lower, model.upper, model.joint_names))
    return load_model(
        {"name": "urdf", "label": model.label, "file": str(path), "base_link": BASE_LINK, "tip_link": HAND_LINK}
    )


@pytest.mark.parametrize("config", ["santos21", MIXED, UPRIGHT], ids=["santos21", "mixed", "upright"])
def test_exported_chain_has_the_dh_kinematics(config, tmp_path: Path) -> None:
    model = load_model(config)
    urdf = exported(model, tmp_path)
    assert urdf.joint_names == model.joint_names
    assert urdf.joint_types == model.joint_types
    np.testing.assert_allclose(urdf.lower, model.lower, rtol=1e-15, atol=0)
    np.testing.assert_allclose(urdf.upper, model.upper, rtol=1e-15, atol=0)
    q = np.random.default_rng(3).uniform(model.lower, model.upper, (50, model.dof))
    hand, jacobian = model.fk_jacobian(q)
    urdf_hand, urdf_jacobian = urdf.fk_jacobian(q)
    assert np.ptp(hand, axis=0).min() > 1.0  # the postures move the hand (cm)
    np.testing.assert_allclose(urdf_hand, hand, rtol=0, atol=1e-9)
    np.testing.assert_allclose(urdf_jacobian, jacobian, rtol=0, atol=1e-9)
    np.testing.assert_allclose(urdf.fk(np.zeros(model.dof)), model.fk(np.zeros(model.dof)), rtol=0, atol=1e-9)


def test_lengths_are_in_metres_and_names_are_checked() -> None:
    model = load_model(MIXED)
    text = dh_urdf(model.table, "mixed", model.lower, model.upper, model.joint_names)
    assert '<origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.17453292519943295"/>' in text  # d = 4 cm, theta = 10 deg
    assert '<limit lower="-0.03" upper="0.06" effort="0" velocity="0"/>' in text  # prismatic -3 .. 6 cm
    assert text.count("<joint ") == 2 * model.dof + 2
    with pytest.raises(ValueError, match="distinct"):
        dh_urdf(model.table, "mixed", model.lower, model.upper, ["a", "b", "c", "d", "a"])
    with pytest.raises(ValueError, match="5 joints"):
        dh_urdf(model.table, "mixed", model.lower[:4], model.upper, model.joint_names)


def test_model_command_writes_the_urdf(tmp_path: Path, capsys) -> None:
    path = tmp_path / "santos21.urdf"
    assert model_command(["santos21", "--urdf", str(path)]) == 0
    assert f"wrote: {path}" in capsys.readouterr().out
    model = load_model("santos21")
    urdf = load_model(
        {"name": "urdf", "label": "santos21", "file": str(path), "base_link": BASE_LINK, "tip_link": HAND_LINK}
    )
    q = np.random.default_rng(4).uniform(model.lower, model.upper, (10, model.dof))
    np.testing.assert_allclose(urdf.fk(q), model.fk(q), rtol=0, atol=1e-9)


def test_model_command_refuses_a_model_without_a_dh_table(tmp_path: Path, capsys) -> None:
    path = tmp_path / "arm.urdf"
    assert model_command(["urdf_example", "--urdf", str(path)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1
    assert "--urdf: model" in error and "is not a DH table" in error and "accepted: DH models" in error
    assert not path.exists()
