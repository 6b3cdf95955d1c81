"""Batches survive faults: a killed worker costs only its target, SIGTERM keeps what finished, resume skips it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.cli.batch import main as batch_main
from motionpred.framework.errors import UserError
from motionpred.framework.results.aggregate import SUMMARY_FILE
from motionpred.framework.run import pipeline
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.batch.resume import ROWS_FILE, finished_rows
from motionpred.framework.run.batch.schedule import Schedule
from motionpred.framework.testing import composed_config

#: A quick problem: the seed's 21-DOF formulation on 9 instants (default Gauss-Newton SQP).
OVERRIDES = ["n_time=9", "plots=false"]
#: Three by two by two targets in front of the right shoulder (cm).
GRID = ("30:40:5", "-50,-40", "15,25")
#: The target whose worker is killed every time it is solved, and the one killed only the first time.
ALWAYS_KILLED, ONCE_KILLED = [35.0, -50.0, 15.0], [40.0, -40.0, 25.0]


@pytest.fixture(scope="module")
def config():
    return composed_config(OVERRIDES)


@pytest.mark.slow
def test_a_killed_worker_costs_only_its_target_retried_once(config, tmp_path, monkeypatch):
    marker = tmp_path / "killed once"
    original = pipeline.build_problem

    def killing(job, plugins, settings):  # runs in the forked worker processes
        if job["target"] == ONCE_KILLED and not marker.exists():
            marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        if job["target"] == ALWAYS_KILLED:
            os.kill(os.getpid(), signal.SIGKILL)
        return original(job, plugins, settings)

    monkeypatch.setattr(pipeline, "build_problem", killing)
    targets = batch.grid_targets(*GRID)
    summary = batch.run_batch(config, targets, workers=2, chunk=3, directory=tmp_path / "out")
    assert summary["job"].tolist() == list(range(12))
    np.testing.assert_allclose(summary[["target_x", "target_y", "target_z"]].to_numpy(), targets)
    status = dict(zip(summary["job"], summary["status"]))
    always = int(np.flatnonzero((targets == ALWAYS_KILLED).all(axis=1))[0])
    once = int(np.flatnonzero((targets == ONCE_KILLED).all(axis=1))[0])
    assert status.pop(always) == "crashed"
    assert set(status.values()) == {"success"}
    crashed = summary.iloc[always]
    assert "killed by SIGKILL, twice (the target was retried once)" in crashed["message"]
    assert summary.loc[summary["retried"].notna(), "job"].tolist() == sorted([always, once])
    assert summary.loc[[always, once], "retried"].tolist() == [True, True]
    journal = [json.loads(line)["job"] for line in (tmp_path / "out" / ROWS_FILE).read_text().splitlines()]
    assert sorted(journal) == list(range(12))  # every target accounted for exactly once


def test_schedule_retries_the_target_being_solved_and_requeues_the_rest():
    rows = []
    items = [(index, [float(index), 0.0, 0.0], False) for index in range(5)]
    schedule = Schedule(
        [items[:3], items[3:]],
        rows.append,
        lambda item, reason: {"job": item[0], "status": "crashed", "message": reason},
    )
    first = schedule.next_task()
    schedule.solved({"job": 0, "status": "success"})
    retry = schedule.lost(first, "killed")
    assert retry.items == [items[1]] and retry.retry
    assert [task.items for task in schedule.pending] == [[items[2]], items[3:]]
    assert schedule.lost(retry, "killed again") is None
    assert rows[-1] == {"job": 1, "status": "crashed", "message": "killed again", "retried": True}
    assert schedule.lost(schedule.next_task(), "killed").items == [items[2]]


def _orphans(marker: str) -> list[int]:
    """Processes alive whose command line holds ``marker`` (the batch folder's unique path)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if marker in (entry / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="looks for orphans in /proc")
@pytest.mark.slow
def test_sigterm_writes_finished_rows_marks_the_rest_missing_and_stops_the_workers(tmp_path):
    out = tmp_path / "sigterm-batch"
    command = [
        sys.executable,
        "-m",
        "motionpred.framework.cli.batch",
        *OVERRIDES,
        "batch.x=30:40:0.5",
        "batch.y=-50,-40",
        "batch.z=15,25",
        "batch.workers=2",
        "batch.chunk=4",
        f"batch.dir={out}",
        "batch.report=false",
    ]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    journal = out / ROWS_FILE
    while process.poll() is None and (not journal.is_file() or len(journal.read_text().splitlines()) < 2):
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM
    summary = pd.read_csv(out / SUMMARY_FILE)
    assert summary["job"].tolist() == list(range(84))
    solved = set(summary.loc[summary["status"] == "success", "job"])
    assert 2 <= len(solved) < 84
    assert set(summary.loc[~summary["job"].isin(solved), "status"]) == {"missing"}
    assert solved == {json.loads(line)["job"] for line in journal.read_text().splitlines()}
    last = stderr.strip().splitlines()[-1]
    assert last == (
        f"motionpred-batch: incomplete: {84 - len(solved)} missing (interrupted by SIGTERM); "
        f"batch.dir={out} batch.resume=true solves them"
    )
    assert json.loads((out / batch.BATCH_INFO_FILE).read_text())["state"] == "interrupted"
    assert _orphans(str(out)) == []


def test_resume_solves_only_the_targets_not_finished(tmp_path, monkeypatch, capsys):
    csv = tmp_path / "targets.csv"
    csv.write_text("x,y,z\n30,-40,20\n35,-50,25\n32,-45,22\n")
    out = tmp_path / "batch"
    arguments = [*OVERRIDES, f"batch.targets={csv}", "batch.workers=1", f"batch.dir={out}", "batch.report=false"]
    with pytest.raises(SystemExit) as first:
        batch_main(arguments)
    assert first.value.code == 0
    lines = (out / ROWS_FILE).read_text().splitlines()
    edited = json.loads(lines[1])
    edited.update(status="missing", success=False)
    (out / ROWS_FILE).write_text("\n".join([lines[0], json.dumps(edited), lines[2]]) + "\n")
    solved = []
    original = pipeline.build_problem

    def counting(job, plugins, settings):
        solved.append(job["target"])
        return original(job, plugins, settings)

    monkeypatch.setattr(pipeline, "build_problem", counting)
    with pytest.raises(SystemExit) as again:
        batch_main(arguments)
    assert again.value.code == 2
    assert "already holds a batch's results; set batch.resume=true" in capsys.readouterr().err
    with pytest.raises(SystemExit) as resumed:
        batch_main([*arguments, "batch.resume=true"])
    assert resumed.value.code == 0
    assert solved == [[35.0, -50.0, 25.0]]
    summary = pd.read_csv(out / SUMMARY_FILE)
    assert summary["status"].tolist() == ["success"] * 3
    assert "3 targets (2 already finished)" in capsys.readouterr().out
    with pytest.raises(SystemExit) as other:
        batch_main([*arguments, "batch.resume=true", "n_time=11"])
    assert other.value.code == 2
    assert "holds a batch of another config" in capsys.readouterr().err


def test_resumed_rows_must_be_the_same_targets(tmp_path):
    (tmp_path / ROWS_FILE).write_text(
        json.dumps({"job": 0, "status": "success", "target_x": 1.0, "target_y": 2.0, "target_z": 3.0})
        + "\n"
        + '{"job": 1, "sta'
    )
    assert list(finished_rows(tmp_path, np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]))) == [0]
    with pytest.raises(UserError, match="holds a batch of other targets"):
        finished_rows(tmp_path, np.array([[1.0, 2.0, 4.0]]))


def _bounded_cases(tmp_path: Path) -> list[tuple[list[str], str]]:
    """(arguments, expected last line) of inputs a batch refuses before allocating or reading them."""
    fifo = tmp_path / "targets.fifo"
    os.mkfifo(fifo)
    folder = tmp_path / "folder.csv"
    folder.mkdir()
    big = tmp_path / "big.csv"
    with open(big, "wb") as stream:
        stream.truncate(batch.MAX_TARGET_FILE_BYTES + 1)
    rows = tmp_path / "rows.csv"
    rows.write_text("x,y,z\n" + "30,-40,20\n" * (batch.MAX_TARGETS + 1))
    prefix = "motionpred-batch: error: "
    return [
        (
            ["batch.x=0:1e12:1"],
            prefix + "batch.x: the range '0:1e12:1' gives 1,000,000,000,001 values; an axis "
            "gives at most 100,000 (and a batch holds at most 100,000 targets)",
        ),
        (
            ["batch.x=0:99:1", "batch.y=0:99:1", "batch.z=0:10:1"],
            prefix + "batch.x/y/z (the grid): 110,000 targets asked for; a batch holds at most 100,000 (split the "
            "study into several batches)",
        ),
        ([f"batch.targets={fifo}"], prefix + f"batch.targets: {fifo} is a FIFO (named pipe), not a regular file"),
        (["batch.targets=/dev/zero"], prefix + "batch.targets: /dev/zero is a character device, not a regular file"),
        ([f"batch.targets={folder}"], prefix + f"batch.targets: {folder} is a directory, not a regular file"),
        (
            [f"batch.targets={big}"],
            prefix + f"batch.targets: {big} is 16777217 bytes, more than the limit of 16777216 bytes",
        ),
        (
            [f"batch.targets={rows}"],
            prefix + f"batch.targets ({rows}): 100,001 targets asked for; a batch holds at "
            f"most 100,000 (split the study into several batches)",
        ),
        (["batch.executor=dask"], prefix + "batch.executor 'dask' is not known; accepted: local, ray"),
        (["batch.warm_start=often"], prefix + "batch.warm_start must be true or false; got 'often'"),
    ]


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_unbounded_or_irregular_inputs_end_with_one_line(tmp_path, capsys):
    for arguments, expected in _bounded_cases(tmp_path):
        with pytest.raises(SystemExit) as exit_info:
            batch_main([*OVERRIDES, *arguments, f"batch.dir={tmp_path / 'out'}"])
        assert exit_info.value.code == 2, arguments
        captured = capsys.readouterr()
        assert captured.err.strip() == expected, arguments
