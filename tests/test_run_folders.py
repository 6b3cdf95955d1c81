"""Every run folder is the run's own: symlinks refused, ``hydra.output_subdir`` inside, live sweeps respected."""

from __future__ import annotations

import json
import os
import socket
from pathlib import Path

import pytest
from app_runner import run_app
from motionpred.framework.run.run_lock import LOCK_FILE

JOB = ["model=urdf_example", "target=[30,-40,10]", "n_time=11", "plots=false", "solver.max_iter=1"]


def hold(folder: Path) -> None:
    """A lock file in ``folder`` held by a live process that is not this one (the test runner's parent)."""
    folder.mkdir(parents=True, exist_ok=True)
    record = {"pid": os.getppid(), "host": socket.gethostname(), "started_at": "now"}
    (folder / LOCK_FILE).write_text(json.dumps(record), encoding="utf-8")


def one_line(status: int, stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert status == 2 and len(lines) == 1, stderr
    return lines[0]


def test_a_planted_hydra_symlink_is_refused(tmp_path: Path, capsys) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = tmp_path / "run"
    run.mkdir()
    (run / ".hydra").symlink_to(elsewhere, target_is_directory=True)
    line = one_line(*run_app(JOB, run, capsys)[::2])
    assert line == (
        f"motionpred: error: hydra.run.dir: {run / '.hydra'} is a symbolic link, which is refused (a write would "
        f"follow it elsewhere); remove it, or give another hydra.run.dir"
    )
    assert list(elsewhere.iterdir()) == []


def test_a_result_file_symlink_is_refused(tmp_path: Path, capsys) -> None:
    keep = tmp_path / "keep.json"
    keep.write_text("keep", encoding="utf-8")
    run = tmp_path / "run"
    run.mkdir()
    (run / "result.json").symlink_to(keep)
    line = one_line(*run_app(JOB, run, capsys)[::2])
    assert line.startswith(f"motionpred: error: hydra.run.dir: {run / 'result.json'} is a symbolic link")
    assert keep.read_text(encoding="utf-8") == "keep"


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_output_subdir_stays_inside_the_run_folder(tmp_path: Path, capsys) -> None:
    other = tmp_path / "other_run" / ".hydra"
    other.mkdir(parents=True)
    (other / "config.yaml").write_text("theirs: 1\n", encoding="utf-8")
    for subdir in ("../other_run/.hydra", str(other), "."):
        line = one_line(*run_app([*JOB, f"hydra.output_subdir={subdir}"], tmp_path / "run", capsys)[::2])
        assert line.startswith(f"motionpred: error: hydra.output_subdir: {subdir!r} is refused: it must name a folder")
    assert (other / "config.yaml").read_text(encoding="utf-8") == "theirs: 1\n"
    status, _, stderr = run_app([*JOB, "hydra.output_subdir=record"], tmp_path / "inside", capsys)
    assert status == 0, stderr
    assert (tmp_path / "inside" / "record" / "config.yaml").is_file()


def test_a_run_inside_a_live_sweep_is_refused(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "sweep"
    hold(sweep)
    line = one_line(*run_app(JOB, sweep / "0", capsys)[::2])
    assert line == (
        f"motionpred: error: hydra.run.dir: {sweep / '0'} lies inside {sweep}, which a live run or sweep holds; "
        f"give another hydra.run.dir, or leave it out for a new folder"
    )
    assert not (sweep / "0").exists()


def test_a_sweep_whose_job_folder_a_live_run_holds_is_refused(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "sweep"
    hold(sweep / "0")
    status, _, stderr = run_app(["-m", *JOB, f"hydra.sweep.dir={sweep}"], tmp_path / "unused", capsys)
    line = one_line(status, stderr)
    assert line == (
        f"motionpred: error: hydra.sweep.dir: its job folder {sweep / '0'} is held by a live run; give another "
        f"hydra.sweep.dir, or leave it out for a new folder"
    )
    assert sorted(path.name for path in (sweep / "0").iterdir()) == [LOCK_FILE]


def test_an_optuna_study_without_a_score_is_refused_at_its_start(tmp_path: Path, capsys) -> None:
    args = ["-m", "+experiment=tune_weights", *JOB, "score=null", f"hydra.sweep.dir={tmp_path / 'sweep'}"]
    line = one_line(*run_app(args, tmp_path / "unused", capsys)[::2])
    assert line == (
        "motionpred: error: score: null, but the Optuna sweeper optimizes the metric each job returns; give "
        "score=METRIC, e.g. score=integrated_sq_jerk (a numeric metric of result.json)"
    )
    assert not list((tmp_path / "sweep").glob("*/result.json"))
