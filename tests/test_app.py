"""End to end: the Hydra app composes, solves the seed examples and writes its files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.cli.main import predict
from motionpred.framework.report.motion_plots import FIGURES
from motionpred.framework.testing import composed_config

REPO = Path(__file__).resolve().parents[1]


def test_default_config_is_the_seed_21dof_example() -> None:
    config = composed_config([])
    assert config["model"]["label"] == "santos21"
    assert config["path"]["name"] == "minimum_jerk"
    assert config["trajectory"] == {
        "name": "bspline",
        "n_coeffs": 8,
        "degree": 3,
        "zero_end_velocity": True,
        "zero_end_acceleration": False,
    }
    assert list(config["objective"]) == ["displacement"]
    assert config["solver"]["name"] == "interior_point"
    assert config["target"] == [41.0, -55.0, 32.0]
    assert config["n_time"] == 43


def test_default_example_succeeds(tmp_path: Path) -> None:
    config = composed_config(["plots=false"])
    outcome = predict(config, tmp_path)
    metrics = outcome["metrics"]
    assert outcome["success"], outcome["message"]
    assert metrics["n_design_vars"] == 84
    assert metrics["max_distance_cm"] ** 2 <= config["eps"] * 1.01
    assert metrics["max_start_velocity"] < 1e-9 and metrics["max_end_velocity"] < 1e-9
    table = pd.read_csv(tmp_path / "trajectory.csv")
    assert len(table) == 43
    limits = json.loads((tmp_path / "problem.json").read_text())["model"]
    degrees = table[[c for c in table.columns if c.endswith("_deg")]].to_numpy()
    assert np.all(np.radians(degrees) >= np.array(limits["lower"]) - 1e-9)
    assert np.all(np.radians(degrees) <= np.array(limits["upper"]) + 1e-9)
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["status"] == "success"
    assert result["plugins"]["model"] == "santos21"


def test_santos15_penalty_reports_violation(tmp_path: Path) -> None:
    config = composed_config(
        [
            "model=santos15",
            "trajectory.n_coeffs=13",
            "trajectory.zero_end_velocity=false",
            "solver=levenberg_marquardt",
            "plots=false",
        ]
    )
    outcome = predict(config, tmp_path)
    metrics = outcome["metrics"]
    assert metrics["n_design_vars"] == 165
    assert np.isfinite(metrics["max_violation"]) and metrics["max_violation"] >= 0
    assert json.loads((tmp_path / "result.json").read_text())["metrics"]["max_violation"] == metrics["max_violation"]


@pytest.mark.slow
def test_poly6_completes(tmp_path: Path) -> None:
    config = composed_config(["trajectory=poly6", "plots=false"])
    outcome = predict(config, tmp_path)
    assert outcome["metrics"]["n_design_vars"] == 21
    assert (tmp_path / "result.json").exists()


@pytest.mark.slow
def test_command_line_writes_outputs_and_plots(tmp_path: Path) -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "motionpred.framework", "n_time=15", f"hydra.run.dir={tmp_path}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert completed.returncode == 0, completed.stderr
    assert f"output: {tmp_path}" in completed.stdout
    for name in (
        "result.json",
        "trajectory.csv",
        "problem.json",
        *(f"{figure}.{kind}" for figure in FIGURES for kind in ("png", "svg")),
        "motion.gif",
        "viewer.html",
    ):
        assert (tmp_path / name).stat().st_size > 0, name


@pytest.mark.slow
def test_user_error_is_one_line_and_exit_2(tmp_path: Path) -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "motionpred.framework", "n_time=1", f"hydra.run.dir={tmp_path}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
    assert completed.returncode == 2
    assert completed.stderr.strip() == "motionpred: error: n_time must be an integer >= 2; got 1"
    assert json.loads((tmp_path / "result.json").read_text())["status"] == "error"


@pytest.mark.parametrize("target", [[300.0, 0.0, 0.0]])
@pytest.mark.slow
def test_unreachable_target_is_a_user_error(tmp_path: Path, target: list[float]) -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "motionpred.framework", f"target={target}", f"hydra.run.dir={tmp_path}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
    assert completed.returncode == 2
    assert "out of reach" in completed.stderr and "Traceback" not in completed.stderr
