"""A batch target's summary record: the fields of result.json that a summary row reads, the same values."""

from __future__ import annotations

import numpy as np
from motionpred.framework.results.aggregate import flatten_result
from motionpred.framework.results.files import result_record, summary_record
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config


def test_the_summary_record_is_result_jsons_part_a_row_reads() -> None:
    config = composed_config(["n_time=9", "solver=scipy_slsqp", "plots=false", "target=[35,-40,20]"])
    solved = run(config)
    metrics = compute_metrics(solved, dense_trajectory(solved))
    full, summary = result_record(solved, metrics, config), summary_record(solved, metrics, config)
    keys = ["status", "success", "solver_status", "message", "plugins", "metrics", "target"]
    assert list(summary) == keys
    assert all(summary[key] == full[key] for key in keys[:-1])
    np.testing.assert_array_equal(summary["target"], full["target"])
    assert flatten_result(summary) == flatten_result(full)
    # result.json keeps its order of fields: the row's first, the postures, design and trace before the target
    assert list(full)[:6] == keys[:6] and list(full).index("target") == list(full).index("convergence") + 1
