"""The paper-ready parts of the sweep report: setup table, compact table with readable labels, log ticks, PDF."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.report.drawing import new_figure
from motionpred.framework.report.report import (
    PDF_FILE,
    key_table,
    readable_label,
    set_log_ticks,
    setup_table,
    write_report,
)
from motionpred.framework.results.provenance import machine, machine_text


@pytest.mark.parametrize(
    ("label", "expected"),
    [
        ("experiment=seed_15dof_dot", "seed 15 DOF DOT"),
        ("experiment=seed_21dof_sqp +experiment=compare_seed", "seed 21 DOF SQP, compare seed"),
        ("trajectory.n_coeffs=5 solver=penalty", "n coeffs 5, solver penalty"),
        ("(30, -50, 10) cm", "(30, -50, 10) cm"),
    ],
)
def test_readable_label(label: str, expected: str) -> None:
    assert readable_label(label) == expected


def summary_of_two() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "job": [0, 1],
            "label": ["solver=penalty", "solver=sqp"],
            "status": ["not_converged", "success"],
            "model": "santos21",
            "solver": ["penalty", "sqp"],
            "target_x": 41.0,
            "target_y": -55.0,
            "target_z": 32.0,
            "eps_cm2": 1e-4,
            "n_time": 43,
            "duration_s": 1.0,
            "max_distance_cm": [0.0332, 0.01],
            "wasted_motion_fraction": [0.13, 0.5],
            "solve_seconds": [0.1, 0.5],
            "versions": "python=3.11.7 numpy=2.4.6",
        }
    )


def test_key_table_is_compact_with_units() -> None:
    table = key_table(summary_of_two())
    assert list(table.columns) == [
        "job",
        "configuration",
        "status",
        "solver",
        "max distance (mm)",
        "wasted motion (%)",
        "solve (s)",
    ]  # model is the same for both jobs: in the setup table, not here
    assert table["configuration"].tolist() == ["solver penalty", "solver SQP"]
    np.testing.assert_allclose(table["max distance (mm)"], [0.332, 0.1])
    np.testing.assert_allclose(table["wasted motion (%)"], [13.0, 50.0])


def test_setup_table_states_the_shared_setup(tmp_path: Path) -> None:
    info = {
        "command": ["motionpred", "-m", "solver=penalty,sqp"],
        "git_commit": "abc123",
        "versions": {"python": "3.11.7", "numpy": "2.4.6"},
        "machine": {"cpu": "Test CPU", "cpus": 2, "system": "Linux 6", "load_1min": 1.5},
    }
    (tmp_path / "sweep_info.json").write_text(json.dumps(info))
    rows = dict(setup_table(tmp_path, summary_of_two()))
    assert rows["target"] == "(41, -55, 32) cm (x forward, y left, z up)"
    assert rows["eps"] == "0.0001 cm^2 (the hand within 0.1 mm of the path)"
    assert rows["instants (n_time)"] == "43" and rows["movement duration"] == "1 s"
    assert rows["model"] == "santos21" and rows["solver"] == "penalty, sqp"
    assert rows["command line"] == "motionpred -m solver=penalty,sqp"
    assert rows["git commit"] == "abc123" and rows["package versions"] == "python=3.11.7 numpy=2.4.6"
    assert rows["machine at the start"] == "Test CPU, 2 CPUs, Linux 6; load average 1.5 (1 min)"
    assert rows["machine at the report"].startswith(machine_text(machine()).split(";")[0])


def test_setup_table_of_targets_gives_their_ranges(tmp_path: Path) -> None:
    summary = summary_of_two().assign(target_x=[20.0, 50.0], target_z=[0.0, 40.0])
    rows = dict(setup_table(tmp_path, summary))
    assert rows["targets"] == "2 targets: x 20 to 50, y -55 to -55, z 0 to 40 cm"


def test_log_ticks_label_a_range_within_one_decade() -> None:
    fig = new_figure(4.0, 3.0)
    ax = fig.add_subplot()
    ax.plot([0, 1], [0.12, 0.9])
    set_log_ticks(ax.yaxis)
    ax.set_ylim(0.12, 0.9)
    fig.canvas.draw()
    labels = [tick.get_text() for tick in ax.get_yticklabels() if 0.12 <= tick.get_position()[1] <= 0.9]
    assert ax.get_yscale() == "log" and labels == ["0.2", "0.5"]


def test_report_writes_a_pdf(tmp_path: Path) -> None:
    path = write_report(tmp_path, summary_of_two(), pdf=True)
    data = (tmp_path / PDF_FILE).read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
    assert b"/Count 2" in data  # the setup page and the metric bars (no design variables: no solve-time plot)
    page = path.read_text()
    assert "<h2>Setup</h2>" in page and "0.0001 cm^2" in page and "solver penalty" in page
    assert "experiment=" not in page
