"""The reach envelope (``+experiment=reach_envelope``): its grid, its posture scores, its table and slices."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.cli.batch import batch as run_batch_command
from motionpred.framework.config.settings import Settings
from motionpred.framework.errors import UserError
from motionpred.framework.report.envelope_plots import ENVELOPE_FILE, SLICES_FILE, envelope_table, plane, write_envelope
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.batch.envelope import (
    DEFAULT_SCREEN_CM,
    EnvelopeSettings,
    envelope_axes,
    envelope_centre,
    envelope_dynamics,
    posture_rows,
    score_posture,
)
from motionpred.framework.run.pipeline import build_plugins
from motionpred.framework.run.posture import OutOfReach, predict_posture
from motionpred.framework.testing import composed_config

#: santos21's arm length (docs/realism.md: 77.2 cm, shoulder centre to the middle fingertip).
ARM_LENGTH_CM = 77.2


@pytest.fixture(scope="module")
def config():
    return composed_config(["+experiment=reach_envelope"])


@pytest.fixture(scope="module")
def model(config):
    return build_plugins(config).model


def test_the_default_grid_spans_the_reach_sphere_box_in_under_100000_targets(config, model):
    settings = EnvelopeSettings.from_config(config)
    assert settings.mode == "posture" and settings.counts == (46, 46, 47)
    centre = envelope_centre(model)
    axes = envelope_axes(model, settings)
    assert [axis.size for axis in axes] == [46, 46, 47]
    for axis, middle in zip(axes, centre):
        assert axis[0] == pytest.approx(middle - ARM_LENGTH_CM, abs=0.05)
        assert axis[-1] == pytest.approx(middle + ARM_LENGTH_CM, abs=0.05)
    targets = batch.batch_targets({"targets": "grid"}, config)
    assert targets.shape == (46 * 46 * 47, 3) == (99_452, 3)
    np.testing.assert_allclose(targets[1] - targets[0], [0.0, 0.0, 2 * ARM_LENGTH_CM / 46], atol=0.01)  # z fastest
    np.testing.assert_allclose(targets[46 * 47] - targets[0], [2 * ARM_LENGTH_CM / 45, 0.0, 0.0], atol=0.01)


def test_a_spacing_and_a_box_give_every_spacing_from_the_low_corner(model):
    settings = EnvelopeSettings.from_config({"envelope": {"spacing": 5.0, "box": [[0, 10], [-20, -9], [30, 30.5]]}})
    axes = envelope_axes(model, settings)
    np.testing.assert_allclose(axes[0], [0.0, 5.0, 10.0])
    np.testing.assert_allclose(axes[1], [-20.0, -15.0, -10.0])
    np.testing.assert_allclose(axes[2], [30.0])


@pytest.mark.parametrize(
    "node, field",
    [
        ({"mode": "walk"}, "envelope.mode"),
        ({"counts": [4, 4]}, "envelope.counts"),
        ({"counts": [4, 0, 4]}, "envelope.counts"),
        ({"spacing": -1}, "envelope.spacing"),
        ({"box": [[0, 1], [0, 1], [2, 1]]}, "envelope.box"),
        ({"screen": 1}, "envelope.screen"),
        ("posture", "envelope"),
    ],
)
def test_a_bad_envelope_setting_names_its_field(node, field):
    with pytest.raises(UserError, match=field):
        EnvelopeSettings.from_config({"envelope": node})


def test_a_grid_too_fine_is_refused_before_it_is_built(model):
    settings = EnvelopeSettings.from_config({"envelope": {"spacing": 0.5}})
    with pytest.raises(UserError, match="at most 100,000"):
        envelope_axes(model, settings)


#: Targets around santos21's right shoulder (cm): reachable ahead, beside and above; out of reach far ahead,
#: far to the right and far above; one just beyond the straight arm ahead.
TARGETS = [
    [40.0, -40.0, 30.0],
    [20.0, -60.0, 10.0],
    [30.0, -20.0, 70.0],
    [-20.0, -50.0, 40.0],
    [150.0, -18.0, 30.0],
    [0.0, -160.0, 30.0],
    [0.0, -18.0, 160.0],
    [95.0, -18.0, 30.0],
]


def test_screening_keeps_every_posture_of_the_full_prediction(model):
    for target in np.array(TARGETS):
        try:
            full = predict_posture(model, target, 1e-4)
        except OutOfReach as error:
            with pytest.raises(OutOfReach) as screened:
                predict_posture(model, target, 1e-4, screen_cm=DEFAULT_SCREEN_CM)
            assert screened.value.gap_cm >= error.gap_cm - 1e-3  # an upper bound of the closest distance
            continue
        fast = predict_posture(model, target, 1e-4, screen_cm=DEFAULT_SCREEN_CM)
        np.testing.assert_array_equal(fast.q, full.q)


def test_posture_scores_are_the_predicted_postures_measures(model):
    target = np.array(TARGETS[0])
    posture = predict_posture(model, target, 1e-4)
    scores = score_posture(model, target, 1e-4)
    assert scores["reachable"] is True
    assert scores["distance_cm"] == pytest.approx(np.linalg.norm(model.fk(posture.q) - target))
    assert scores["distance_cm"] <= 1e-2
    assert scores["displacement"] == pytest.approx(np.sum(model.weights * (posture.q - model.neutral) ** 2))
    span = model.upper - model.lower
    gamma = np.array([{"torso": 1e4, "clavicle": 1e8}.get(part, 1.0) for part in model.parts])
    near = lambda s: np.clip((0.1 - s) / 0.1, 0.0, None) ** 3  # noqa: E731 - Marler & Yang's limit penalty
    expected = np.sum(gamma * ((posture.q - model.neutral) / span) ** 2) / 1e6 + np.sum(
        near((model.upper - posture.q) / span) + near((posture.q - model.lower) / span)
    )
    assert scores["discomfort"] == pytest.approx(expected)
    assert "effort" not in scores


def test_a_target_far_out_of_reach_is_scored_unreachable_with_its_gap(model):
    target = np.array([250.0, -18.0, 30.0])
    scores = score_posture(model, target, 1e-4)
    assert scores["reachable"] is False
    shoulder = envelope_centre(model)
    # the hand cannot get nearer than the target's distance from the shoulder less the arm and the trunk's lean
    assert (
        np.linalg.norm(target - shoulder) - ARM_LENGTH_CM - 60.0
        < scores["distance_cm"]
        < np.linalg.norm(target - shoulder)
    )


def test_effort_is_the_static_gravity_torque_over_strength():
    pinocchio = pytest.importorskip("pinocchio")
    config = composed_config(["+experiment=reach_envelope", "subject=male_p50"])
    plugins = build_plugins(config)
    [row] = list(posture_rows(config, plugins, [(3, TARGETS[0], False)]))
    assert row["job"] == 3 and row["reachable"] and row["status"] == "success"

    dynamics = envelope_dynamics(config, plugins, Settings.parse(config))
    q = predict_posture(plugins.model, np.array(TARGETS[0]), 1e-4).q
    position = dynamics.physical(q[None, :], np.zeros((1, q.size)), np.zeros((1, q.size)))[0][0]
    gravity = pinocchio.computeGeneralizedGravity(dynamics.pin_model, dynamics.pin_model.createData(), position)
    ratio = gravity / dynamics.strength
    assert row["effort"] == pytest.approx(np.sum(ratio**2), rel=1e-9)
    assert row["peak_torque_ratio"] == pytest.approx(np.max(np.abs(ratio)), rel=1e-9)
    assert row["effort"] > 0.0


def _summary() -> pd.DataFrame:
    """A 3 x 3 x 3 envelope summary, shuffled: reachable where x + y + z <= 1 (grid values 0, 1, 2)."""
    grid = np.stack(np.meshgrid([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], [0.0, 1.0, 2.0], indexing="ij"), -1).reshape(-1, 3)
    reachable = grid.sum(axis=1) <= 1
    table = pd.DataFrame(
        {
            "job": np.arange(27),
            "status": "success",
            "target_x": grid[:, 0],
            "target_y": grid[:, 1],
            "target_z": grid[:, 2],
            "reachable": reachable,
            "distance_cm": np.where(reachable, 0.0, 5.0),
            "discomfort": np.where(reachable, 1.0 + grid.sum(axis=1), np.nan),
            "seconds": 0.01,
        }
    )
    return table.sample(frac=1.0, random_state=0)


def test_the_table_has_each_target_once_in_grid_order_and_the_slices_are_its_planes(tmp_path):
    summary = _summary()
    table = envelope_table(summary)
    assert table["job"].tolist() == list(range(27))
    assert "seconds" not in table.columns
    u, v, reachable, discomfort, value = plane(table, 0, np.array([0.2, 1.0, 1.0]))
    assert value == 0.0
    np.testing.assert_array_equal(u, [0.0, 1.0, 2.0])  # y
    np.testing.assert_array_equal(reachable, [[1, 1, 0], [1, 0, 0], [0, 0, 0]])  # rows z, columns y
    np.testing.assert_array_equal(discomfort[0, :2], [1.0, 2.0])
    assert np.isnan(discomfort[1, 1])
    files = write_envelope(tmp_path, summary, [1.0, 1.0, 1.0])
    assert [path.name for path in files] == [ENVELOPE_FILE, SLICES_FILE]
    assert pd.read_csv(tmp_path / ENVELOPE_FILE)["reachable"].sum() == 4
    assert (tmp_path / SLICES_FILE).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_motion_summary_is_reachable_where_solved():
    summary = pd.DataFrame(
        {
            "job": [1, 0],
            "status": ["error", "success"],
            "target_x": [0.0, 1.0],
            "target_y": 0.0,
            "target_z": 0.0,
            "max_distance_cm": [np.nan, 0.01],
        }
    )
    table = envelope_table(summary)
    assert table["reachable"].tolist() == [True, False]
    assert table["distance_cm"].tolist()[0] == 0.01


@pytest.mark.slow
def test_the_command_scores_every_target_once_and_resumes_with_nothing_left(tmp_path, capsys):
    folder = tmp_path / "envelope"
    arguments = ["+experiment=reach_envelope", "envelope.counts=[3,3,4]", "batch.workers=2", f"batch.dir={folder}"]
    assert run_batch_command(arguments) == 0
    table = pd.read_csv(folder / ENVELOPE_FILE)
    assert table["job"].tolist() == list(range(36))
    assert 0 < table["reachable"].sum() < 36  # the box's corners lie beyond the arm's reach
    info = json.loads((folder / "batch_info.json").read_text())
    assert info["envelope"]["mode"] == "posture" and "effort omitted" in info["envelope"]["note"]
    assert (folder / SLICES_FILE).is_file() and not (folder / "report.html").exists()
    expected = score_posture(
        build_plugins(composed_config(["+experiment=reach_envelope"])).model,
        table.iloc[5][["target_x", "target_y", "target_z"]].to_numpy(dtype=float),
        1e-4,
    )
    assert bool(table.iloc[5]["reachable"]) is expected["reachable"]
    assert table.iloc[5]["distance_cm"] == pytest.approx(expected["distance_cm"], rel=1e-6, abs=1e-9)
    capsys.readouterr()
    assert run_batch_command([*arguments, "batch.resume=true"]) == 0
    assert "36 targets (36 already finished)" in capsys.readouterr().out
    pd.testing.assert_frame_equal(pd.read_csv(folder / ENVELOPE_FILE), table)
