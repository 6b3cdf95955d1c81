"""The torque figure: one panel per body part, the lines the run's torques."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from motionpred.framework.report.torque_plots import torque_figure, write_torque_plot
from motionpred.framework.testing import random_design, small_problem

pytest.importorskip("pinocchio")


def test_torque_figure_draws_each_part_and_writes_a_png(tmp_path) -> None:
    problem = small_problem()
    z = random_design(problem, seed=2, scale=0.5)
    run = SimpleNamespace(problem=problem, result=SimpleNamespace(z=z))
    fig = torque_figure(run)
    assert [ax.get_title() for ax in fig.axes] == ["shoulder", "elbow", "wrist"]
    samples = problem.samples(z)
    tau = problem.context.dynamics.torques(samples.q[0], samples.q[1], samples.q[2])
    for joint, ax in enumerate(fig.axes):
        np.testing.assert_allclose(ax.lines[0].get_ydata(), tau[:, joint], rtol=1e-12)
    path = write_torque_plot(tmp_path, run)
    assert path == tmp_path / "torques.png" and path.stat().st_size > 1000
    problem.context = SimpleNamespace(dynamics=None)
    assert write_torque_plot(tmp_path / "none", run) is None
