"""Batch mode (motionpred.framework.run.batch.driver, the motionpred-batch command): many targets of one config."""

from __future__ import annotations

import json
import os
import shutil
import socket

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.cli import batch as batch_cli
from motionpred.framework.cli.batch import main as batch_main
from motionpred.framework.cli.batch import split_arguments
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.config.targets import ENVIRONMENT
from motionpred.framework.errors import UserError
from motionpred.framework.results.aggregate import SUMMARY_FILE
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run import pipeline
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.pipeline import run
from motionpred.framework.run.run_lock import LOCK_FILE
from motionpred.framework.testing import composed_config

#: A small, quick problem: the seed's 21-DOF formulation on 9 instants, scipy SLSQP.
OVERRIDES = ["n_time=9", "solver=scipy_slsqp", "plots=false"]
#: Far out of reach of the right arm (2 m in front).
UNREACHABLE = [200.0, -40.0, 20.0]


@pytest.fixture(scope="module")
def config():
    return composed_config(OVERRIDES)


@pytest.fixture(scope="module")
def grid_summary(config):
    """8 targets (a 2 x 2 x 2 grid) plus an unreachable one, over 2 worker processes."""
    targets = np.vstack([batch.grid_targets("30:40:10", "-50,-40", [15.0, 25.0]), UNREACHABLE])
    return targets, batch.run_batch(config, targets, workers=2, chunk=2)


@pytest.mark.slow
def test_every_target_is_a_row_in_order(grid_summary):
    targets, summary = grid_summary
    assert len(summary) == len(targets) == 9
    assert summary["job"].tolist() == list(range(9))
    np.testing.assert_allclose(summary[["target_x", "target_y", "target_z"]].to_numpy(), targets)
    assert summary["status"].iloc[:8].tolist() == ["success"] * 8
    for column in (
        "model",
        "solver",
        "objectives",
        "displacement",
        "max_distance_cm",
        "solve_seconds",
        "iterations",
        "evaluations",
        "n_design_vars",
        "eps_met_at_instants",
    ):
        assert column in summary.columns, column
    assert (summary["model"] == "santos21").all()


@pytest.mark.slow
def test_unreachable_target_is_listed_as_an_error_with_its_message(grid_summary):
    _, summary = grid_summary
    row = summary.iloc[8]
    assert row["status"] == "error" and not row["success"]
    assert "out of reach" in row["message"]
    assert row["target_x"] == UNREACHABLE[0]


@pytest.mark.slow
def test_batch_results_equal_single_runs(config, grid_summary):
    targets, summary = grid_summary
    for index in (0, 5):
        single = run({**config, "target": targets[index].tolist()})
        metrics = compute_metrics(single, dense_trajectory(single))
        row = summary.iloc[index]
        assert row["iterations"] == metrics["iterations"] and row["evaluations"] == metrics["evaluations"]
        for key in (
            "displacement",
            "max_distance_cm",
            "max_distance_dense_cm",
            "objective",
            "trunk_range_deg",
            "wasted_motion_deg",
        ):
            assert row[key] == pytest.approx(metrics[key], rel=1e-9, abs=1e-12), key


@pytest.mark.slow
def test_one_worker_solves_in_process_with_the_same_results(config, grid_summary):
    targets, summary = grid_summary
    serial = batch.run_batch(config, targets[[1, 8]], workers=1)
    assert serial["status"].tolist() == ["success", "error"]
    assert serial["displacement"].iloc[0] == pytest.approx(summary["displacement"].iloc[1], rel=1e-12)


def test_an_unexpected_failure_is_reported_not_lost(config, monkeypatch):
    calls = []
    original = pipeline.build_problem

    def failing(job, plugins, settings):
        calls.append(job["target"])
        if len(calls) == 2:
            raise RuntimeError("boom")
        return original(job, plugins, settings)

    monkeypatch.setattr(pipeline, "build_problem", failing)
    summary = batch.run_batch(config, np.array([[35.0, -45.0, 20.0], [36.0, -45.0, 20.0]]), workers=1)
    assert summary["status"].tolist() == ["success", "error"]
    assert summary["message"].iloc[1] == "internal error: RuntimeError: boom"


def test_grid_axes():
    np.testing.assert_allclose(batch.axis_values("x", "20:50:10"), [20, 30, 40, 50])
    np.testing.assert_allclose(batch.axis_values("x", "50:20:-15"), [50, 35, 20])
    np.testing.assert_allclose(batch.axis_values("x", "0:1:0.25"), [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(batch.axis_values("x", "20,35,50"), [20, 35, 50])
    np.testing.assert_allclose(batch.axis_values("x", [1, 2]), [1, 2])
    np.testing.assert_allclose(batch.axis_values("x", 7), [7])
    grid = batch.grid_targets([1, 2], 3, "4,5")
    np.testing.assert_allclose(grid, [[1, 3, 4], [1, 3, 5], [2, 3, 4], [2, 3, 5]])
    for bad in ("10:0:5", "1:2", "a,b", "", True, None):
        with pytest.raises(UserError, match="batch.x"):
            batch.grid_targets(bad, 0, 0)


def test_grid_defaults_to_the_experiment_sweep_then_the_target():
    config = {"target": [1.0, 2.0, 3.0], "hydra": {"sweeper": {"params": {"grid.x": "20,35", "grid.z": "0,25"}}}}
    targets = batch.batch_targets({"targets": "grid", "x": None, "y": None, "z": "5"}, config)
    np.testing.assert_allclose(targets, [[20, 2, 5], [35, 2, 5]])


def test_targets_from_a_csv_file(tmp_path):
    path = tmp_path / "targets.csv"
    path.write_text("name,X,y,z\na,30,-40,20\nb,35,-45,25\n")
    np.testing.assert_allclose(batch.read_targets(path), [[30, -40, 20], [35, -45, 25]])
    (tmp_path / "short.csv").write_text("x,y\n1,2\n")
    with pytest.raises(UserError, match="lacks the column"):
        batch.read_targets(tmp_path / "short.csv")
    (tmp_path / "nan.csv").write_text("x,y,z\n1,2,3\n1,,3\n")
    with pytest.raises(UserError, match="row 3"):
        batch.read_targets(tmp_path / "nan.csv")
    with pytest.raises(UserError, match="does not exist"):
        batch.read_targets(tmp_path / "absent.csv")


def test_batch_settings_are_split_from_the_overrides():
    settings, overrides = split_arguments(
        [
            "+experiment=sweep_targets",
            "batch.workers=3",
            "batch.x=20:50:5",
            "batch.y=[-40,-30]",
            "n_time=9",
            "batch.report=false",
        ]
    )
    assert overrides == ["+experiment=sweep_targets", "n_time=9"]
    assert settings["workers"] == 3 and settings["x"] == "20:50:5" and settings["y"] == [-40, -30]
    assert settings["report"] is False and settings["targets"] == "grid"
    with pytest.raises(UserError, match="batch settings"):
        split_arguments(["batch.nope=1"])
    with pytest.raises(UserError, match="integer"):
        split_arguments(["batch.workers=two"])


@pytest.mark.slow
def test_command_writes_summary_info_report_and_target_files(tmp_path, capsys):
    csv = tmp_path / "targets.csv"
    csv.write_text("x,y,z\n30,-40,20\n35,-50,25\n" + ",".join(map(str, UNREACHABLE)) + "\n")
    out = tmp_path / "batch"
    with pytest.raises(SystemExit) as exit_info:
        batch_main([*OVERRIDES, f"batch.targets={csv}", "batch.workers=2", f"batch.dir={out}", "batch.files=1"])
    assert exit_info.value.code == 0
    summary = pd.read_csv(out / SUMMARY_FILE)
    assert summary["status"].tolist() == ["success", "success", "error"]
    assert (out / "report.html").is_file() and (out / "report_targets.png").is_file()
    assert (out / "targets" / "0" / "trajectory.csv").is_file() and not (out / "targets" / "1").exists()
    assert summary["folder"].iloc[0] == "targets/0"
    info = json.loads((out / batch.BATCH_INFO_FILE).read_text())
    assert info["targets"] == 3 and info["status_counts"] == {"success": 2, "error": 1}
    printed = capsys.readouterr().out
    assert "3 targets: 2 success, 1 error" in printed and "out of reach" in printed


def test_command_mistakes_are_one_line_and_exit_2(tmp_path, capsys):
    for arguments, expected in (
        (["batch.targets=" + str(tmp_path / "absent.csv")], "does not exist"),
        (["solver=nope"], "solver: unknown option 'nope'"),
        (["batch.x=1:2"], "batch.x"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            batch_main([*arguments, f"batch.dir={tmp_path / 'out'}"])
        assert exit_info.value.code == 2
        error = capsys.readouterr().err.strip()
        assert error.startswith("motionpred-batch: error:") and expected in error and "\n" not in error


def test_a_folder_another_live_process_holds_is_refused_and_left_alone(tmp_path, capsys):
    """A lock of a live process (this test's parent) on batch.dir: one line, exit 2, the lock kept, nothing written."""
    out = tmp_path / "batch"
    out.mkdir()
    holder = {"pid": os.getppid(), "host": socket.gethostname(), "started_at": "earlier"}
    (out / LOCK_FILE).write_text(json.dumps(holder))
    with pytest.raises(SystemExit) as exit_info:
        batch_main([*OVERRIDES, "batch.x=30", "batch.y=-40", "batch.z=20", f"batch.dir={out}"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("motionpred-batch: error: batch.dir:") and "in use by the live run" in error
    assert "\n" not in error
    assert json.loads((out / LOCK_FILE).read_text()) == holder
    assert sorted(path.name for path in out.iterdir()) == [LOCK_FILE]


@pytest.mark.slow
def test_the_batch_releases_its_folder(tmp_path):
    out = tmp_path / "batch"
    with pytest.raises(SystemExit) as exit_info:
        batch_main([*OVERRIDES, "batch.x=30", "batch.y=-40", "batch.z=20", "batch.workers=1", f"batch.dir={out}"])
    assert exit_info.value.code == 0
    assert (out / SUMMARY_FILE).is_file() and not (out / LOCK_FILE).exists()


def test_allow_targets_from_a_config_file_is_refused(tmp_path, monkeypatch, capsys):
    """As for motionpred: a config file cannot allow _target_; the command line can."""
    conf = tmp_path / "conf"
    shutil.copytree(CONF_DIR, conf)
    (conf / "experiment" / "allowing.yaml").write_text("# @package _global_\nallow_targets: true\n")
    monkeypatch.setattr(batch_cli, "CONF_DIR", conf)
    monkeypatch.delenv(ENVIRONMENT, raising=False)
    with pytest.raises(SystemExit) as exit_info:
        batch_main([*OVERRIDES, "+experiment=allowing", "batch.x=30", f"batch.dir={tmp_path / 'out'}"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err.strip()
    assert "allow_targets: true comes from a config file and is refused" in error and "\n" not in error
    config, _ = batch_cli.compose_config([*OVERRIDES, "+experiment=allowing", "allow_targets=true"])
    assert config["allow_targets"] is True
