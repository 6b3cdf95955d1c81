"""The convergence figure (framework/report/convergence_plot.py) and result.json's convergence trace."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from motionpred.framework.cli.main import predict
from motionpred.framework.report.convergence_plot import convergence_figure, sweep_convergence_figure
from motionpred.framework.testing import composed_config

TRACE = [
    {"iteration": 0, "objective": 4.0, "infeasibility": 1.0, "step": 0.0},
    {"iteration": 1, "objective": 2.0, "infeasibility": 1e-2, "step": 0.5},
    {"iteration": 2, "objective": 1.5, "infeasibility": 0.0, "step": 1e-3},
]


def test_each_panel_draws_its_quantity_per_iteration() -> None:
    fig = convergence_figure([("run a", TRACE), ("empty", [])])
    axes = fig.axes
    assert [ax.get_ylabel().split(" ")[0] for ax in axes] == ["objective", "infeasibility", "step"]
    assert [len(ax.lines) for ax in axes] == [1, 1, 1]  # the empty trace is left out
    x, y = axes[0].lines[0].get_data()
    np.testing.assert_array_equal(x, [0, 1, 2])
    np.testing.assert_array_equal(y, [4.0, 2.0, 1.5])
    _, infeasibility = axes[1].lines[0].get_data()
    np.testing.assert_array_equal(infeasibility, [1.0, 1e-2, np.nan])  # a zero has no place on the log axis
    assert [ax.get_yscale() for ax in axes] == ["linear", "log", "log"]
    assert convergence_figure([("empty", [])]) is None


def test_log_panels_label_their_decades_in_plain_numbers() -> None:
    fig = convergence_figure([("run a", TRACE)])
    infeasibility = fig.axes[1]
    fig.canvas.draw()
    ticks = infeasibility.yaxis.get_majorticklocs()
    shown = [t for t in ticks if infeasibility.get_ylim()[0] <= t <= infeasibility.get_ylim()[1]]
    np.testing.assert_allclose(shown, [1e-2, 1e-1, 1.0])  # the trace's 1e-2 .. 1 spans these decades
    labels = [infeasibility.yaxis.get_major_formatter()(t, 0) for t in shown]
    assert labels == ["0.01", "0.1", "1"]  # no mathtext
    assert list(infeasibility.yaxis.get_minorticklocs()) == []


def test_the_default_run_writes_a_trace_and_a_sweep_draws_it(tmp_path: Path) -> None:
    config = composed_config(["plots=false", "n_time=15"])
    outcome = predict(config, tmp_path / "job0")
    trace = json.loads((tmp_path / "job0" / "result.json").read_text())["convergence"]
    assert len(trace) == outcome["metrics"]["iterations"] + 1  # the start, then each iteration
    assert np.isclose(trace[-1]["objective"], outcome["metrics"]["objective"], rtol=1e-6)
    assert trace[-1]["infeasibility"] < trace[0]["infeasibility"]
    finished = pd.DataFrame({"folder": ["job0", "missing"], "label": ["seed", "gone"], "status": ["success"] * 2})
    fig, caption = sweep_convergence_figure(tmp_path, finished)
    assert len(fig.axes[0].lines) == 1 and caption.endswith("of the first 1 jobs (the attempt kept)")
    assert sweep_convergence_figure(tmp_path, finished.drop(columns="folder")) is None
