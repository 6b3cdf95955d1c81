"""The interactive viewer's data and page (motionpred.framework.report.viewer, body_shape, profiles) and motionpred-view."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from motionpred.framework.cli.view import main as view_main
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report import viewer
from motionpred.framework.report.body_shape import body_shape
from motionpred.framework.report.profiles import hand_speed, joint_velocities, peak
from motionpred.framework.scene import obstacles as scene
from motionpred.framework.scene.body_dimensions import HEAD_RADIUS, SEGMENT_RADIUS
from motionpred.framework.testing import composed_config
from motionpred.plugins.models.dh import DHModel

ARM = [
    {"name": "shoulder", "type": "revolute", "a": 30.0, "lower": -180.0, "upper": 180.0, "part": "shoulder"},
    {"name": "elbow", "type": "revolute", "a": 25.0, "lower": 0.0, "upper": 150.0, "part": "elbow"},
]


def minimum_jerk(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The minimum-jerk profile s = 10 tau^3 - 15 tau^4 + 6 tau^5 and ds/dtau."""
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4


@pytest.fixture(scope="module")
def santos21():
    return REGISTRY.create("model", composed_config([])["model"])


@pytest.fixture
def arm() -> DHModel:
    return DHModel(label="arm2", joints=ARM, tool=[10.0, 0.0, 0.0])


def arm_motion(arm, duration: float = 2.0, count: int = 201):
    """The straight arm (65 cm) swung 90 deg about the shoulder with a minimum-jerk profile in ``duration`` s."""
    tau = np.linspace(0.0, 1.0, count)
    s, ds = minimum_jerk(tau)
    q = np.column_stack([0.5 * np.pi * s, np.zeros(count)])
    dq = np.column_stack([0.5 * np.pi * ds, np.zeros(count)]) / duration
    return duration * tau, q, dq


def test_hand_speed_of_a_minimum_jerk_swing_peaks_at_mid_movement(arm) -> None:
    seconds, q, dq = arm_motion(arm)
    speed = hand_speed(arm, q, dq)
    # the hand moves on a circle of radius 65 cm: speed = 65 |dtheta/dt|, largest 65 (pi/2) 1.875 / 2 s at 1 s
    np.testing.assert_allclose(speed, 65.0 * np.abs(dq[:, 0]), rtol=1e-9, atol=1e-9)
    top = peak(seconds, speed)
    assert top.time == pytest.approx(1.0, abs=1e-9)
    assert top.value == pytest.approx(65.0 * 0.5 * np.pi * 1.875 / 2.0, rel=1e-9)


def test_peak_is_refined_between_samples() -> None:
    seconds = np.linspace(0.0, 1.0, 11)
    profile = 3.0 - 5.0 * (seconds - 0.537) ** 2
    top = peak(seconds, profile)
    assert top.time == pytest.approx(0.537, abs=1e-12) and top.value == pytest.approx(3.0, abs=1e-12)


def test_joint_velocities_are_deg_per_second_for_revolute_and_cm_per_second_for_prismatic() -> None:
    model = DHModel(
        label="rp",
        joints=[ARM[0], {"name": "slide", "type": "prismatic", "a": 5.0, "lower": 0.0, "upper": 10.0}],
        tool=[1.0, 0.0, 0.0],
    )
    np.testing.assert_allclose(joint_velocities(model, np.array([[np.pi, 3.0]]), duration=2.0), [[90.0, 1.5]])


def test_body_follows_the_chain_and_mirrors_the_shoulder(santos21) -> None:
    zero = np.zeros((1, santos21.dof))
    body = body_shape(santos21, zero)
    n = santos21.dof
    np.testing.assert_allclose(body.points[0, : n + 1], santos21.joint_positions(zero)[0], atol=1e-12)
    np.testing.assert_allclose(body.points[0, body.hand], santos21.fk(zero)[0], atol=1e-12)
    radius = {tuple(c[:2]): c[2] for c in body.capsules}
    # the upper arm (frames 16 -> 17 of santos21: shoulder centre to elbow) has the upper-arm radius
    assert radius[(16, 17)] == pytest.approx(SEGMENT_RADIUS["upper arm"] * 77.2)
    points = body.points[0]
    # the other shoulder at the zero posture: the shoulder centre (4, -20, 24) mirrored in y = 0
    mirrored = [tuple(p) for p in np.round(points[n + 2 :], 6)]
    assert (4.0, 20.0, 24.0) in mirrored
    # the other arm hangs from it with the model's upper arm (32.6 cm) and forearm + hand (44.6 cm)
    spheres = {index: r for index, r, _ in body.spheres}
    head = max(spheres, key=spheres.get)
    assert spheres[head] == pytest.approx(HEAD_RADIUS * 77.2)
    assert points[head][2] > 24.0 + HEAD_RADIUS * 77.2 and points[head][1] == pytest.approx(0.0, abs=1e-9)
    rest_shoulder = mirrored.index((4.0, 20.0, 24.0)) + n + 2
    rest_elbow = [j for i, j, _, _ in body.capsules if i == rest_shoulder][0]
    rest_hand = [j for i, j, _, _ in body.capsules if i == rest_elbow][0]
    assert np.linalg.norm(points[rest_elbow] - points[rest_shoulder]) == pytest.approx(32.6, abs=1e-6)
    assert np.linalg.norm(points[rest_hand] - points[rest_elbow]) == pytest.approx(25.6 + 19.0, abs=1e-6)
    assert points[rest_hand][2] < points[rest_elbow][2] < 24.0


def test_body_parts_carried_by_the_trunk_move_with_it(santos21) -> None:
    q = np.zeros((2, santos21.dof))
    q[1, :12] = np.radians(4.0)  # every spine joint 4 deg: flexion, lateral bending and rotation
    body = body_shape(santos21, q)
    heads = body.points[:, max(body.spheres, key=lambda s: s[1])[0]]
    assert np.linalg.norm(heads[1] - heads[0]) > 5.0
    # points fixed to the trunk keep their distances: head to the other shoulder
    other = body.points[:, body.spheres[-2][0]]
    np.testing.assert_allclose(np.linalg.norm(heads[1] - other[1]), np.linalg.norm(heads[0] - other[0]), rtol=1e-9)


def test_job_data_and_page_round_trip(arm, tmp_path) -> None:
    seconds, q, dq = arm_motion(arm, count=401)
    obstacles = {
        "spheres": [{"center": [10, 20, 0], "radius": 5}],
        "boxes": [{"center": [0, 0, -10], "size": [1, 2, 3]}],
    }
    job = viewer.viewer_job(
        arm,
        seconds,
        q,
        dq,
        arm.fk(q),
        arm.fk(q[-1]),
        title="a </script> title",
        obstacles=obstacles,
        load={"mass_kg": 2},
    )
    assert len(job["frame_seconds"]) <= viewer.MAX_FRAMES and job["frame_seconds"][-1] == 2.0
    # 4 chain points (base, elbow, wrist, hand) and 9 of the body: neck, head, chest and pelvis ends, the
    # mirrored shoulder, the resting elbow and hand
    assert np.asarray(job["points"]).shape == (len(job["frame_seconds"]), 4 + 9, 3)
    assert len(job["seconds"]) == 401 and job["hand_speed_peak"]["time"] == pytest.approx(1.0, abs=1e-4)
    assert [j["upper"] for j in job["joints"]] == [180.0, 150.0] and job["joints"][1]["unit"] == "deg"
    assert job["load"] == {"mass_kg": 2.0, "label": "2 kg"}
    assert job["obstacles"]["boxes"] == [{"center": [0.0, 0.0, -10.0], "size": [1.0, 2.0, 3.0]}]
    path = viewer.write_viewer(tmp_path / "viewer.html", [job])
    text = path.read_text()
    assert "</script> title" not in text and "http://" not in text and "https://" not in text
    assert viewer.read_jobs(path) == [json.loads(json.dumps(job))]


@pytest.mark.parametrize(
    "obstacles, field",
    [
        ({"spheres": [{"center": [1, 2], "radius": 1}]}, "obstacles.spheres[0].center must be 3 finite numbers"),
        ({"capsules": [{"a": [0, 0, 0], "b": [1, 1, 1]}]}, "obstacles.capsules[0].radius must be a finite number"),
        ({"cones": []}, "obstacles: unknown kind 'cones'; accepted: spheres, boxes, capsules, half_spaces"),
        ({"boxes": [[0, 0, 0]]}, "obstacles.boxes[0] must be a mapping with center, size; got [0, 0, 0]"),
        ([1, 2], "obstacles must map kinds (spheres, boxes, capsules, half_spaces) to lists; got [1, 2]"),
    ],
)
def test_bad_obstacles_name_the_field(obstacles, field) -> None:
    with pytest.raises(UserError, match=re.escape(field)):
        scene.checked_obstacles(obstacles)


def test_an_empty_load_is_not_drawn_and_a_force_is_labelled() -> None:
    assert scene.checked_load({"mass_kg": 0.0, "force_n": None}) is None
    assert scene.checked_load({"mass_kg": 2})["label"] == "2 kg"
    with pytest.raises(UserError, match="load must be a mapping"):
        scene.checked_load(2.0)
    assert scene.checked_load({"force_n": [3, 0, -4]})["label"] == "5 N"


def write_sweep(arm, root):
    seconds, q, dq = arm_motion(arm)
    for number, target in enumerate(([1, 2, 3], [4, 5, 6])):
        folder = root / str(number)
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "overrides.yaml").write_text(f"- target=[{target[0]},{target[1]},{target[2]}]\n")
        viewer.write_viewer(folder / "viewer.html", [viewer.viewer_job(arm, seconds, q, dq, arm.fk(q), target)])


def test_motionpred_view_writes_the_sweep_page_naming_jobs_by_overrides(arm, tmp_path, capsys) -> None:
    write_sweep(arm, tmp_path)
    assert view_main([str(tmp_path), "--no-open"]) == 0
    assert capsys.readouterr().out == f"motionpred-view: {tmp_path / 'viewer.html'}\n"
    jobs = viewer.read_jobs(tmp_path / "viewer.html")
    assert [job["name"] for job in jobs] == ["0: target=[1,2,3]", "1: target=[4,5,6]"]
    assert [job["target"] for job in jobs] == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
    # a run folder's own page is opened as it is
    assert view_main([str(tmp_path / "1"), "--no-open"]) == 0
    assert capsys.readouterr().out == f"motionpred-view: {tmp_path / '1' / 'viewer.html'}\n"


@pytest.mark.parametrize("make", ["missing", "empty"])
def test_motionpred_view_refuses_a_folder_without_viewer_in_one_line(make, tmp_path, capsys) -> None:
    folder = tmp_path / "nothing"
    if make == "empty":
        folder.mkdir()
    assert view_main([str(folder), "--no-open"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("motionpred-view: error: ") and str(folder) in err[0]


def test_sweep_report_embeds_a_viewer_of_its_jobs(arm, tmp_path) -> None:
    import pandas as pd
    from motionpred.framework.report.report import write_report

    write_sweep(arm, tmp_path)
    summary = pd.DataFrame({"job": [0, 1], "status": ["success", "success"], "folder": ["0", "1"]})
    report = write_report(tmp_path, summary).read_text()
    assert viewer.viewer_embed("viewer.html") in report
    assert re.search(r'<iframe id="viewer" src="viewer.html"', report)
    assert [job["name"] for job in viewer.read_jobs(tmp_path / "viewer.html")] == [
        "0: target=[1,2,3]",
        "1: target=[4,5,6]",
    ]


def test_a_sweep_page_keeps_every_third_frame_and_every_other_sample_of_a_job(arm) -> None:
    seconds, q, dq = arm_motion(arm)  # 201 samples in 2 s: the run's page keeps every other one as a frame (101)
    job = viewer.viewer_job(arm, seconds, q, dq, arm.fk(q), [1.0, 2.0, 3.0])
    assert len(job["frame_seconds"]) == 101
    thin = viewer.thinned(job, frames=41, samples=101)
    # 101 frames to at most about 41: every third (0, 3, ..., 99) and the last (100), at their own times
    kept = list(range(0, 100, 3)) + [100]
    assert thin["frame_seconds"] == [round(2.0 * k / 100, 4) for k in kept]
    hand = thin["points"][-1][thin["hand"]]
    # the hand after the 90 deg swing, to the 0.1 cm the page keeps: (0, 30 + 25 + 10, 0) cm
    np.testing.assert_allclose(hand, [0.0, 65.0, 0.0], atol=0.05)
    # 201 samples to 101: every other one, the last among them; the peak refined on all 201 stays
    assert thin["seconds"] == [round(seconds[k], 4) for k in range(0, 201, 2)]
    assert thin["hand_speed"] == job["hand_speed"][::2] and thin["hand_speed_peak"] == job["hand_speed_peak"]
    np.testing.assert_allclose(
        thin["joints"][0]["values"], np.degrees(q[::2, 0]), atol=0.0056
    )  # 0.01 deg, of 0.001 deg
    assert len(thin["path"]) == 101 and thin["path"][-1] == job["path"][-1]


def test_a_sweep_page_holds_a_quarter_of_each_job(arm, tmp_path) -> None:
    write_sweep(arm, tmp_path)
    sweep_page = viewer.write_sweep_viewer(tmp_path).stat().st_size
    one = (tmp_path / "0" / "viewer.html").stat().st_size
    template = len(viewer.page([]))
    assert (sweep_page - template) < 0.5 * 2 * (one - template)


def test_sweep_page_holds_at_most_max_sweep_jobs(arm, tmp_path, monkeypatch, capsys) -> None:
    write_sweep(arm, tmp_path)
    monkeypatch.setattr(viewer, "MAX_SWEEP_JOBS", 1)
    assert view_main([str(tmp_path), "--no-open"]) == 0
    assert (
        capsys.readouterr().out.splitlines()[-1]
        == "motionpred-view: the page holds the first 1 of the sweep's 2 jobs with a viewer"
    )
    assert len(viewer.read_jobs(tmp_path / "viewer.html")) == 1


def test_a_bad_obstacle_ends_the_run_before_its_solve(tmp_path, monkeypatch) -> None:
    from motionpred.framework.cli.main import predict
    from motionpred.framework.run import pipeline

    def no_solve(config):
        raise AssertionError("the run was solved before its obstacles were checked")

    monkeypatch.setattr(pipeline, "run", no_solve)
    config = composed_config([])
    config["obstacles"] = {"spheres": [{"center": [1, 2], "radius": 3}]}
    with pytest.raises(UserError, match=re.escape("obstacles.spheres[0].center must be 3 finite numbers; got [1, 2]")):
        predict(config, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_motionpred_view_opens_the_page_in_the_web_browser(arm, tmp_path, monkeypatch, capsys) -> None:
    import webbrowser

    write_sweep(arm, tmp_path)
    opened = []
    monkeypatch.setattr(webbrowser, "open", lambda uri: opened.append(uri) or True)
    assert view_main([str(tmp_path / "0")]) == 0
    assert opened == [(tmp_path / "0" / "viewer.html").resolve().as_uri()]
    monkeypatch.setattr(webbrowser, "open", lambda uri: False)
    assert view_main([str(tmp_path / "0")]) == 0
    assert (
        capsys.readouterr().out.splitlines()[-1] == "motionpred-view: no web browser found; open the file above in one"
    )
