"""The torque figure of a run: each body part's joint torques over the movement, beside the joints' strength."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from motionpred.framework.report.drawing import new_figure, save_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from motionpred.framework.run_record import Run

#: The file the figure is written to, beside result.json.
TORQUE_FILE = "torques.png"


def torque_figure(run: Run) -> Figure:
    """One panel per body part: its joints' torques (N m; N for prismatic joints) against time (s), the dashed
    lines at +- each joint's strength, the title naming the subject and the load. The run's problem must carry the
    body's dynamics (:func:`write_torque_plot` draws only such a run)."""
    problem = run.problem
    dynamics = problem.context.dynamics
    if dynamics is None:
        raise ValueError("torque_figure needs a run whose problem carries the body's dynamics (context.dynamics)")
    model = problem.model
    samples = problem.samples(run.result.z)
    tau = dynamics.torques(samples.q[0], samples.q[1], samples.q[2])
    seconds = problem.context.times * dynamics.duration
    parts = list(dict.fromkeys(model.parts))
    fig = new_figure(4.0 * len(parts), 3.4)
    for column, part in enumerate(parts, start=1):
        ax = fig.add_subplot(1, len(parts), column)
        for index in (i for i, name in enumerate(model.parts) if name == part):
            (line,) = ax.plot(seconds, tau[:, index], label=model.joint_names[index])
            for sign in (1.0, -1.0):
                ax.axhline(sign * dynamics.strength[index], color=line.get_color(), linestyle=":", linewidth=0.8)
        limit = max(np.abs(tau[:, [i for i, name in enumerate(model.parts) if name == part]]).max() * 1.3, 1e-3)
        ax.set_ylim(-limit, limit)
        ax.set_title(part)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("torque (N m; N for sliding joints)")
        ax.legend(fontsize=6)
    who = dynamics.subject
    subject = f"{who.sex}, {who.mass_kg:g} kg, {who.stature_cm:g} cm" if who is not None else "the URDF's inertials"
    fig.suptitle(f"{model.label}: joint torques ({subject}; load {dynamics.load.mass_kg:g} kg); dotted: strength")
    return fig


def write_torque_plot(directory: Path, run: Run) -> Path | None:
    """Write torques.png into ``directory`` where the run carries the body's dynamics; its path, else None."""
    if run.problem.context.dynamics is None:
        return None
    return save_figure(torque_figure(run), Path(directory) / TORQUE_FILE)
