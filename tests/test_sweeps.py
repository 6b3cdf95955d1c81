"""Multirun sweeps end to end: launchers, the callback's summary.csv and report, motionpred-report, the study."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from motionpred.framework.report.report import REPORT_FILE, write_report
from motionpred.framework.results.aggregate import SUMMARY_FILE, collect_summary, flatten_result, write_summary

REPO = Path(__file__).resolve().parents[1]
FIGURES = ("report_metrics.png", "report_solve_time.png", "report_joints.png", "report_snapshots.png")
#: A small sweep of the default problem at 11 instants: two tolerances that solve, one that is a user error.
SWEEP = ("n_time=11", "eps=1e-4,2e-4,-1", "plots=false")


def sweep(directory: Path, *arguments: str, timeout: int = 300) -> subprocess.CompletedProcess:
    """``python -m motionpred.framework -m ARGUMENTS hydra.sweep.dir=DIRECTORY``; fails the test on a non-zero exit."""
    completed = subprocess.run(
        [sys.executable, "-m", "motionpred.framework", "-m", *arguments, f"hydra.sweep.dir={directory}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=timeout,
    )
    assert completed.returncode == 0, completed.stdout[-2000:] + completed.stderr[-4000:]
    return completed


def report_command(directory: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "motionpred.framework.cli.report", str(directory)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )


def check_report(directory: Path, figures: tuple[str, ...] = FIGURES) -> None:
    page = (directory / REPORT_FILE).read_text()
    assert "Key metrics per configuration" in page
    for name in figures:
        assert (directory / name).stat().st_size > 10_000, name
        assert f'src="{name}"' in page


def check_two_succeed_one_fails(directory: Path, completed: subprocess.CompletedProcess) -> pd.DataFrame:
    """The sweep :data:`SWEEP`: jobs 0 and 1 succeed, job 2 fails on eps; progress and final lines."""
    summary = pd.read_csv(directory / SUMMARY_FILE)
    assert summary["job"].tolist() == [0, 1, 2]
    assert summary["status"].tolist() == ["success", "success", "error"]
    assert summary["eps_cm2"].tolist()[:2] == [1e-4, 2e-4]
    assert summary.loc[2, "message"] == "eps must be a number > 0; got -1"
    assert summary.loc[2, "label"] == "eps=-1"
    assert (summary.loc[:1, "max_distance_cm"] ** 2 <= summary.loc[:1, "eps_cm2"] * 1.01).all()
    assert (summary.loc[:1, "n_time"] == 11).all()
    assert (summary["model"] == "santos21").all() and (summary["objectives"] == "displacement").all()
    assert summary["versions"].str.contains("numpy=").all()
    lines = [line for line in completed.stdout.splitlines() if re.match(r"\[\d+/\d+\] job ", line)]
    assert sorted(line.split("]")[0] for line in lines) == ["[1/3", "[2/3", "[3/3"]
    assert any(
        line.endswith("error: eps must be a number > 0; got -1  (n_time=11 eps=-1 plots=False)") for line in lines
    )
    assert f"motionpred: report: {directory / REPORT_FILE}" in completed.stdout.splitlines()[-1]
    check_report(directory)
    assert "Failed jobs" in (directory / REPORT_FILE).read_text()
    return summary


def test_flatten_result_makes_one_row() -> None:
    record = {
        "status": "success",
        "success": True,
        "solver_status": "CONVERGED",
        "message": "ok",
        "plugins": {
            "model": "santos21",
            "path": "minimum_jerk",
            "trajectory": "bspline",
            "objective": ["displacement", "jerk"],
            "solver": "sqp",
        },
        "metrics": {"max_distance_cm": 0.01, "objective": 3.5, "n_design_vars": 84},
        "target": [41.0, -55.0, 32.0],
        "design": [1.0, 2.0],
        "q_init_deg": [0.0],
    }
    assert flatten_result(record) == {
        "status": "success",
        "success": True,
        "solver_status": "CONVERGED",
        "message": "ok",
        "model": "santos21",
        "path": "minimum_jerk",
        "trajectory": "bspline",
        "objectives": "displacement+jerk",
        "solver": "sqp",
        "target_x": 41.0,
        "target_y": -55.0,
        "target_z": 32.0,
        "max_distance_cm": 0.01,
        "objective": 3.5,
        "n_design_vars": 84,
    }


@pytest.mark.slow
def test_basic_launcher_sweep_summary_report_and_failed_job(tmp_path: Path) -> None:
    directory = tmp_path / "basic"
    completed = sweep(directory, *SWEEP)
    summary = check_two_succeed_one_fails(directory, completed)
    assert json.loads((directory / "sweep_info.json").read_text())["planned_jobs"] == 3
    # motionpred-report on the folder reproduces the summary (and the report).
    (directory / SUMMARY_FILE).unlink()
    (directory / REPORT_FILE).unlink()
    again = report_command(directory)
    assert again.returncode == 0, again.stderr
    pd.testing.assert_frame_equal(pd.read_csv(directory / SUMMARY_FILE), summary)
    check_report(directory)
    assert again.stdout.splitlines()[0].startswith("motionpred-report: 3 jobs (2 success, 1 error)")


@pytest.mark.slow
def test_joblib_launcher_sweep(tmp_path: Path) -> None:
    pytest.importorskip("hydra_plugins.hydra_joblib_launcher")
    directory = tmp_path / "joblib"
    completed = sweep(directory, "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", *SWEEP)
    check_two_succeed_one_fails(directory, completed)


@pytest.mark.slow
def test_submitit_local_launcher_sweep(tmp_path: Path) -> None:
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    directory = tmp_path / "submitit"
    completed = sweep(directory, "hydra/launcher=submitit_local", "n_time=11,1", "plots=false")
    summary = pd.read_csv(directory / SUMMARY_FILE)
    assert summary["status"].tolist() == ["success", "error"]
    assert "motionpred: sweep finished: 2 jobs (1 success, 1 error)" in completed.stdout
    check_report(directory)


@pytest.mark.slow
def test_ray_launcher_sweep(tmp_path: Path) -> None:
    """Runs where the `ray` extra is installed (not in `test`: see README, Sweeps)."""
    pytest.importorskip("hydra_plugins.hydra_ray_launcher")
    directory = tmp_path / "ray"
    sweep(directory, "hydra/launcher=ray", "+hydra.launcher.ray.init.num_cpus=2", "n_time=11,1", "plots=false")
    assert pd.read_csv(directory / SUMMARY_FILE)["status"].tolist() == ["success", "error"]


@pytest.mark.slow
def test_one_job_with_plots_and_an_interrupted_sweep(tmp_path: Path) -> None:
    directory = tmp_path / "plots"
    sweep(directory, "n_time=11", "plots=true")
    assert (directory / "0" / "overlay.png").stat().st_size > 0
    check_report(directory)
    assert 'href="viewer.html"' in (directory / "report.html").read_text()
    assert (directory / "viewer.html").stat().st_size > 0
    # A job killed before its result.json, and a planned job that never started: listed as missing.
    shutil.copytree(directory / "0", directory / "1")
    (directory / "1" / "result.json").unlink()
    hydra_file = directory / "1" / ".hydra" / "hydra.yaml"
    hydra_file.write_text(hydra_file.read_text().replace("\n    num: 0\n", "\n    num: 1\n"))
    info = json.loads((directory / "sweep_info.json").read_text())
    (directory / "sweep_info.json").write_text(json.dumps({**info, "planned_jobs": 3}))
    completed = report_command(directory)
    assert completed.returncode == 0, completed.stderr
    summary = pd.read_csv(directory / SUMMARY_FILE)
    assert summary["status"].tolist() == ["success", "missing", "missing"]
    assert summary.loc[1, "model"] == "santos21"
    assert "motionpred-report: unfinished jobs (no result.json): 1, 2" in completed.stdout
    assert "Unfinished jobs" in (directory / REPORT_FILE).read_text()


@pytest.mark.slow
def test_report_command_user_error_is_one_line(tmp_path: Path) -> None:
    completed = report_command(tmp_path / "nowhere")
    assert completed.returncode == 2
    assert completed.stderr.strip() == (
        f"motionpred-report: error: SWEEP_DIR: {tmp_path / 'nowhere'} is not a "
        "folder; give a multirun folder (hydra.sweep.dir)"
    )


def test_target_map_from_any_summary_with_targets(tmp_path: Path) -> None:
    """A summary without job folders (a batch of targets solved in one process) still gets its report."""
    grid = np.array([[x, y, z] for x in (20.0, 50.0) for y in (-60.0, -20.0) for z in (0.0, 40.0)])
    summary = pd.DataFrame(
        {
            "job": range(8),
            "status": ["success"] * 6 + ["not_converged", "error"],
            "target_x": grid[:, 0],
            "target_y": grid[:, 1],
            "target_z": grid[:, 2],
            "solve_seconds": np.linspace(0.1, 0.8, 8),
            "n_design_vars": 84,
            "max_distance_cm": 0.01,
            "displacement": 20.0,
            "reversals_arm": 3,
            "wasted_motion_fraction": 0.1,
            "trunk_range_deg": 4.0,
            "solver": "sqp",
        }
    )
    path = write_report(tmp_path, summary)
    check_report(tmp_path, ("report_metrics.png", "report_solve_time.png", "report_targets.png"))
    assert not (tmp_path / "report_joints.png").exists()
    assert "error" in path.read_text()
    assert write_summary(tmp_path, summary).exists()
    assert collect_summary(tmp_path).empty


@pytest.mark.slow
def test_tune_weights_optuna_minimizes_the_score_reproducibly(tmp_path: Path) -> None:
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    summaries = []
    for attempt in ("first", "second"):
        directory = tmp_path / attempt
        sweep(directory, "+experiment=tune_weights", "hydra.sweeper.n_trials=3", "n_time=11")
        summary = pd.read_csv(directory / SUMMARY_FILE)
        best = yaml.safe_load((directory / "optimization_results.yaml").read_text())
        assert summary["status"].tolist() == ["success"] * 3
        assert (summary["score"] == summary["integrated_sq_jerk"]).all()
        assert best["best_value"] == pytest.approx(summary["score"].min(), rel=1e-12)
        assert "<h2>Optuna</h2>" in (directory / REPORT_FILE).read_text()
        summaries.append(summary)
    # The sampler is seeded and the solves are deterministic: the same trials and the same numbers.
    assert summaries[0]["label"].tolist() == summaries[1]["label"].tolist()
    np.testing.assert_allclose(summaries[0]["score"], summaries[1]["score"], rtol=1e-9)


@pytest.mark.slow
def test_compare_seed_study_numbers(tmp_path: Path) -> None:
    """The seed's study: SQP on 21 DOF meets eps at every instant with zero end velocities; the 15-DOF
    penalty run's violation and trunk range are reported."""
    pytest.importorskip("hydra_plugins.hydra_joblib_launcher")
    directory = tmp_path / "compare_seed"
    sweep(
        directory,
        "+experiment=compare_seed",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        "plots=false",
        timeout=600,
    )
    summary = pd.read_csv(directory / SUMMARY_FILE).set_index("experiment")
    assert sorted(summary.index) == ["seed_15dof_dot", "seed_21dof_sqp", "seed_poly6"]
    sqp = summary.loc["seed_21dof_sqp"]
    assert sqp["status"] == "success"
    assert sqp["n_design_vars"] == 84 and sqp["n_time"] == 43
    assert bool(sqp["eps_met_at_instants"])
    distance = pd.read_csv(directory / str(sqp["folder"]) / "trajectory.csv")["distance_cm"]
    assert len(distance) == 43 and (distance**2 <= 1e-4 * 1.01).all()
    assert sqp["max_start_velocity"] < 1e-9 and sqp["max_end_velocity"] < 1e-9
    dot = summary.loc["seed_15dof_dot"]
    assert dot["n_design_vars"] == 165 and dot["solver"] == "levenberg_marquardt"
    # The seed's finding: the penalty formulation leaves the path constraint violated.
    assert dot["max_violation"] > 0 and not bool(dot["eps_met_at_instants"])
    assert dot["trunk_range_deg"] > 0 and dot["arm_length_cm"] == pytest.approx(68.3, abs=0.05)
    page = (directory / REPORT_FILE).read_text()
    assert "max violation (cm^2)" in page and "trunk range (deg)" in page


def test_the_target_map_marks_every_status() -> None:
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from motionpred.framework.report.report import _scatter_targets

    ax = Figure().add_subplot()
    status = np.array(["success", "not_converged", "error", "crashed", "missing"])
    _scatter_targets(ax, (np.arange(5.0), np.arange(5.0)), status, np.linspace(0.1, 0.5, 5), Normalize(0.1, 0.5))
    assert [points.get_label() for points in ax.collections] == [
        "success",
        "not converged",
        "error",
        "crashed",
        "missing",
    ]
