"""Drawing half of a report in a forked process (motionpred.framework.report.forked) and the batch's figures."""

from __future__ import annotations

import json
import os
import re

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.report import forked, report

needs_fork = pytest.mark.skipif(not forked.can_fork(), reason="no fork here (macOS, Windows, one core or threads)")


@needs_fork
def test_the_first_piece_runs_in_another_process_and_its_result_comes_back() -> None:
    here = os.getpid()
    theirs, mine = forked.in_two_processes(lambda: (os.getpid(), np.arange(70_000).sum()), lambda: os.getpid())
    assert mine == here and theirs[0] != here
    assert theirs[1] == 70_000 * 69_999 // 2  # a result larger than a pipe's buffer comes back whole


@needs_fork
def test_an_error_in_the_child_is_raised_here_after_this_piece_ran() -> None:
    ran = []

    def fails():
        raise UserError("report: the child's one line")

    with pytest.raises(UserError, match="^report: the child's one line$"):
        forked.in_two_processes(fails, lambda: ran.append(True))
    assert ran == [True]


def test_without_fork_both_pieces_run_here_in_turn(monkeypatch) -> None:
    monkeypatch.setattr(forked, "can_fork", lambda: False)
    order = []
    assert forked.in_two_processes(lambda: order.append(1) or "a", lambda: order.append(2) or "b") == ("a", "b")
    assert order == [1, 2]


def target_summary() -> pd.DataFrame:
    grid = np.array([[x, y, z] for x in (30.0, 40.0) for y in (-50.0, -40.0) for z in (10.0, 30.0)])
    return pd.DataFrame(
        {
            "job": range(8),
            "status": ["success"] * 8,
            "target_x": grid[:, 0],
            "target_y": grid[:, 1],
            "target_z": grid[:, 2],
            "solve_seconds": np.linspace(0.1, 0.8, 8),
            "n_design_vars": 84,
            "max_distance_cm": 0.01,
            "displacement": np.linspace(90.0, 130.0, 8),
            "solver": "interior_point",
        }
    )


#: Both ways where this machine can fork (Linux with two cores or more, as CI), the one process elsewhere.
FORK_CASES = [True, False] if forked.can_fork() else [False]


@pytest.mark.parametrize("fork", FORK_CASES)
def test_the_report_has_every_figure_drawn_in_two_processes_or_one(fork, tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(forked, "can_fork", lambda: fork)
    times = np.linspace(0.0, 1.0, 11)
    summary = target_summary().iloc[:2].assign(folder=["0", "1"])
    for folder in ("0", "1"):  # the joint figure (drawn by the forked process) reads each job's trajectory.csv
        (tmp_path / folder).mkdir()
        table = pd.DataFrame({"t": times, "shoulder_flexion_deg": 90 * times, "hand_x_cm": 0.0})
        table.assign(hand_y_cm=0.0, hand_z_cm=0.0).to_csv(tmp_path / folder / "trajectory.csv", index=False)
        (tmp_path / folder / "problem.json").write_text(json.dumps({"model": {"parts": ["shoulder"]}}))
    page = report.write_report(tmp_path, summary).read_text()
    # the figures of both halves are on the page, in the report's order, each file written
    names = ["report_metrics.png", "report_solve_time.png", "report_joints.png", "report_targets.png"]
    assert [page.index(f'src="{name}"') for name in names] == sorted(page.index(f'src="{name}"') for name in names)
    for name in names:
        assert (tmp_path / name).stat().st_size > 10_000
    assert "Joint trajectories per configuration" in page


@pytest.mark.skipif(not forked.can_fork(), reason="no fork here (macOS, Windows, one core or threads)")
def test_a_batch_report_drawn_in_two_processes_is_the_one_drawn_in_one(tmp_path, monkeypatch) -> None:
    times = np.linspace(0.0, 1.0, 11)
    summary = target_summary().assign(folder=[str(job) for job in range(8)])
    pages = {}
    for fork in (True, False):
        folder = tmp_path / f"fork_{fork}"
        for job in range(8):  # the joint, snapshot and convergence figures read each target's files
            (folder / str(job)).mkdir(parents=True)
            table = pd.DataFrame({"t": times, "shoulder_flexion_deg": (10 + job) * times, "hand_x_cm": 0.0})
            table.assign(hand_y_cm=0.0, hand_z_cm=0.0).to_csv(folder / str(job) / "trajectory.csv", index=False)
            (folder / str(job) / "problem.json").write_text(json.dumps({"model": {"parts": ["shoulder"]}}))
            trace = [{"iteration": k, "objective": 9.0 - k, "infeasibility": 10.0**-k, "step": 1.0} for k in range(5)]
            (folder / str(job) / "result.json").write_text(json.dumps({"convergence": trace}))
        (folder / report.BATCH_INFO_FILE).write_text("{}")
        monkeypatch.setattr(forked, "can_fork", lambda fork=fork: fork)
        page = report.write_report(folder, summary).read_text()
        pages[fork] = [line for line in page.splitlines() if line.startswith("<figure>")]
        figures = {path.name: path.read_bytes() for path in folder.glob("report_*.png")}
        assert sorted(figures) == ["report_convergence.png", "report_joints.png", "report_targets.png"]
        pages[fork, "figures"] = figures
    # the same figures in the same order on the page, and the same pixels, from either split
    assert pages[True] == pages[False] and len(pages[True]) == 3
    assert pages[True, "figures"] == pages[False, "figures"]


def test_a_small_batch_report_leaves_out_solve_time_against_size_and_metric_bars(tmp_path) -> None:
    (tmp_path / report.BATCH_INFO_FILE).write_text("{}")
    (tmp_path / "report_solve_time.png").write_bytes(b"an earlier report's figure")
    page = report.write_report(tmp_path, target_summary()).read_text()
    assert 'src="report_solve_time.png"' not in page and not (tmp_path / "report_solve_time.png").exists()
    assert 'src="report_metrics.png"' not in page and 'src="report_targets.png"' in page
    # the compact table still lists every target's displacement and solve time: 90 + 40 k / 7, 0.1 + 0.1 k
    rows = re.findall(r"<td>(\d)</td>\s*<td>job \d</td>.*?<td>([\d.]+)</td>\s*<td>([\d.]+)</td>\s*</tr>", page, re.S)
    assert [(int(job), float(shown), float(solve)) for job, shown, solve in rows] == [
        (k, float(f"{90 + 40 * k / 7:.4g}"), round(0.1 + 0.1 * k, 1)) for k in range(8)
    ]


def test_a_large_batch_report_keeps_its_metric_histograms(tmp_path, monkeypatch) -> None:
    (tmp_path / report.BATCH_INFO_FILE).write_text("{}")
    monkeypatch.setattr(report, "MAX_BARS", 4)
    page = report.write_report(tmp_path, target_summary()).read_text()
    assert 'src="report_metrics.png"' in page and "Distribution of each metric over the 8 finished jobs" in page
    assert 'src="report_solve_time.png"' not in page
