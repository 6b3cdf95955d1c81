"""A reach envelope on a Ray cluster of two nodes (``ray start --head``, ``ray start --address``) on this machine:
the rows of the local executor, every target once, and a node killed mid-batch costing only its targets."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pandas as pd
import pytest
from motionpred.framework.run.batch import driver as batch
from motionpred.framework.run.batch.executors import RAY_TASKS_PER_CPU
from motionpred.framework.run.batch.resume import ROWS_FILE
from motionpred.framework.testing import composed_config

ray = pytest.importorskip("ray")
from ray_cluster import AUTH_MODE, LocalRayCluster, titled  # noqa: E402 - after the skip: it needs ray's command

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the cluster's processes in /proc"),
]
#: 5 x 5 x 8 = 200 targets over the reach sphere's box: reachable and unreachable ones.
OVERRIDES = ["+experiment=reach_envelope", "envelope.counts=[5,5,8]"]
#: Columns that differ between two runs of the same targets (timings) or name where it ran.
VARYING = ("seconds", "git_commit", "versions")


@pytest.fixture
def cluster(monkeypatch):
    monkeypatch.setenv("RAY_AUTH_MODE", AUTH_MODE)
    started = LocalRayCluster(cpus=1).start()
    try:
        yield started
    finally:
        assert started.stop() == []  # no Ray process of the cluster is left behind


def test_an_envelope_on_a_two_node_cluster_gives_the_rows_of_the_local_executor(cluster, tmp_path):
    config = composed_config(OVERRIDES)
    targets = batch.batch_targets({"targets": "grid"}, config)
    assert targets.shape == (200, 3)
    local = batch.run_batch(config, targets, workers=2, chunk=10)
    on_ray = batch.run_batch(
        config, targets, workers=2, chunk=10, executor="ray", ray_address=cluster.address, directory=tmp_path
    )
    assert not ray.is_initialized()  # the batch disconnected; the cluster runs on
    assert on_ray["job"].tolist() == list(range(200))
    assert set(on_ray["status"]) == {"success"}
    assert 0 < on_ray["reachable"].sum() < 200
    kept = [column for column in local.columns if not any(word in column for word in VARYING)]
    pd.testing.assert_frame_equal(on_ray[kept], local[kept])
    journal = pd.read_json(tmp_path / ROWS_FILE, lines=True)
    assert sorted(journal["job"]) == list(range(200))  # every target once


def test_a_node_killed_mid_batch_costs_only_its_targets(cluster, tmp_path):
    config = composed_config(OVERRIDES)
    targets = batch.batch_targets({"targets": "grid"}, config)
    journal = tmp_path / ROWS_FILE
    killed = []

    def kill_the_worker_node() -> None:
        deadline = time.monotonic() + 300
        while not killed and time.monotonic() < deadline:
            busy = titled(cluster.processes(1), b"ray::_ray_task")
            if busy and journal.is_file() and journal.read_text().count("\n") >= 20:
                cluster.kill_node(1)
                killed.append(busy[0])
            time.sleep(0.05)

    killer = threading.Thread(target=kill_the_worker_node, daemon=True)
    killer.start()
    summary = batch.run_batch(
        config, targets, workers=2, chunk=20, executor="ray", ray_address=cluster.address, directory=tmp_path
    )
    killer.join()
    assert killed, "the worker node never ran a task"
    assert summary["job"].tolist() == list(range(200))
    assert set(summary["status"]) == {"success"}  # the lost targets were solved again on the head
    # retried: the target the node was solving, and the first of each task it had queued (at most the tasks in flight)
    assert 1 <= summary["retried"].notna().sum() <= RAY_TASKS_PER_CPU * 2
    reference = batch.run_batch(config, targets, workers=1)
    kept = [column for column in reference.columns if not any(word in column for word in VARYING)]
    pd.testing.assert_frame_equal(summary[kept], reference[kept])
