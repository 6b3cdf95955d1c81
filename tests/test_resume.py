"""``resume=true``: a sweep killed part way, run again, skips its finished jobs and runs the rest."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from app_runner import run_app
from motionpred.framework.results.provenance import config_digest
from motionpred.framework.run.resume import completed

REPO = Path(__file__).resolve().parents[1]
#: A quick job (the URDF example arm, well under a second) and six of them in a sweep.
JOB = ["model=urdf_example", "target=[30,-40,10]", "plots=false"]
SWEEP = [*JOB, "n_time=11,12,13,14,15,16"]
FILES = ("result.json", "trajectory.csv", "problem.json")


def stamps(folder: Path) -> dict[str, tuple[int, bytes]]:
    """(mtime in ns, content) of a job's result files."""
    return {name: ((folder / name).stat().st_mtime_ns, (folder / name).read_bytes()) for name in FILES}


@pytest.mark.slow
def test_a_killed_sweep_resumes_where_it_stopped(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep"
    command = [sys.executable, "-m", "motionpred.framework", "-m", *SWEEP, f"hydra.sweep.dir={sweep}"]
    first = subprocess.Popen(
        command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    try:
        while not all((sweep / str(job) / "result.json").exists() for job in (0, 1)):
            assert first.poll() is None, "the sweep ended before it could be killed"
            time.sleep(0.01)
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait(timeout=60)
    finished = sorted(int(job.name) for job in sweep.iterdir() if job.name.isdigit() and (job / "result.json").exists())
    assert finished[:2] == [0, 1] and len(finished) < 6
    before = {job: stamps(sweep / str(job)) for job in finished}

    again = subprocess.run([*command, "resume=true"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    for job in range(6):
        folder = sweep / str(job)
        record = json.loads((folder / "result.json").read_text())
        assert record["status"] in ("success", "not_converged")
        assert record["metrics"]["n_time"] == 11 + job
        if job in finished:
            assert stamps(folder) == before[job], f"job {job} was finished and must be left untouched"
            assert f"motionpred: resume: skipped, {folder} holds the complete result" in again.stdout
        else:
            assert f"output: {folder}" in again.stdout
    assert again.stdout.count("motionpred: resume: skipped") == len(finished)


@pytest.mark.slow
def test_resume_runs_again_what_is_not_a_complete_result_of_this_config(tmp_path: Path, capsys) -> None:
    status, stdout, _ = run_app([*JOB, "n_time=11"], tmp_path, capsys)
    assert status == 0 and f"output: {tmp_path}" in stdout
    kept = stamps(tmp_path)
    status, stdout, _ = run_app([*JOB, "n_time=11", "resume=true"], tmp_path, capsys)
    assert status == 0 and stdout.startswith(f"motionpred: resume: skipped, {tmp_path} holds the complete result")
    assert stamps(tmp_path) == kept

    status, _, stderr = run_app([*JOB, "n_time=11", "resume=true", "score=speed"], tmp_path, capsys)
    assert status == 2 and stderr.startswith("motionpred: error: score: 'speed' is not a numeric metric")
    assert stamps(tmp_path) == kept  # the complete result stays, whatever goes wrong after finding it

    # another config never runs in this folder, resume or not: the folder's run is kept
    status, _, stderr = run_app([*JOB, "n_time=12", "resume=true"], tmp_path, capsys)
    assert status == 2 and stderr == (
        f"motionpred: error: hydra.run.dir: {tmp_path} already holds another run (its "
        f".hydra/config.yaml is another config); give another hydra.run.dir, or leave "
        f"it out for a new folder\n"
    )
    assert stamps(tmp_path) == kept

    (tmp_path / "result.json").write_text('{"status": "succ', encoding="utf-8")  # as a non-atomic writer might leave it
    status, stdout, _ = run_app([*JOB, "n_time=11", "resume=true"], tmp_path, capsys)
    assert f"motionpred: resume: running {tmp_path} again: its result.json is unreadable (JSONDecodeError)" in stdout
    assert json.loads((tmp_path / "result.json").read_text())["status"] in ("success", "not_converged")


@pytest.mark.parametrize(
    "content, reason",
    [
        (None, "no result.json yet"),
        ("[1, 2", "its result.json is unreadable (JSONDecodeError)"),
        ('{"status": "error", "message": "eps must be a number > 0; got 0"}', "its result.json has status 'error'"),
        ('["success"]', "its result.json has status None"),
        ('{"status": "success", "config_digest": "0123"}', "its result.json was made from another config"),
    ],
)
def test_incomplete_results_and_why(content: str | None, reason: str, tmp_path: Path) -> None:
    path = tmp_path / "result.json"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    assert completed(path, {"n_time": 11}) == (None, reason)


def test_a_complete_result_and_what_its_digest_covers(tmp_path: Path) -> None:
    config = {"n_time": 11, "eps": 1e-4, "solver": {"name": "sqp", "max_iter": 10}}
    record = {"status": "not_converged", "config_digest": config_digest(config)}
    (tmp_path / "result.json").write_text(json.dumps(record), encoding="utf-8")
    assert completed(tmp_path / "result.json", {**config, "resume": True, "score": "displacement"}) == (record, "")
    assert config_digest({**config, "solver": {"name": "sqp", "max_iter": 11}}) != config_digest(config)
    assert config_digest(dict(reversed(list(config.items())))) == config_digest(config)
