"""The report process forked in advance (motionpred.framework.report.in_advance): same report, errors, cleanup."""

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
from motionpred.framework.errors import UserError
from motionpred.framework.report import forked, in_advance, report

needs_fork = pytest.mark.skipif(not forked.can_fork(), reason="no fork here (macOS, Windows, one core or threads)")


def batch_folder(folder, jobs: int = 3) -> pd.DataFrame:
    """A batch folder of ``jobs`` targets, each with a trajectory.csv (shoulder flexion 0 to 30 k deg), and its summary."""
    folder.mkdir()
    (folder / report.BATCH_INFO_FILE).write_text("{}")
    times = np.linspace(0.0, 1.0, 11)
    for job in range(jobs):
        (folder / str(job)).mkdir()
        table = pd.DataFrame({"t": times, "shoulder_flexion_deg": 30.0 * (job + 1) * times})
        table.assign(hand_x_cm=0.0, hand_y_cm=0.0, hand_z_cm=0.0).to_csv(
            folder / str(job) / "trajectory.csv", index=False
        )
        (folder / str(job) / "problem.json").write_text(json.dumps({"model": {"parts": ["shoulder"]}}))
    return pd.DataFrame(
        {
            "job": range(jobs),
            "status": "success",
            "folder": [str(job) for job in range(jobs)],
            "target_x": 30.0 + 10.0 * np.arange(jobs),
            "target_y": -50.0,
            "target_z": 10.0,
            "solve_seconds": 0.1 * (1 + np.arange(jobs)),
        }
    )


def figures(folder) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in sorted(folder.glob("report_*.png"))}


@needs_fork
def test_the_child_writes_the_report_this_process_would_write(tmp_path) -> None:
    summary = batch_folder(tmp_path / "batch_a")
    batch_folder(tmp_path / "batch_b")
    with in_advance.report_in_advance() as process:
        child = process.child[0]
        assert child != os.getpid()
        page = process.write(tmp_path / "batch_a", summary)
    assert page == tmp_path / "batch_a" / report.REPORT_FILE
    with pytest.raises(ChildProcessError):  # waited for: no process left behind
        os.waitpid(child, os.WNOHANG)
    expected = report.write_report(tmp_path / "batch_b", summary)
    # the same figures, byte for byte, and the same page but for the time it was written
    assert list(figures(tmp_path / "batch_a")) == ["report_joints.png", "report_targets.png"]
    assert figures(tmp_path / "batch_a") == figures(tmp_path / "batch_b")
    dated = [
        line for line in expected.read_text().splitlines() if "Written " not in line and "load average" not in line
    ]
    assert [
        line for line in page.read_text().splitlines() if "Written " not in line and "load average" not in line
    ] == [line.replace("batch_b", "batch_a") for line in dated]


@needs_fork
def test_a_user_error_in_the_child_is_raised_here_as_its_one_line(tmp_path) -> None:
    summary = batch_folder(tmp_path / "batch")
    (tmp_path / "batch" / "1" / "trajectory.csv").write_text("no,trajectory\n1,2\n")
    with in_advance.report_in_advance() as process:
        with pytest.raises(UserError, match=r"1/trajectory\.csv: not a trajectory\.csv of motionpred"):
            process.write(tmp_path / "batch", summary)
    assert not (tmp_path / "batch" / report.REPORT_FILE).exists()


@needs_fork
def test_a_child_never_asked_is_ended_with_the_context(tmp_path) -> None:
    with in_advance.report_in_advance() as process:
        child = process.child[0]
    with pytest.raises(ChildProcessError):
        os.waitpid(child, os.WNOHANG)


@needs_fork
def test_a_child_killed_before_the_report_leaves_it_to_this_process(tmp_path) -> None:
    summary = batch_folder(tmp_path / "batch")
    with in_advance.report_in_advance() as process:
        os.kill(process.child[0], signal.SIGKILL)
        os.waitid(os.P_PID, process.child[0], os.WEXITED | os.WNOWAIT)  # gone (not yet waited for)
        page = process.write(tmp_path / "batch", summary)
    assert 'src="report_targets.png"' in page.read_text()


@pytest.mark.parametrize("wanted, fork", [(False, True), (True, False)])
def test_without_a_child_the_report_is_written_here(wanted, fork, tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(in_advance, "can_fork", lambda: fork)
    summary = batch_folder(tmp_path / "batch")
    with in_advance.report_in_advance(wanted) as process:
        assert process.child is None
        page = process.write(tmp_path / "batch", summary)
    assert 'src="report_targets.png"' in page.read_text()


@needs_fork
def test_an_interrupt_while_the_child_draws_ends_it_with_the_context(tmp_path, monkeypatch) -> None:
    summary = batch_folder(tmp_path / "batch")

    def interrupted(stream, child):
        raise KeyboardInterrupt

    monkeypatch.setattr(in_advance, "read_outcome", interrupted)
    with pytest.raises(KeyboardInterrupt):
        with in_advance.report_in_advance() as process:
            child = process.child[0]
            process.write(tmp_path / "batch", summary)
    with pytest.raises(ChildProcessError):
        os.waitpid(child, os.WNOHANG)


@pytest.mark.skipif(not Path("/proc").is_dir() or not forked.can_fork(), reason="forks, and looks for orphans in /proc")
@pytest.mark.slow
def test_ctrl_c_during_a_batch_still_writes_the_report_of_what_finished_and_leaves_no_process(tmp_path) -> None:
    out = tmp_path / "interrupted-batch"
    command = [sys.executable, "-m", "motionpred.framework.cli.batch", "n_time=9", "plots=false", "batch.x=30:40:0.5"]
    command += [
        "batch.y=-50,-40",
        "batch.z=15,25",
        "batch.workers=2",
        "batch.chunk=4",
        "batch.files=2",
        f"batch.dir={out}",
    ]
    # its own session: the interrupt goes to the batch, its workers and its report process, as a terminal's Ctrl-C
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    journal = out / "batch_rows.jsonl"
    while process.poll() is None and (not journal.is_file() or len(journal.read_text().splitlines()) < 2):
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    stdout, _ = process.communicate(timeout=180)
    assert process.returncode == 128 + signal.SIGINT
    summary = pd.read_csv(out / "summary.csv")
    missing = int((summary["status"] == "missing").sum())
    assert 0 < missing < 84 and f"report: {out / report.REPORT_FILE}" in stdout
    page = (out / report.REPORT_FILE).read_text()
    assert f"{missing} missing" in page and 'src="report_targets.png"' in page
    alive = []
    for entry in Path("/proc").iterdir():  # the batch's processes carry its folder on their command line
        try:
            alive += [entry.name] if entry.name.isdigit() and str(out) in (entry / "cmdline").read_text() else []
        except OSError:
            continue
    assert alive == []
