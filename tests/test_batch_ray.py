"""``batch.executor=ray``: the same rows as the local executor (ray is in the ``test`` extra)."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.batch.resume import ROWS_FILE
from motionpred.framework.testing import composed_config

ray = pytest.importorskip("ray")

OVERRIDES = ["n_time=9", "plots=false"]


@pytest.fixture(autouse=True)
def no_ray_token(monkeypatch):
    """The local Ray instance without token authentication: Ray would otherwise write a token to ~/.ray."""
    monkeypatch.setenv("RAY_AUTH_MODE", "disabled")


#: Columns that differ between two runs of the same solve (timings) or name where it ran.
VARYING = ("seconds", "git_commit", "versions")


@pytest.mark.slow
def test_a_batch_on_ray_gives_the_rows_of_a_local_batch(tmp_path):
    config = composed_config(OVERRIDES)
    targets = batch.grid_targets("30:40:5", "-50,-40", "15,25")
    local = batch.run_batch(config, targets, workers=2, chunk=3, warm_start=True)
    on_ray = batch.run_batch(
        config, targets, workers=2, chunk=3, warm_start=True, executor="ray", directory=tmp_path / "ray", files=2
    )
    assert not ray.is_initialized()  # the local instance it started is shut down
    assert on_ray["status"].tolist() == ["success"] * len(targets)
    assert (tmp_path / "ray" / "targets" / "1" / "result.json").is_file()
    kept = [column for column in local.columns if not any(word in column for word in VARYING)]
    assert set(on_ray.columns) - {"folder"} == set(local.columns)
    pd.testing.assert_frame_equal(on_ray[kept], local[kept])


def _parent(pid: int) -> int:
    try:
        return int((Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return 0


def _ray_task_processes() -> list[int]:
    """This test's Ray worker processes running a batch task now (Ray titles them ``ray::_ray_task``):
    descendants of this process, so that another Ray instance on the machine is left alone."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if not (entry / "cmdline").read_bytes().startswith(b"ray::_ray_task"):
                    continue
            except OSError:
                continue
            ancestor = int(entry.name)
            while ancestor > 1 and ancestor != os.getpid():
                ancestor = _parent(ancestor)
            if ancestor == os.getpid():
                found.append(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the Ray workers in /proc")
@pytest.mark.slow
def test_a_ray_worker_killed_mid_task_costs_only_its_target(tmp_path):
    config = composed_config(OVERRIDES)
    targets = batch.grid_targets("30:40:2", "-50,-40", "15,25")
    journal = tmp_path / "ray" / ROWS_FILE
    killed = []

    def kill_one_worker() -> None:
        deadline = time.monotonic() + 300
        while not killed and time.monotonic() < deadline:
            running = _ray_task_processes()
            if running and journal.is_file() and journal.read_text().count("\n") >= 1:
                os.kill(running[0], signal.SIGKILL)
                killed.append(running[0])
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one_worker, daemon=True)
    killer.start()
    summary = batch.run_batch(config, targets, workers=2, chunk=12, executor="ray", directory=tmp_path / "ray")
    killer.join()
    assert len(killed) == 1
    assert summary["job"].tolist() == list(range(24))
    assert summary["status"].tolist() == ["success"] * 24
    assert summary["retried"].notna().sum() == 1
