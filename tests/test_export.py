"""The exports read back by independent readers: OpenSim itself (.osim, .mot, .trc), the bvh parser with
forward kinematics written here, and ezc3d (.c3d); compared with the run's own hand point and with the
model's documented landmarks."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import yaml
from motionpred.framework.cli.export import main as export_main
from motionpred.framework.errors import UserError
from motionpred.framework.export.run_motion import load_run_motion
from motionpred.framework.export.writers import checked_formats
from motionpred.framework.results.files import problem_record, trajectory_table, write_csv, write_json
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.run_record import Run
from motionpred.framework.testing import composed_config
from scipy.spatial.transform import Rotation

#: The movement's duration written into the runs' .hydra/config.yaml, s.
DURATION = 2.0
#: Instants at which OpenSim's forward kinematics is compared.
INSTANTS = (0, 4, 9, 14, 20)
#: santos15 at q = 0 (its model file's comment): shoulder centre, elbow, wrist, thumb point, cm.
SANTOS15_ZERO = {"shoulder": (0, -18, 30), "elbow": (0, -50.6, 30), "wrist": (0, -76.2, 30), "hand": (0, -85.7, 33.5)}

MISSING = {
    name: f"the optional extra 'export' ({name}) is not installed: pip install 'motionpred[test]'"
    for name in ("opensim", "ezc3d", "bvh")
}


def make_run(folder: Path, model: str, overrides: tuple[str, ...] = ()) -> Path:
    """A run folder as the app writes it (problem.json, trajectory.csv, .hydra/config.yaml), for a motion
    that moves every joint (the initial guess plus a seeded perturbation), without a solve."""
    config = composed_config([f"model={model}", "n_time=21", f"duration={DURATION}", *overrides])
    plugins = build_plugins(config)
    problem, target, _ = build_problem(config, plugins)
    z = problem.maps.z0 + np.random.default_rng(7).normal(0.0, 0.3, problem.maps.z0.shape)
    run = Run(plugins=plugins, problem=problem, result=SimpleNamespace(z=z), target=target)
    folder.mkdir(parents=True)
    write_csv(folder / "trajectory.csv", trajectory_table(run, DURATION))
    write_json(folder / "problem.json", problem_record(run, config))
    (folder / ".hydra").mkdir()
    (folder / ".hydra" / "config.yaml").write_text(yaml.safe_dump({"duration": DURATION}))
    return folder


@pytest.fixture(scope="module", params=["santos21", "santos15"])
def exported(request, tmp_path_factory) -> Path:
    """A run folder of each DH model (santos15 has two prismatic joints) with every format written."""
    folder = make_run(tmp_path_factory.mktemp("export") / request.param, request.param)
    formats = [
        name
        for name, package in (("osim", "opensim"), ("trc", None), ("bvh", None), ("c3d", "ezc3d"))
        if package is None or _installed(package)
    ]
    assert export_main([str(folder), "--format", ",".join(formats)]) == 0
    return folder


def _installed(package: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(package) is not None


def y_up_metres(points_cm: np.ndarray) -> np.ndarray:
    """Base-frame points (x forward, y left, z up; cm) in OpenSim's ground (X forward, Y up, Z right; m)."""
    x, y, z = np.moveaxis(points_cm, -1, 0)
    return np.stack([x, z, -y], axis=-1) / 100.0


def trajectory(folder: Path) -> pd.DataFrame:
    return pd.read_csv(folder / "trajectory.csv")


def hand_cm(folder: Path) -> np.ndarray:
    return trajectory(folder)[["hand_x_cm", "hand_y_cm", "hand_z_cm"]].to_numpy()


def opensim_module():
    """OpenSim, logging to the console only (not to opensim.log in the working folder); skips without it."""
    osim = pytest.importorskip("opensim", reason=MISSING["opensim"])
    osim.Logger.removeFileSink()
    return osim


def opensim_states(osim, folder: Path):
    """The model of model.osim and, per instant of :data:`INSTANTS`, a state at the coordinates of motion.mot."""
    model = osim.Model(str(folder / "model.osim"))
    state = model.initSystem()
    motion = osim.TimeSeriesTable(str(folder / "motion.mot"))
    assert motion.getTableMetaDataAsString("inDegrees") == "yes"
    labels = list(motion.getColumnLabels())
    times = np.array(motion.getIndependentColumn())
    for index in INSTANTS:
        row = motion.getRowAtIndex(index).to_numpy()
        for label, value in zip(labels, row):
            coordinate = model.getCoordinateSet().get(label)
            rotational = coordinate.getMotionType() == osim.Coordinate.Rotational
            coordinate.setValue(state, np.radians(value) if rotational else value, False)
        model.realizePosition(state)
        yield model, state, index, times[index]


def test_opensim_forward_kinematics_of_the_exported_model_matches_the_hand(exported):
    osim = opensim_module()
    table = trajectory(exported)
    expected = y_up_metres(hand_cm(exported))
    checked = 0
    for model, state, index, time in opensim_states(osim, exported):
        hand = model.getBodySet().get("hand").findStationLocationInGround(state, osim.Vec3(0.0)).to_numpy()
        assert np.abs(hand - expected[index]).max() * 100 < 1e-6  # cm
        assert time == pytest.approx(DURATION * table["t"][index], abs=1e-12)
        checked += 1
    assert checked == len(INSTANTS)


def test_opensim_coordinates_keep_the_joint_types_limits_and_units(exported):
    osim = opensim_module()
    problem = load_run_motion(exported)
    model = osim.Model(str(exported / "model.osim"))
    model.initSystem()
    motion = osim.TimeSeriesTable(str(exported / "motion.mot"))
    assert list(motion.getColumnLabels()) == problem.joint_names
    table = trajectory(exported)
    for index, name in enumerate(problem.joint_names):
        coordinate = model.getCoordinateSet().get(name)
        column = motion.getDependentColumn(name).to_numpy()
        if problem.prismatic[index]:
            assert coordinate.getMotionType() == osim.Coordinate.Translational
            assert coordinate.getRangeMin() == pytest.approx(problem.lower[index] / 100)  # cm -> m
            np.testing.assert_allclose(column, table[f"{name}_cm"] / 100, rtol=0, atol=1e-15)
        else:
            assert coordinate.getMotionType() == osim.Coordinate.Rotational
            assert coordinate.getRangeMax() == pytest.approx(problem.upper[index])  # rad
            np.testing.assert_allclose(column, table[f"{name}_deg"], rtol=0, atol=1e-12)
    assert problem.prismatic.sum() == (2 if problem.label == "santos15" else 0)


def test_trc_markers_read_by_opensim_sit_on_the_models_markers_and_the_hand(exported):
    osim = opensim_module()
    markers = osim.TimeSeriesTableVec3(str(exported / "markers.trc"))
    labels = list(markers.getColumnLabels())
    assert labels == ["torso", "clavicle", "shoulder", "elbow", "wrist", "hand"]
    assert markers.getTableMetaDataAsString("Units") == "m"
    assert float(markers.getTableMetaDataAsString("DataRate")) == pytest.approx(20 / DURATION)
    hand = markers.getDependentColumn("hand")
    read = np.array([[hand[row][axis] for axis in range(3)] for row in range(hand.size())])
    np.testing.assert_allclose(read, y_up_metres(hand_cm(exported)), rtol=0, atol=1e-14)
    for model, state, index, _ in opensim_states(osim, exported):
        row = markers.getRowAtIndex(index)
        for column, label in enumerate(labels):
            on_model = model.getMarkerSet().get(label).getLocationInGround(state).to_numpy()
            np.testing.assert_allclose([row[column][axis] for axis in range(3)], on_model, rtol=0, atol=1e-12)


def test_markers_at_the_zero_posture_are_the_landmarks_of_santos15(tmp_path):
    folder = make_run(tmp_path / "run", "santos15")
    assert export_main([str(folder), "--format", "trc"]) == 0
    lines = (folder / "markers.trc").read_text().splitlines()
    labels = lines[3].split()[2:]
    first = np.array(lines[6].split()[2:], dtype=float).reshape(-1, 3)  # frame 1: q = 0 (initial_posture=zeros)
    for label, point in SANTOS15_ZERO.items():
        np.testing.assert_allclose(first[labels.index(label)], y_up_metres(np.array(point, dtype=float)), atol=1e-12)


def bvh_world_points(mocap) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics of a parsed BVH file: the End Site's world position at every frame, shape (F, 3),
    and the hierarchy's joints world positions, shape (F, J, 3)."""
    names = mocap.get_joints_names()
    end_sites = [
        joint for joint in mocap.get_joints() if any(child.value[:2] == ["End", "Site"] for child in joint.children)
    ]
    assert [joint.name for joint in end_sites] == ["hand"]
    end_offset = np.array(
        [child for child in end_sites[0].children if child.value[:2] == ["End", "Site"]][0]["OFFSET"], dtype=float
    )
    ends, joints = [], []
    for frame in range(mocap.nframes):
        world: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for name in names:
            channels = mocap.joint_channels(name)
            values = mocap.frame_joint_channels(frame, name, channels)
            positions = [v for c, v in zip(channels, values) if c.endswith("position")]
            turns = [(c[0], v) for c, v in zip(channels, values) if c.endswith("rotation")]
            local = np.array(positions) if positions else np.array(mocap.joint_offset(name))
            turn = Rotation.from_euler(
                "".join(axis for axis, _ in turns), [v for _, v in turns], degrees=True
            ).as_matrix()
            parent = mocap.joint_parent(name)
            if parent is None:
                world[name] = (turn, local)
            else:
                rotation, origin = world[parent.name]
                world[name] = (rotation @ turn, origin + rotation @ local)
        rotation, origin = world["hand"]
        ends.append(origin + rotation @ end_offset)
        joints.append([world[name][1] for name in names])
    return np.array(ends), np.array(joints)


def test_bvh_end_site_follows_the_hand_at_every_frame(exported):
    bvh = pytest.importorskip("bvh", reason=MISSING["bvh"])
    mocap = bvh.Bvh((exported / "motion.bvh").read_text())
    hand = hand_cm(exported)
    assert mocap.nframes == len(hand)
    assert mocap.frame_time == pytest.approx(DURATION / 20)
    ends, joints = bvh_world_points(mocap)
    np.testing.assert_allclose(ends, 100 * y_up_metres(hand), rtol=0, atol=1e-6)  # cm
    problem = load_run_motion(exported)
    assert mocap.get_joints_names() == ["base", *problem.joint_names, "hand"]
    if problem.label == "santos15":  # the shoulder centre at q = 0 (frame 0), after the prismatic joints
        shoulder = mocap.get_joints_names().index("shoulder_flexion")
        np.testing.assert_allclose(
            joints[0, shoulder], 100 * y_up_metres(np.array(SANTOS15_ZERO["shoulder"], float)), atol=1e-9
        )
        assert "Zposition" in mocap.joint_channels("shoulder_protraction")  # it follows shoulder_elevation


def test_c3d_read_by_ezc3d_holds_the_markers_in_millimetres(exported):
    ezc3d = pytest.importorskip("ezc3d", reason=MISSING["ezc3d"])
    c3d = ezc3d.c3d(str(exported / "markers.c3d"))
    point = c3d["parameters"]["POINT"]
    assert point["LABELS"]["value"] == ["torso", "clavicle", "shoulder", "elbow", "wrist", "hand"]
    assert point["UNITS"]["value"] == ["mm"]
    assert point["RATE"]["value"][0] == pytest.approx(20 / DURATION)
    points = c3d["data"]["points"]
    assert points.shape == (4, 6, 21)
    np.testing.assert_allclose(points[:3, -1].T, 10 * hand_cm(exported), rtol=0, atol=1e-3)  # float32 in the file
    trc = np.loadtxt(exported / "markers.trc", skiprows=6)[:, 2:].reshape(21, 6, 3)
    np.testing.assert_allclose(y_up_metres(points[:3].transpose(2, 1, 0) / 10), trc, rtol=0, atol=1e-6)


def test_export_command_refuses_a_bad_format_or_folder_in_one_line(tmp_path, capsys):
    assert export_main([str(tmp_path), "--format", "fbx"]) == 2
    assert (
        capsys.readouterr().err
        == "motionpred-export: error: --format: unknown format 'fbx'; accepted: osim, trc, bvh, c3d or all\n"
    )
    assert export_main([str(tmp_path / "none"), "--format", "bvh"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert export_main([str(tmp_path), "--format", "bvh"]) == 2
    assert "holds no problem.json" in capsys.readouterr().err


@pytest.mark.parametrize("package, name", [("opensim", "osim"), ("ezc3d", "c3d")])
def test_a_missing_library_is_named_with_its_extra(package, name, monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, package, None)  # as if not installed: find_spec gives None
    assert export_main([str(tmp_path), "--format", "all"]) == 2
    assert capsys.readouterr().err == (
        f"motionpred-export: error: --format: the {name} export needs the Python package {package}, "
        f"which is not installed; pip install 'motionpred[export]'\n"
    )
    assert checked_formats("export", ["bvh", "trc", "bvh"]) == ["trc", "bvh"]


def test_a_urdf_model_is_refused(tmp_path):
    folder = make_run(tmp_path / "run", "santos15")
    problem = json.loads((folder / "problem.json").read_text())
    for row in problem["model"]["dh"]["rows"]:
        row["theta"] = None  # as a URDF model's problem.json has it
    write_json(folder / "problem.json", problem)
    with pytest.raises(UserError, match="is not a DH table"):
        load_run_motion(folder)


def test_a_bad_export_field_stops_the_run_before_it_solves(tmp_path, capsys):
    from app_runner import run_app

    status, _, stderr = run_app(["export=[osim,fbx]", "plots=false"], tmp_path, capsys)
    assert status == 2
    assert stderr == "motionpred: error: export: unknown format 'fbx'; accepted: osim, trc, bvh, c3d or all\n"
    assert json.loads((tmp_path / "result.json").read_text())["status"] == "error"
    assert not (tmp_path / "trajectory.csv").exists()


@pytest.mark.slow
def test_a_run_with_the_export_field_writes_its_formats(tmp_path, capsys):
    from app_runner import run_app

    status, _, stderr = run_app(["model=santos15", "export=[bvh,trc]", "plots=false", "n_time=11"], tmp_path, capsys)
    assert status == 0, stderr
    assert (tmp_path / "motion.bvh").is_file() and (tmp_path / "markers.trc").is_file()
    assert not (tmp_path / "model.osim").exists()
    written = (tmp_path / "markers.trc").read_text()
    motion = load_run_motion(tmp_path)
    (tmp_path / "markers.trc").unlink()
    assert export_main([str(tmp_path), "--format", "trc"]) == 0  # the command writes the same file from the folder
    assert (tmp_path / "markers.trc").read_text() == written
    assert len(motion.times) == 11


def test_a_problem_json_without_a_dh_table_is_one_line(tmp_path, capsys):
    folder = make_run(tmp_path / "run", "santos15")
    problem = json.loads((folder / "problem.json").read_text())
    del problem["model"]["dh"]
    write_json(folder / "problem.json", problem)
    assert export_main([str(folder), "--format", "bvh"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"motionpred-export: error: RUN: {folder / 'problem.json'} is not a motionpred problem.json")
    assert err.count("\n") == 1 and not (folder / "motion.bvh").exists()


def test_the_models_link_cylinders_join_each_body_to_its_parent(exported):
    osim = opensim_module()
    model = osim.Model(str(exported / "model.osim"))
    state = model.initSystem()  # q = 0: the prismatic links have their drawn length
    bodies = [model.getBodySet().get(index).getName() for index in range(model.getBodySet().getSize())]
    drawn = 0
    for child, parent in zip(bodies[1:], bodies[:-1]):
        path = f"/bodyset/{child}/{child}_segment"
        if not model.hasComponent(path):
            continue
        frame = osim.PhysicalOffsetFrame.safeDownCast(model.getComponent(path))
        half = osim.Cylinder.safeDownCast(frame.get_attached_geometry(0)).get_half_height()
        ends = [
            frame.findStationLocationInGround(state, osim.Vec3(0.0, sign * half, 0.0)).to_numpy() for sign in (-1, 1)
        ]
        origins = [model.getBodySet().get(name).getPositionInGround(state).to_numpy() for name in (child, parent)]
        np.testing.assert_allclose(ends, origins, rtol=0, atol=1e-12)
        drawn += 1
    assert drawn >= 6  # lumbar to thorax, spine to shoulder, upper arm, forearm, hand, ...


@pytest.mark.parametrize("model", ["santos21", "santos15"])
def test_opensim_inverse_dynamics_of_the_exported_body_gives_the_runs_torques(model, tmp_path):
    """With a subject and a load, the .osim bodies carry the run's segments: OpenSim's own inverse dynamics
    (Simbody) at the exported motion's positions, speeds and accelerations equals trajectory.csv's torques
    (Pinocchio's RNEA) to 1e-7 of the largest torque."""
    osim = opensim_module()
    pytest.importorskip("pinocchio", reason="the optional extra 'dynamics' (pin) is not installed")
    folder = make_run(tmp_path / "run", model, ("subject=female_p05", "load.mass_kg=4"))
    assert export_main([str(folder), "--format", "osim"]) == 0
    motion = load_run_motion(folder)
    assert sum(body[0] for body in motion.bodies if body is not None) > 4.0  # the arm's segments and the load, kg
    table = trajectory(folder)
    opensim_model = osim.Model(str(folder / "model.osim"))
    state = opensim_model.initSystem()
    solver = osim.InverseDynamicsSolver(opensim_model)
    to_si = np.where(motion.prismatic, 0.01, np.pi / 180.0)  # cm -> m, deg -> rad
    units = np.where(motion.prismatic, "cm", "deg")
    for index in INSTANTS:
        position = np.array([table[f"{n}_{u}"][index] for n, u in zip(motion.joint_names, units)]) * to_si
        speed = np.array([table[f"{n}_vel_{u}_s"][index] for n, u in zip(motion.joint_names, units)]) * to_si
        accel = np.array([table[f"{n}_acc_{u}_s2"][index] for n, u in zip(motion.joint_names, units)]) * to_si
        expected = np.array(
            [
                table[f"{n}_torque_{'N' if slides else 'Nm'}"][index]
                for n, slides in zip(motion.joint_names, motion.prismatic)
            ]
        )
        coordinates = opensim_model.getCoordinateSet()
        for name, value, rate in zip(motion.joint_names, position, speed):
            coordinates.get(name).setValue(state, float(value), False)
            coordinates.get(name).setSpeedValue(state, float(rate))
        opensim_model.realizeVelocity(state)
        torques = solver.solve(state, osim.Vector(accel.tolist()))
        got = np.array([torques.get(i) for i in range(torques.size())])
        assert np.abs(got - expected).max() < 1e-7 * np.abs(expected).max()
