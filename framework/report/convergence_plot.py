"""The convergence figure: objective, infeasibility and step per iteration, from result.json's ``convergence``.

Each solver that reports its iterations (:class:`motionpred.framework.solver.Iteration`, through the
callback of :meth:`motionpred.framework.solver.Solver.solve`) leaves, for the attempt the solve strategy
kept, a trace in result.json: a list of ``{"iteration", "objective", "infeasibility", "step"}``.
:func:`convergence_figure` draws such traces side by side; :func:`sweep_convergence_figure` reads them
from the job folders of a sweep or batch for its report.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator
from motionpred.framework.report.drawing import fixed_margins, new_figure
from motionpred.framework.results.files import RESULT_FILE

#: Traces drawn at most (the first jobs in the summary's order).
MAX_TRACES = 8
#: The quantities drawn, with their axis labels; log axes for all but the objective.
PANELS = (
    ("objective", "objective", False),
    ("infeasibility", "infeasibility (the solver's own measure)", True),
    ("step", "step (max norm)", True),
)


def convergence_figure(traces: Sequence[tuple[str, Sequence[Mapping[str, Any]]]]) -> Figure | None:
    """One panel per quantity of :data:`PANELS` against the iteration, one line per labelled trace.

    Parameters
    ----------
    traces : sequence of (str, sequence of mapping)
        A label and result.json's ``convergence`` list for each run; empty traces are left out.

    Returns
    -------
    Figure or None
        None where no trace has an entry.
    """
    drawn = [(label, trace) for label, trace in traces if trace]
    if not drawn:
        return None
    fig = new_figure(12.0, 3.8)
    axes = fig.subplots(1, len(PANELS))
    for ax, (key, label, logarithmic) in zip(axes, PANELS):
        positive = False
        for index, (name, trace) in enumerate(drawn):
            iterations = np.array([entry["iteration"] for entry in trace], dtype=float)
            values = np.array([np.nan if entry[key] is None else entry[key] for entry in trace], dtype=float)
            if logarithmic:
                values = np.where(values > 0, values, np.nan)  # a zero (feasible, no step) has no place on a log axis
                positive = positive or bool(np.any(np.isfinite(values)))
            ax.plot(iterations, values, color=f"C{index % 10}", linewidth=1.2, label=name)
        if positive:
            ax.set_yscale("log")
            # Decades only, labelled 1e-08 rather than in mathtext: a trace falls through ten or more
            # decades, and their minor ticks and mathtext labels were most of the figure's drawing time.
            ax.yaxis.set_major_locator(LogLocator(base=10.0, numticks=8))
            ax.yaxis.set_minor_locator(NullLocator())
            ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        ax.set_xlabel("iteration")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Convergence of the attempt kept")
    fixed_margins(fig, left=0.8, right=0.2, top=0.5, bottom=0.6, wspace=0.35)
    return fig


def sweep_convergence_figure(sweep_dir: Path, finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """The convergence figure of the first :data:`MAX_TRACES` finished jobs with a trace, and its caption."""
    if "folder" not in finished.columns:
        return None
    traces: list[tuple[str, list[dict[str, Any]]]] = []
    for _, row in finished.iterrows():
        path = Path(sweep_dir) / str(row["folder"]) / RESULT_FILE
        try:
            trace = json.loads(path.read_text(encoding="utf-8")).get("convergence") or []
        except (OSError, ValueError):
            continue
        if trace:
            traces.append((str(row.get("label", row.get("job", len(traces)))), trace))
        if len(traces) == MAX_TRACES:
            break
    fig = convergence_figure(traces)
    if fig is None:
        return None
    return fig, f"Objective, infeasibility and step per iteration of the first {len(traces)} jobs (the attempt kept)"
