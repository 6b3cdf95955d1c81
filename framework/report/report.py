"""The report of a sweep: report.html with its PNG figures beside it.

It is built from a summary table (:func:`motionpred.framework.results.aggregate.collect_summary`, or any
table of flattened result records, :func:`motionpred.framework.results.aggregate.flatten_result`) and,
where the table has a ``folder`` column, from each job's own files in that folder
(trajectory.csv, problem.json, .hydra/config.yaml):

* a table of the key metrics per configuration (one job = one configuration);
* metric bars per configuration (histograms over the jobs past :data:`MAX_BARS` of them):
  largest distance to the path, displacement, arm reversals, wasted motion, trunk range,
  solve time (the realism metrics are defined in docs/realism.md);
* solve time against the number of design variables;
* joint trajectories of the configurations side by side on a common scale (one row per
  body part, the same y-limits across the configurations) and posture snapshot overlays
  (the first :data:`MAX_PANELS` finished jobs; a batch, one configuration for many targets,
  overlays its targets' joint trajectories on one span and snapshots :data:`MAX_BATCH_SNAPSHOTS`
  of them);
* trunk range and trunk net change against the reach ratio, where the jobs' targets lie
  at several reach ratios (:func:`reach_figure`);
* a map of the targets coloured by outcome and solve time, where the table has the
  columns ``target_x``, ``target_y``, ``target_z`` (cm).
* where the jobs cross configurations with targets (``motor_model=jerk reach=ahead_070``), the
  configurations ranked by the literature criteria met over the targets, and their hand-speed and
  arm joint-velocity profiles side by side (:mod:`motionpred.framework.report.model_ranking`).

Figures are drawn on Agg canvases (no screen) through :mod:`motionpred.framework.report.drawing`.
"""

from __future__ import annotations

import html
import json
import textwrap
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pandas as pd
import yaml
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter
from motionpred.framework.errors import UserError
from motionpred.framework.model import BODY_PARTS, KinematicModel
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.convergence_plot import sweep_convergence_figure
from motionpred.framework.report.drawing import (
    PATH_COLOR,
    SNAPSHOT_TIMES,
    TARGET_MARKER,
    add_3d_axes,
    draw_postures,
    fixed_margins,
    new_figure,
    part_legend_handles,
    posture_points,
    save_figure,
)
from motionpred.framework.report.forked import in_two_processes
from motionpred.framework.report.model_ranking import profiles_figure, ranking_html
from motionpred.framework.report.viewer import sweep_viewer_jobs, viewer_embed, write_sweep_viewer
from motionpred.framework.results.aggregate import (
    CRASHED,
    MISSING,
    SUMMARY_FILE,
    job_config,
    read_sweep_info,
    status_counts,
)
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.results.files import PROBLEM_FILE, TRAJECTORY_FILE
from motionpred.framework.results.provenance import machine, machine_text, versions_text

REPORT_FILE = "report.html"
#: Configurations drawn side by side in the joint and snapshot figures.
MAX_PANELS = 8
#: A batch's targets overlaid in its joint figure (one configuration: one span, a line per target and joint).
MAX_OVERLAID = 40
#: A batch's targets drawn in its snapshot figure, spread over the batch's order.
MAX_BATCH_SNAPSHOTS = 4
#: Past this many finished jobs the metric bars become histograms.
MAX_BARS = 40
#: Metrics of the bar figure: column, axis label, factor from the column's unit to the label's.
BAR_METRICS: tuple[tuple[str, str, float], ...] = (
    ("max_distance_cm", "max distance to path (mm)", 10.0),
    ("displacement", "displacement", 1.0),
    ("reversals_arm", "arm reversals\n(swings >= threshold)", 1.0),
    ("wasted_motion_fraction", "wasted motion\n(% of travel)", 100.0),
    ("trunk_range_deg", "trunk range (deg)", 1.0),
    ("solve_seconds", "solve time (s)", 1.0),
)
#: The compact key-metric table: column, heading with unit, factor from the column's unit. The plugin
#: columns appear only where the jobs differ in them (else in the setup table); summary.csv has every metric.
TABLE_COLUMNS: tuple[tuple[str, str, float], ...] = (
    ("job", "job", 1.0),
    ("label", "configuration", 1.0),
    ("status", "status", 1.0),
    ("model", "model", 1.0),
    ("trajectory", "trajectory", 1.0),
    ("objectives", "objective", 1.0),
    ("solver", "solver", 1.0),
    ("n_design_vars", "design variables", 1.0),
    ("max_distance_cm", "max distance (mm)", 10.0),
    ("max_violation", "max violation (cm^2)", 1.0),
    ("displacement", "displacement (rad^2)", 1.0),
    ("reversals_arm", "arm reversals", 1.0),
    ("wasted_motion_fraction", "wasted motion (%)", 100.0),
    ("trunk_range_deg", "trunk range (deg)", 1.0),
    ("trunk_leans", "trunk leans", 1.0),
    ("peak_speed_deg_s", "peak joint speed (deg/s)", 1.0),
    ("criteria_met", "criteria met", 1.0),
    ("criteria_checked", "criteria checked", 1.0),
    ("iterations", "iterations", 1.0),
    ("solve_seconds", "solve (s)", 1.0),
    ("score", "score", 1.0),
)
#: Columns of :data:`TABLE_COLUMNS` left out of the compact table where every job has the same value.
SETUP_COLUMNS = ("model", "trajectory", "objectives", "solver")
#: Words of experiment names and overrides as a reader writes them.
READABLE_WORDS = {"dof": "DOF", "dot": "DOT", "sqp": "SQP", "ipopt": "IPOPT"}
#: The info file a batch writes (``motionpred.framework.run.batch.driver.BATCH_INFO_FILE``; report/ does not import run/).
BATCH_INFO_FILE = "batch_info.json"
PDF_FILE = "report.pdf"
#: Distinct reach ratios from which the report plots trunk motion against the reach ratio.
MIN_REACH_RATIOS = 3
#: Target directions up to which the reach figure joins each direction's points by a line.
MAX_DIRECTIONS = 6
#: Heights up to which a target map draws one top view per height.
MAX_LEVELS = 6
TARGET_CMAP = "viridis"
FINISHED = ("success", "not_converged")
STATUS_COLORS = {
    "success": "#4c72b0",
    "not_converged": "#dd8452",
    "error": "#c44e52",
    CRASHED: "#8c1d40",
    MISSING: "#7f7f7f",
}
OPTUNA_RESULTS = "optimization_results.yaml"
#: The figures drawn in a forked process while this one draws the others: the two that read every job's trajectory
#: (about half of a report's drawing time).
FORKED_FIGURES = ("report_joints.png", "report_snapshots.png")
#: A batch's figures drawn in the forked process. Its joint figure overlays its targets and its snapshots are
#: four panels, so the two are no longer half of its drawing time: with the convergence figure (and the metric
#: histograms past :data:`MAX_BARS` targets) each process draws about half.
BATCH_FORKED_FIGURES = ("report_metrics.png", "report_joints.png", "report_convergence.png")


def write_report(sweep_dir: Path, summary: pd.DataFrame, pdf: bool = False) -> Path:
    """Write ``<sweep_dir>/report.html`` and its figures (``report_*.png``) from a summary table.

    Parameters
    ----------
    sweep_dir : Path
        Where the report goes; the ``folder`` column of ``summary``, if any, is relative to it.
    summary : DataFrame
        One row per job: at least ``status``; the metric columns of result.json
        (``max_distance_cm``, ``displacement``, ``reversals_arm``, ``wasted_motion_fraction``,
        ``trunk_range_deg``, ``solve_seconds``, ``n_design_vars``, ...) for the figures that use them; ``label``
        (else the job number names a row), ``folder``, ``target_x/y/z`` optionally.
    pdf : bool
        Also write ``report.pdf`` (matplotlib's PDF backend): a page with the setup and the compact
        table, then one page per figure.

    Returns
    -------
    Path
        The report.html written.
    """
    sweep_dir = Path(sweep_dir)
    summary = summary.copy()
    if "label" not in summary.columns:
        summary["label"] = [f"job {job}" for job in summary.get("job", pd.Series(range(len(summary))))]
    finished = summary[summary["status"].isin(FINISHED)] if "status" in summary.columns else summary
    makers: list[tuple[str, Callable[[], tuple[Figure, str] | None]]] = [
        ("report_metrics.png", lambda: metric_bars(finished)),
        ("report_solve_time.png", lambda: solve_time_figure(finished)),
        ("report_joints.png", lambda: joints_figure(sweep_dir, finished)),
        ("report_snapshots.png", lambda: snapshots_figure(sweep_dir, finished)),
        ("report_reach.png", lambda: reach_figure(finished)),
        ("report_targets.png", lambda: target_map(summary)),
        ("report_convergence.png", lambda: sweep_convergence_figure(sweep_dir, finished)),
        ("report_ranking_profiles.png", lambda: profiles_figure(sweep_dir, summary)),
    ]
    forked_names: tuple[str, ...] = FORKED_FIGURES
    if is_batch(sweep_dir):
        makers = [(name, (lambda: None) if batch_leaves_out(name, finished) else make) for name, make in makers]
        forked_names = BATCH_FORKED_FIGURES
    if pdf:  # the PDF's pages are the figures themselves: all drawn here
        outcomes = draw_figures(sweep_dir, makers, keep=True)
    else:
        forked = [maker for maker in makers if maker[0] in forked_names]
        here = [maker for maker in makers if maker[0] not in forked_names]
        theirs, mine = in_two_processes(
            lambda: draw_figures(sweep_dir, forked, keep=False), lambda: draw_figures(sweep_dir, here, keep=False)
        )
        outcomes = {**theirs, **mine}
    figures: list[tuple[str, str]] = []  # (file name, caption) of each figure drawn, in the makers' order
    drawn: list[Figure] = []  # the figures themselves, where kept (for the PDF)
    for name, _ in makers:
        outcome = outcomes[name]
        if outcome is not None:
            caption, figure = outcome
            figures.append((name, caption))
            if figure is not None:
                drawn.append(figure)
    setup = setup_table(sweep_dir, summary)
    page = report_html(sweep_dir, summary, figures, setup)
    if sweep_viewer_jobs(sweep_dir):
        page = page.replace("</body>", f"{viewer_embed(write_sweep_viewer(sweep_dir).name)}</body>")
    path = sweep_dir / REPORT_FILE
    write_atomic(path, lambda stream: stream.write(page))
    if pdf:
        write_atomic(sweep_dir / PDF_FILE, lambda stream: write_pdf(stream, summary, setup, drawn), mode="wb")
    return path


def batch_leaves_out(name: str, finished: pd.DataFrame) -> bool:
    """Whether a batch's report leaves out the figure ``name`` (a file name) for these finished jobs.

    A batch is one configuration with one problem size: its solve times against the number of design
    variables are one column of points, and up to :data:`MAX_BARS` targets the metric bars repeat, a
    bar per target, the compact table's rows (past that they are histograms, which the table is not).
    """
    return name == "report_solve_time.png" or (name == "report_metrics.png" and len(finished) <= MAX_BARS)


def draw_figures(
    sweep_dir: Path, makers: list[tuple[str, Callable[[], tuple[Figure, str] | None]]], keep: bool
) -> dict[str, tuple[str, Figure | None] | None]:
    """Draw and save each figure of ``makers`` (file name, maker) in ``sweep_dir``.

    Returns, by file name, the caption and (where ``keep``) the figure, or None for a figure that
    does not apply, whose file from an earlier report is removed. Without ``keep`` each figure is
    closed once saved and the result pickles (:func:`~motionpred.framework.report.forked.in_two_processes`).
    """
    outcomes: dict[str, tuple[str, Figure | None] | None] = {}
    for name, make in makers:
        made = make()
        if made is None:
            (sweep_dir / name).unlink(missing_ok=True)  # an earlier report's figure that no longer applies
            outcomes[name] = None
            continue
        save_figure(made[0], sweep_dir / name)
        outcomes[name] = (made[1], made[0] if keep else None)
    return outcomes


def write_pdf(stream: Any, summary: pd.DataFrame, setup: list[tuple[str, str]], figures: list[Figure]) -> None:
    """The report as a PDF on ``stream``: :func:`setup_page`, then one figure a page."""
    from matplotlib.backends.backend_pdf import PdfPages

    with PdfPages(stream) as document:
        for fig in [setup_page(summary, setup), *figures]:
            document.savefig(fig)


def setup_page(summary: pd.DataFrame, setup: list[tuple[str, str]]) -> Figure:
    """The PDF's first page (A4 landscape or taller): the setup rows, then the compact table (first 40 jobs)."""
    table = key_table(summary).head(40)
    width, line = 11.7, 0.22
    height = max(8.3, 1.4 + line * len(setup) + 0.25 * (len(table) + 1) + 0.6)
    page = new_figure(width, height)
    page.text(0.4 / width, 1.0 - 0.4 / height, "motionpred report", fontsize=14, weight="bold", va="top")
    y = 1.0 - 0.9 / height
    for name, value in setup:
        page.text(0.4 / width, y, name, fontsize=8, weight="bold", va="top")
        page.text(2.4 / width, y, textwrap.shorten(value, 130), fontsize=8, va="top")
        y -= line / height
    if len(table.columns) and len(table):
        cells = [[_cell(value) for value in row] for row in table.itertuples(index=False)]
        ax = page.add_axes((0.4 / width, 0.4 / height, 1.0 - 0.8 / width, y - 0.3 / height - 0.4 / height))
        ax.axis("off")
        headings = ["\n".join(textwrap.wrap(heading, 14)) for heading in table.columns]
        drawn = ax.table(cellText=cells, colLabels=headings, loc="upper center", cellLoc="right")
        drawn.auto_set_font_size(False)
        drawn.set_fontsize(6)
        drawn.auto_set_column_width(list(range(len(table.columns))))
        for (row, _), cell in drawn.get_celld().items():
            if row == 0:
                cell.set_height(cell.get_height() * 2.2)
    return page


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "" if not np.isfinite(value) else _number(value)
    text = str(value)
    return text if len(text) <= 40 else text[:39] + "..."


def metric_bars(finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """One panel per metric of :data:`BAR_METRICS`: a bar per job, or a histogram past :data:`MAX_BARS` jobs."""
    metrics = [entry for entry in BAR_METRICS if entry[0] in finished.columns]
    if finished.empty or not metrics:
        return None
    count = len(finished)
    histogram = count > MAX_BARS
    width = 10.0 if histogram else max(8.0, 3.0 + 0.45 * count)
    fig = new_figure(width, 2.1 * len(metrics) + 0.8)
    colors = [STATUS_COLORS.get(status, "#7f7f7f") for status in finished.get("status", ["success"] * count)]
    positions = np.arange(count)
    for index, (column, label, factor) in enumerate(metrics):
        ax = fig.add_subplot(len(metrics), 1, index + 1)
        values = pd.to_numeric(finished[column], errors="coerce").to_numpy(dtype=float) * factor
        if histogram:
            ax.hist(values[np.isfinite(values)], bins=30, color=STATUS_COLORS["success"])
            ax.set_ylabel("jobs")
            ax.set_xlabel(label.replace("\n", " "))
        else:
            ax.bar(positions, np.nan_to_num(values), color=colors)
            eps = finished["eps_cm2"].unique() if "eps_cm2" in finished.columns else []
            if column == "max_distance_cm" and len(eps) == 1:
                ax.axhline(10.0 * np.sqrt(float(eps[0])), color="r", ls="--", lw=1, label="sqrt(eps)")
                ax.legend(fontsize=7, loc="upper left")
            ax.set_ylabel(label, fontsize=8)
            # The panels share the jobs: their names under the last one only, and no ticks above it (each
            # tick is a few artists, and the ticks were a large part of this figure's drawing time).
            if index == len(metrics) - 1:
                ax.set_xticks(positions)
                ax.set_xticklabels(_tick_labels(finished), fontsize=7)
            else:
                ax.set_xticks([])
        ax.grid(alpha=0.3, axis="y")
    if not histogram:
        fig.axes[-1].set_xlabel("job (configurations in the table)")
        fig.legend(
            handles=[Line2D([], [], color=STATUS_COLORS[s], lw=6, label=s.replace("_", " ")) for s in FINISHED],
            loc="upper right",
            fontsize=8,
            frameon=False,
        )
    fig.suptitle("Metrics per configuration" if not histogram else f"Metrics over {count} jobs")
    fixed_margins(
        fig, left=1.3, right=0.3, top=0.6, bottom=1.0 if not histogram else 0.6, hspace=0.3 if not histogram else 0.6
    )
    caption = (
        "Metrics per configuration (bars: orange = stopped without meeting the solver's tolerance)"
        if not histogram
        else f"Distribution of each metric over the {count} finished jobs"
    )
    return fig, caption


def solve_time_figure(finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Solve time (s) against the number of design variables, one colour per solver."""
    if finished.empty or not {"solve_seconds", "n_design_vars"} <= set(finished.columns):
        return None
    fig = new_figure(7.0, 4.5)
    ax = fig.add_subplot(1, 1, 1)
    solvers = finished["solver"].fillna("?") if "solver" in finished.columns else pd.Series("?", index=finished.index)
    groups = finished.groupby(solvers)
    for index, (solver, group) in enumerate(groups):
        for status, marker in (("success", "o"), ("not_converged", "x")):
            part = group[group["status"] == status] if "status" in group.columns else group
            if not part.empty:
                ax.scatter(
                    part["n_design_vars"],
                    part["solve_seconds"],
                    color=f"C{index}",
                    marker=marker,
                    label=f"{solver} ({status.replace('_', ' ')})",
                )
    times = pd.to_numeric(finished["solve_seconds"], errors="coerce")
    if times.min() > 0 and times.max() > 10 * times.min():
        set_log_ticks(ax.yaxis)
    ax.set_xlabel("design variables")
    ax.set_ylabel("solve time (s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Solve time against problem size")
    fixed_margins(fig, left=0.8, right=0.2, top=0.5, bottom=0.6)
    return fig, "Solve time against the number of design variables (o: success, x: not converged)"


def set_log_ticks(axis: Any) -> None:
    """A log scale on ``axis`` labelled at 1, 2 and 5 times each power of ten (``0.05``, ``0.1``, ``0.2``, ...).

    matplotlib's default labels only the powers of ten, so a range within one decade shows one
    label or none.
    """
    axis.axes.set_yscale("log") if axis is axis.axes.yaxis else axis.axes.set_xscale("log")
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(np.arange(2.0, 10.0))))
    axis.set_minor_formatter(NullFormatter())


def joints_figure(sweep_dir: Path, finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Joint trajectories of the first :data:`MAX_PANELS` finished jobs, time in seconds, on shared axes.

    One row per body part, the jobs side by side along it, each over its own time span in
    seconds: one axes per row, so a joint's excursion reads on the same scale in every
    configuration, and the rows share the time axis. Revolute joints are in deg; where the
    models give a part prismatic joints (cm) too, those are dashed, on a right-hand axis.
    A joint keeps one colour in every job (distinct within its row); each row has one legend,
    beside the row. A job without joints of a row's part leaves its span empty, with a note.
    (One axes per row rather than per job and row: a figure of 8 jobs draws about 6 axes, not 48,
    most of the report's drawing time.)

    A batch (:func:`is_batch`: one configuration, many targets) has no configurations to set side
    by side: its first :data:`MAX_OVERLAID` targets share one time span, one line per target and
    joint in the joint's colour, so a row shows how a joint's course spreads over the targets.
    """
    overlaid = is_batch(sweep_dir)
    jobs = _jobs_with_files(sweep_dir, finished, MAX_OVERLAID if overlaid else MAX_PANELS)
    if not jobs:
        return None
    tables = [read_trajectory(folder) for _, folder in jobs]
    groups = [_joint_groups(table, _parts(folder)) for table, (_, folder) in zip(tables, jobs)]
    keys = _part_order(groups)
    rows = list(dict.fromkeys(part for part, _ in keys))  # one row per part; a second unit on a right axis
    units = {part: [unit for key_part, unit in keys if key_part == part] for part in rows}
    names = {part: [name for unit in units[part] for name in _joint_names(groups, (part, unit))] for part in rows}
    colors = {part: dict(zip(names[part], distinct_colors(len(names[part])))) for part in rows}
    durations = [_duration(row) for row, _ in jobs]
    span = max(durations)
    gap = 0.12 * span
    starts = [0.0 if overlaid else index * (span + gap) for index in range(len(jobs))]
    spans = 1 if overlaid else len(jobs)
    legend_columns = {part: 2 if len(names[part]) > 6 else 1 for part in rows}
    panel_w, row_h, left, top, bottom = 2.6, 1.55, 0.9, 0.95, 0.55
    right = 0.6 + 1.9 * max(legend_columns.values())  # room for the legends beside the rows
    width, height = left + (2 * panel_w if overlaid else panel_w * spans) + right, top + row_h * len(rows) + bottom
    fig = new_figure(width, height)
    grid = fig.add_gridspec(
        len(rows), 1, left=left / width, right=1.0 - right / width, top=1.0 - top / height, bottom=bottom / height
    )
    grid.update(hspace=0.18)
    first = fig.add_subplot(grid[0, 0])  # the rows share its time axis
    for line, part in enumerate(rows):
        ax = fig.add_subplot(grid[line, 0], sharex=first) if line else first
        axes = {units[part][0]: ax}
        if len(units[part]) > 1:  # prismatic and revolute joints of one part (models differ): cm on the right
            axes[units[part][1]] = ax.twinx()
            axes[units[part][1]].set_ylabel(f"{part} ({units[part][1]})", fontsize=8)
            axes[units[part][1]].tick_params(labelsize=6)
        handles = []
        # One LineCollection per joint and unit, a segment per job: the line artists were a large part of
        # this figure's drawing time (a batch of 8 targets drew 168 lines, now 21 collections).
        curves: dict[tuple[str, str], list[np.ndarray]] = {}
        for (row, _), table, grouped, start, duration in zip(jobs, tables, groups, starts, durations):
            if not any((part, unit) in grouped for unit in units[part]):
                ax.text(
                    start + duration / 2,
                    0.5,
                    f"no {part} joints",
                    transform=ax.get_xaxis_transform(),
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="0.4",
                )
                continue
            seconds = start + table["t"].to_numpy(dtype=float) * duration
            for unit in units[part]:
                for name in grouped.get((part, unit), []):
                    curve = np.column_stack([seconds, table[name].to_numpy(dtype=float)])
                    curves.setdefault((unit, _joint_name(name)), []).append(curve)
        for (unit, joint), segments in curves.items():
            axes[unit].add_collection(
                LineCollection(
                    segments,
                    colors=colors[part][joint],
                    linewidths=0.8 if overlaid else 1.1,
                    linestyles="-" if unit == units[part][0] else "--",
                    alpha=0.7 if overlaid else 1.0,
                )
            )
        for unit_axes in axes.values():
            unit_axes.autoscale_view()
        for unit in units[part]:
            style = "-" if unit == units[part][0] else "--"
            suffix = f" ({unit}, right)" if unit != units[part][0] else ""
            handles += [
                Line2D([], [], color=colors[part][joint], lw=1.5, ls=style, label=joint + suffix)
                for joint in _joint_names(groups, (part, unit))
            ]
        for start in [] if overlaid else starts[1:]:
            ax.axvspan(start - gap, start, color="0.92", lw=0)
        ax.set_ylabel(f"{part} ({units[part][0]})", fontsize=8)
        ax.tick_params(labelsize=6, labelbottom=line == len(rows) - 1)
        ax.yaxis.set_major_locator(MaxNLocator(nbins=4))
        ax.grid(alpha=0.3)
        ax.legend(
            handles=handles,
            loc="center left",
            bbox_to_anchor=(1.06 if len(units[part]) > 1 else 1.01, 0.5),
            fontsize=6,
            frameon=False,
            ncol=legend_columns[part],
            title=part,
            title_fontsize=7,
        )
    if overlaid:
        first.set_xlim(-0.02 * span, 1.02 * span)
        fig.axes[-1].set_xlabel("time (s)", fontsize=8)
        fig.suptitle(f"Joint trajectories of {len(jobs)} targets (one line per target and joint)", fontsize=10)
        return fig, "Joint trajectories, one line per target and joint, one row per body part" + _first_of(
            len(jobs), finished
        )
    ticks = [start + fraction * duration for start, duration in zip(starts, durations) for fraction in (0.0, 0.5, 1.0)]
    first.set_xticks(ticks)
    first.xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{_local_time(value, starts):g}"))
    first.set_xlim(-0.02 * span, starts[-1] + durations[-1] + 0.02 * span)
    fig.axes[-1].set_xlabel("time (s), each configuration from its start", fontsize=8)
    for (row, _), start, duration in zip(jobs, starts, durations):
        first.text(
            start + duration / 2,
            1.04,
            _wrap(f"{row['job']}: {_job_title(row)}", 34),
            transform=first.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=7,
        )
    fig.suptitle("Joint trajectories (each row on one scale across the configurations)", fontsize=10)
    return fig, "Joint trajectories per configuration, one row per body part on a common scale" + _first_of(
        len(jobs), finished
    )


def _local_time(value: float, starts: list[float]) -> float:
    """A tick's time within its configuration's span (the spans start at ``starts``), rounded to ms."""
    start = max((begin for begin in starts if begin <= value + 1e-9), default=0.0)
    return round(value - start, 3)


def distinct_colors(count: int) -> list[Any]:
    """``count`` colours that differ from each other: tab10 up to 10, tab20 up to 20, else spread over turbo."""
    if count <= 10:
        return [colormaps["tab10"](index) for index in range(count)]
    if count <= 20:
        return [colormaps["tab20"](index) for index in range(count)]
    return [colormaps["turbo"](value) for value in np.linspace(0.05, 0.95, count)]


def reach_figure(finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Trunk range and trunk net change (deg) against the reach ratio, one line per target direction.

    None unless the jobs have at least :data:`MIN_REACH_RATIOS` distinct reach ratios. The
    direction is the target's azimuth and elevation from the shoulder (rounded to 5 deg);
    past :data:`MAX_DIRECTIONS` directions the points are not joined.
    """
    columns = {"reach_ratio", "trunk_range_deg", "trunk_net_deg"}
    if finished.empty or not columns <= set(finished.columns):
        return None
    table = finished.dropna(subset=list(columns))
    if table["reach_ratio"].round(2).nunique() < MIN_REACH_RATIOS:
        return None
    if {"target_azimuth_deg", "target_elevation_deg"} <= set(table.columns):
        direction = [
            f"azimuth {5 * round(a / 5):g}, elevation {5 * round(e / 5):g} deg"
            for a, e in zip(table["target_azimuth_deg"], table["target_elevation_deg"])
        ]
    else:
        direction = ["targets"] * len(table)
    table = table.assign(direction=direction).sort_values("reach_ratio")
    joined = table["direction"].nunique() <= MAX_DIRECTIONS
    fig = new_figure(10.0, 4.4)
    for index, (column, label) in enumerate(
        (("trunk_range_deg", "trunk range (deg)"), ("trunk_net_deg", "trunk net change (deg)"))
    ):
        ax = fig.add_subplot(1, 2, index + 1)
        # Not joined, the points are one line of markers: a line per direction drew the same pixels, slower.
        groups = table.groupby("direction", sort=False) if joined else [(None, table)]
        for number, (name, group) in enumerate(groups):
            ax.plot(
                group["reach_ratio"],
                group[column],
                marker="o",
                ms=4,
                ls="-" if joined else "",
                color=f"C{number % 10}" if joined else "C0",
                label=name,
            )
        ax.axvline(1.0, color="0.4", ls="--", lw=1, label="arm's length")
        ax.set_xlabel("reach ratio (target distance from the shoulder / arm length)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(
        "Trunk motion against target distance (people: near zero within arm's length, "
        "growing beyond; Kaminski et al. 1995)",
        fontsize=9,
    )
    fixed_margins(fig, left=0.7, right=0.2, top=0.55, bottom=0.6, wspace=0.25)
    return fig, "Trunk range and net change against the reach ratio, per target direction from the shoulder"


def snapshots_figure(sweep_dir: Path, finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Posture overlays at :data:`~motionpred.framework.report.drawing.SNAPSHOT_TIMES` of the first finished jobs side by side.

    A sweep's first :data:`MAX_PANELS` finished jobs; a batch's (:func:`is_batch`) :data:`MAX_BATCH_SNAPSHOTS`
    targets spread evenly over its finished jobs (the first and the last among them): its jobs share
    one configuration, and each 3-D panel is a large part of the report's drawing time.
    """
    jobs = _jobs_with_files(sweep_dir, finished, len(finished) if is_batch(sweep_dir) else MAX_PANELS)
    if is_batch(sweep_dir) and len(jobs) > MAX_BATCH_SNAPSHOTS:
        jobs = [jobs[index] for index in np.linspace(0, len(jobs) - 1, MAX_BATCH_SNAPSHOTS).round().astype(int)]
    drawn = []
    models: dict[str, KinematicModel] = {}
    for row, folder in jobs:
        model = _model(folder, models)
        if model is not None:
            drawn.append((row, folder, model))
    if not drawn:
        return None
    fig, axes = _panel_grid(len(drawn), 3.8, 4.0, three_d=True)
    alphas = np.linspace(0.2, 1.0, len(SNAPSHOT_TIMES))
    panels = []
    for row, folder, model in drawn:
        table = read_trajectory(folder, PATH_COLUMNS)
        columns = _joint_columns(table)
        seconds = table["t"].to_numpy(dtype=float) * _duration(row)
        values = np.stack([np.interp(SNAPSHOT_TIMES, table["t"], table[c]) for c in columns], axis=1)
        postures = np.where([c.endswith("_deg") for c in columns], np.radians(values), values)
        path = table[["path_x_cm", "path_y_cm", "path_z_cm"]].to_numpy()
        panels.append((row, model, postures, path, seconds[-1]))
    # One extent for every panel: the same axis limits, so that the postures compare at one scale.
    extent = np.concatenate(
        [posture_points(model, postures).reshape(-1, 3) for _, model, postures, _, _ in panels]
        + [path for _, _, _, path, _ in panels]
    )
    for ax, (row, model, postures, path, _) in zip(axes, panels):
        # No floor shadows and three ticks an axis: side by side the panels read without them, and the
        # 3-D lines and ticks are most of this figure's drawing time.
        draw_postures(
            ax, model, postures, target=path[-1], path=path, alphas=alphas, linewidth=2.0, extent=extent, shadow=False
        )
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(nbins=3))
        ax.set_title(_wrap(f"{row['job']}: {_job_title(row)}"), fontsize=8)
    handles = part_legend_handles(drawn[0][2]) + [
        Line2D([], [], markersize=8, label="target (the path's end)", **TARGET_MARKER),
        Line2D([], [], linestyle="--", color=PATH_COLOR, label="hand path"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    times = ", ".join(f"{t * panels[0][4]:g}" for t in SNAPSHOT_TIMES)
    fig.suptitle(f"Postures at t = {times} s (later ones darker; every panel on the same axes)")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.1, top=0.88, wspace=0.1, hspace=0.25)
    if is_batch(sweep_dir):
        return fig, f"Posture snapshots of {len(drawn)} of the {len(finished)} finished targets, spread over the batch"
    return fig, "Posture snapshots per configuration" + _first_of(len(drawn), finished)


def target_map(summary: pd.DataFrame) -> tuple[Figure, str] | None:
    """The targets in the base frame (cm), coloured by solve time where solved, marked where not.

    Targets on at most :data:`MAX_LEVELS` heights (a grid) get one top view per height (x
    forward up the page, the body's right on the right); other targets one 3-D view. None
    unless the table has at least two distinct targets.
    """
    columns = ["target_x", "target_y", "target_z"]
    if not set(columns) <= set(summary.columns):
        return None
    table = summary.dropna(subset=columns)
    if len(table.drop_duplicates(subset=columns)) < 2:
        return None
    points = table[columns].to_numpy(dtype=float)
    status = table["status"].to_numpy() if "status" in table.columns else np.full(len(table), "success")
    times = pd.to_numeric(table.get("solve_seconds", pd.Series(np.nan, index=table.index)), errors="coerce").to_numpy()
    solved = (status == "success") & np.isfinite(times)
    norm = Normalize(*(np.nanmin(times[solved]), np.nanmax(times[solved])) if solved.any() else (0.0, 1.0))
    levels = np.unique(points[:, 2])
    if len(levels) <= MAX_LEVELS:
        fig = new_figure(3.6 * len(levels) + 1.4, 4.4)
        low, high = points[:, :2].min(axis=0) - 8.0, points[:, :2].max(axis=0) + 8.0
        for index, level in enumerate(levels):
            ax = fig.add_subplot(1, len(levels), index + 1)
            at = np.isclose(points[:, 2], level)
            _scatter_targets(ax, (points[at, 1], points[at, 0]), status[at], times[at], norm)
            ax.plot([0.0], [0.0], marker="P", ms=8, color="black", ls="", label="torso centre (x = y = 0)")
            ax.set_xlim(max(high[1], 5.0), min(low[1], -5.0))
            ax.set_ylim(min(low[0], -5.0), max(high[0], 5.0))
            ax.set_aspect("equal")
            ax.set_title(f"z = {level:g} cm (from above)", fontsize=9)
            ax.set_xlabel("y left (cm)", fontsize=8)
            ax.set_ylabel("x forward (cm)", fontsize=8)
            ax.grid(alpha=0.3)
    else:
        fig = new_figure(7.5, 6.0)
        ax = add_3d_axes(fig, 1, 1, 1)
        _scatter_targets(ax, tuple(points.T), status, times, norm)
        ax.scatter([0.0], [0.0], [0.0], marker="P", s=60, color="black", depthshade=False, label="torso centre")
    fig.axes[0].legend(loc="lower left", fontsize=7)
    if solved.any():
        fig.colorbar(ScalarMappable(norm=norm, cmap=TARGET_CMAP), ax=fig.axes, shrink=0.8, label="solve time (s)")
    counts = ", ".join(f"{count} {name}" for name, count in status_counts(table).items())
    fig.suptitle(f"Targets ({counts})")
    return (
        fig,
        "Targets coloured by solve time where the solve succeeded; squares: not converged, x: error, diamonds: crashed, +: missing",
    )


def _scatter_targets(
    ax, coordinates: tuple[np.ndarray, ...], status: np.ndarray, times: np.ndarray, norm: Normalize
) -> None:
    """Targets on ``ax`` (2-D or 3-D): success filled by solve time, the other statuses by marker."""
    three_d = len(coordinates) == 3
    extra = {"depthshade": False} if three_d else {}
    solved = status == "success"
    if solved.any():
        ax.scatter(
            *(c[solved] for c in coordinates),
            c=times[solved],
            cmap=TARGET_CMAP,
            norm=norm,
            s=45,
            label="success",
            **extra,
        )
    for name, marker in (("not_converged", "s"), ("error", "x"), (CRASHED, "D"), (MISSING, "+")):
        chosen = status == name
        if chosen.any():
            ax.scatter(
                *(c[chosen] for c in coordinates),
                marker=marker,
                s=70 if marker == "s" else 45,
                edgecolors=STATUS_COLORS[name] if marker == "s" else None,
                color=None if marker == "s" else STATUS_COLORS[name],
                facecolors="none" if marker == "s" else None,
                label=name.replace("_", " "),
                **extra,
            )


def report_html(
    sweep_dir: Path, summary: pd.DataFrame, figures: list[tuple[str, str]], setup: list[tuple[str, str]] | None = None
) -> str:
    """The report page: the setup, job counts, unfinished and failed jobs, the key-metric table, the figures."""
    counts = status_counts(summary)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>motionpred sweep report: {html.escape(sweep_dir.name)}</title>",
        "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse;font-size:0.85em}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
        ".setup td,.setup th{text-align:left}"
        "img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}figcaption{color:#555}</style></head><body>",
        f"<h1>Sweep report: {html.escape(str(sweep_dir))}</h1>",
        f"<p>Written {html.escape(time.strftime('%Y-%m-%d %H:%M:%S'))}; {len(summary)} jobs: "
        + html.escape(", ".join(f"{count} {status}" for status, count in counts.items()))
        + f'. Every job\'s row, all metrics: <a href="{SUMMARY_FILE}">{SUMMARY_FILE}</a>.</p>',
    ]
    parts += [
        "<h2>Setup</h2>",
        '<table class="setup">'
        + "".join(
            f"<tr><th>{html.escape(name)}</th><td>{html.escape(value)}</td></tr>"
            for name, value in (setup if setup is not None else setup_table(sweep_dir, summary))
        )
        + "</table>",
    ]
    parts += _optuna_html(sweep_dir)
    if "status" in summary.columns:
        missing = summary[summary["status"] == MISSING]
        if not missing.empty:
            parts.append(
                "<h2>Unfinished jobs</h2><p>No complete result.json (not started, still running, or "
                "killed): jobs " + html.escape(", ".join(str(job) for job in missing.get("job", []))) + "</p>"
            )
        failed = summary[summary["status"].isin(["error", "crashed"])]
        if not failed.empty:
            parts.append(
                "<h2>Failed jobs</h2><ul>"
                + "".join(
                    f"<li>job {html.escape(str(row.get('job')))} ({html.escape(str(row.get('label')))}): "
                    f"{html.escape(str(row.get('message')))}</li>"
                    for _, row in failed.iterrows()
                )
                + "</ul>"
            )
    parts += ranking_html(summary)
    parts += [
        "<h2>Key metrics per configuration</h2>",
        key_table(summary).to_html(index=False, na_rep="", float_format=_number),
    ]
    for name, caption in figures:
        parts.append(
            f'<figure><img src="{name}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def key_table(summary: pd.DataFrame) -> pd.DataFrame:
    """The compact table: the columns of :data:`TABLE_COLUMNS` that ``summary`` has, in display units.

    The configurations are named in words (:func:`readable_label`); a column of
    :data:`SETUP_COLUMNS` in which every job agrees is left out (the setup table gives it).
    """
    table = pd.DataFrame(index=summary.index)
    for column, heading, factor in TABLE_COLUMNS:
        if column not in summary.columns:
            continue
        values = summary[column]
        if column in SETUP_COLUMNS and len(summary) > 1 and values.nunique(dropna=False) == 1:
            continue
        if column == "label":
            values = values.map(lambda label: readable_label(str(label)))
        elif factor != 1.0:
            values = pd.to_numeric(values, errors="coerce") * factor
        table[heading] = values
    return table


def readable_label(label: str) -> str:
    """A job's overrides in words: ``experiment=seed_15dof_dot solver=penalty`` -> ``seed 15 DOF DOT, solver penalty``.

    Each ``key=value`` becomes ``key value`` with the key's last dotted part (``trajectory.n_coeffs=5``
    -> ``n coeffs 5``), an experiment its name alone; ``+`` and ``~`` prefixes go, underscores become
    spaces and the words of :data:`READABLE_WORDS` are spelled as written. Text without overrides
    (a batch's ``(30, -50, 10) cm``) is kept.
    """
    words = []
    for item in label.split():
        key, equals, value = item.lstrip("+~").partition("=")
        if not equals:
            words.append(item)
            continue
        value = _words(value.replace("dof", " dof"))
        words.append(value if key == "experiment" else f"{_words(key.rsplit('.', 1)[-1])} {value}")
    return ", ".join(words) if any("=" in item for item in label.split()) else label


def _words(text: str) -> str:
    return " ".join(READABLE_WORDS.get(word, word) for word in text.replace("_", " ").split())


def setup_table(sweep_dir: Path, summary: pd.DataFrame) -> list[tuple[str, str]]:
    """What the jobs share and where they ran, as (name, value) rows with units.

    Target, eps, instants, duration and the plugins (the value where every job has the same one,
    else the range or the count of values), the command line, the git commit, the package
    versions and the machine with its load (from sweep_info.json or batch_info.json where the
    sweep or batch wrote one, else from the summary), and the machine and load when the report
    was written.
    """
    info = read_sweep_info(sweep_dir) or _read_json(sweep_dir / BATCH_INFO_FILE)
    rows: list[tuple[str, str]] = [("jobs", f"{len(summary)}")]
    target = [column for column in ("target_x", "target_y", "target_z") if column in summary.columns]
    if len(target) == 3 and len(summary):
        points = summary[target].dropna().drop_duplicates()
        if len(points) == 1:
            rows.append(
                ("target", "(" + ", ".join(f"{v:g}" for v in points.iloc[0]) + ") cm (x forward, y left, z up)")
            )
        elif len(points):
            ranges = ", ".join(f"{axis} {points[c].min():g} to {points[c].max():g}" for axis, c in zip("xyz", target))
            rows.append(("targets", f"{len(points)} targets: {ranges} cm"))
    for column, name, show in (
        ("eps_cm2", "eps", lambda v: f"{v:g} cm^2 (the hand within {10 * np.sqrt(v):.3g} mm of the path)"),
        ("n_time", "instants (n_time)", lambda v: f"{v:g}"),
        ("duration_s", "movement duration", lambda v: f"{v:g} s"),
    ):
        rows += _shared(summary, column, name, show)
    for column in ("model", "path", "trajectory", "objectives", "solver"):
        rows += _shared(summary, column, column, str)
    if info.get("command"):
        rows.append(("command line", " ".join(str(word) for word in info["command"])))
    commit = info.get("git_commit") or (str(summary["git_commit"].iloc[0]) if "git_commit" in summary else "")
    if commit and commit != "nan":
        rows.append(("git commit", commit))
    versions = versions_text(info["versions"]) if info.get("versions") else ""
    if not versions and "versions" in summary.columns and len(summary):
        versions = str(summary["versions"].iloc[0])
    if versions and versions != "nan":
        rows.append(("package versions", versions))
    if isinstance(info.get("machine"), dict):
        rows.append(("machine at the start", machine_text(info["machine"])))
    rows.append(("machine at the report", machine_text(machine())))
    return rows


def _shared(summary: pd.DataFrame, column: str, name: str, show: Callable[[Any], str]) -> list[tuple[str, str]]:
    """A setup row for ``column``: its value where every job has the same one, else its values or range."""
    if column not in summary.columns:
        return []
    values = summary[column].dropna().unique()
    if len(values) == 0:
        return []
    if len(values) == 1:
        return [(name, show(values[0]))]
    if all(isinstance(value, (int, float, np.number)) for value in values):
        return [(name, f"{show(min(values))} to {show(max(values))} ({len(values)} values)")]
    return [(name, ", ".join(sorted(str(value) for value in values)[:8]) + (" ..." if len(values) > 8 else ""))]


def _read_json(path: Path) -> dict[str, Any]:
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return value if isinstance(value, dict) else {}


def _optuna_html(sweep_dir: Path) -> list[str]:
    try:
        best = yaml.safe_load((sweep_dir / OPTUNA_RESULTS).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return []
    if not isinstance(best, dict) or "best_params" not in best:
        return []
    params = ", ".join(
        f"{key} = {value:.4g}" if isinstance(value, float) else f"{key} = {value}"
        for key, value in best["best_params"].items()
    )
    value = best.get("best_value")
    value = f"{value:.6g}" if isinstance(value, (int, float)) else str(value)
    return [
        f"<h2>Optuna</h2><p>Best value {html.escape(value)} with {html.escape(params)} "
        f"(<code>{OPTUNA_RESULTS}</code>).</p>"
    ]


def _jobs_with_files(sweep_dir: Path, finished: pd.DataFrame, limit: int = MAX_PANELS) -> list[tuple[pd.Series, Path]]:
    """The first ``limit`` finished rows whose folder holds trajectory.csv, with that folder."""
    if "folder" not in finished.columns:
        return []
    jobs = []
    for _, row in finished.iterrows():
        folder = sweep_dir / str(row["folder"])
        if (folder / TRAJECTORY_FILE).is_file():
            jobs.append((row, folder))
        if len(jobs) == limit:
            break
    return jobs


def is_batch(sweep_dir: Path) -> bool:
    """Whether ``sweep_dir`` is a batch (it has batch_info.json): one configuration, many targets."""
    return (Path(sweep_dir) / BATCH_INFO_FILE).is_file()


def _joint_groups(table: pd.DataFrame, parts: list[str]) -> dict[tuple[str, str], list[str]]:
    """A trajectory.csv's joint columns by (body part, unit): ``deg`` for revolute, ``cm`` for prismatic joints."""
    groups: dict[tuple[str, str], list[str]] = {}
    for index, column in enumerate(_joint_columns(table)):
        part = parts[index] if index < len(parts) else "other"
        groups.setdefault((part, "deg" if column.endswith("_deg") else "cm"), []).append(column)
    return groups


def _part_order(groups: list[dict[tuple[str, str], list[str]]]) -> list[tuple[str, str]]:
    """The (part, unit) rows of the joint figure: body parts in chain order, degrees before centimetres."""
    keys = {key for grouped in groups for key in grouped}
    order = list(BODY_PARTS) + ["other"]
    return sorted(keys, key=lambda key: (order.index(key[0]) if key[0] in order else len(order), key[1] == "cm"))


def _joint_names(groups: list[dict[tuple[str, str], list[str]]], key: tuple[str, str]) -> list[str]:
    """The joints of a row over every job, in first-seen order (their legend and colours)."""
    seen: list[str] = []
    for grouped in groups:
        for column in grouped.get(key, []):
            if _joint_name(column) not in seen:
                seen.append(_joint_name(column))
    return seen


def _joint_name(column: str) -> str:
    """``lumbar_flexion_deg`` -> ``lumbar flexion``."""
    return column.rsplit("_", 1)[0].replace("_", " ")


def _duration(row: pd.Series) -> float:
    """The job's movement duration (s): ``duration_s`` where the summary has it, else 1."""
    value = pd.to_numeric(pd.Series([row.get("duration_s", 1.0)]), errors="coerce").iloc[0]
    return float(value) if np.isfinite(value) and value > 0 else 1.0


def _job_title(row: pd.Series) -> str:
    """A panel's title: the configuration in words and, where the row has one, its target (cm)."""
    label = readable_label(str(row.get("label", "")))
    target = [row.get(column) for column in ("target_x", "target_y", "target_z")]
    if all(isinstance(value, (int, float, np.number)) and np.isfinite(value) for value in target):
        where = "(" + ", ".join(f"{value:g}" for value in target) + ") cm"
        if where not in label:
            label = f"{label}, target {where}" if label else f"target {where}"
    return label


#: The columns of a trajectory.csv besides the joints that the figures read: the time (first), then after the
#: joints the hand; the snapshots also draw the path.
HAND_COLUMNS = ("hand_x_cm", "hand_y_cm", "hand_z_cm")
PATH_COLUMNS = ("path_x_cm", "path_y_cm", "path_z_cm")


def read_trajectory(folder: Path, also: tuple[str, ...] = ()) -> pd.DataFrame:
    """A job's trajectory.csv, one row per instant, with ``t`` first, the hand's columns and the columns ``also``;
    a file that is not one raises a UserError naming it."""
    path = folder / TRAJECTORY_FILE
    try:
        table = pd.read_csv(path)
    except (ValueError, UnicodeDecodeError) as error:
        raise UserError(f"{path}: not a trajectory.csv of motionpred (not CSV text: {type(error).__name__})") from None
    needed = (*HAND_COLUMNS, *also)
    missing = [column for column in needed if column not in table.columns]
    if missing or table.columns[0] != "t":
        raise UserError(
            f"{path}: not a trajectory.csv of motionpred: it needs the columns t (first), the joints, then "
            f"{', '.join(needed)}; missing: {', '.join(missing) or 't first'}"
        )
    return table


def _joint_columns(table: pd.DataFrame) -> list[str]:
    """The joint columns of a trajectory.csv (``<joint>_deg`` or ``<joint>_cm``), in chain order."""
    return list(table.columns[1 : table.columns.get_loc("hand_x_cm")])


def _parts(folder: Path) -> list[str]:
    try:
        return list(json.loads((folder / PROBLEM_FILE).read_text(encoding="utf-8"))["model"]["parts"])
    except (OSError, ValueError, KeyError):
        return []


def _model(folder: Path, cache: dict[str, KinematicModel]) -> KinematicModel | None:
    """The job's model, built again from its config (cached by config); None where it cannot be built here."""
    config = job_config(folder).get("model")
    if not isinstance(config, dict):
        return None
    key = json.dumps(config, sort_keys=True, default=str)
    if key not in cache:
        try:
            cache[key] = REGISTRY.create("model", config)
        except UserError:
            return None
    return cache[key]


def _panel_grid(count: int, width: float, height: float, three_d: bool) -> tuple[Figure, list[Any]]:
    columns = min(4, count)
    rows = int(np.ceil(count / columns))
    fig = new_figure(width * columns, height * rows + 0.9)
    axes = [
        add_3d_axes(fig, rows, columns, k + 1) if three_d else fig.add_subplot(rows, columns, k + 1)
        for k in range(count)
    ]
    return fig, axes


def _tick_labels(finished: pd.DataFrame) -> list[str]:
    """The bars' labels: job number and configuration for up to 8 bars, the job number alone past that."""
    jobs = finished["job"].astype(str).tolist() if "job" in finished.columns else [str(i) for i in range(len(finished))]
    if len(finished) > 8:
        return jobs
    return [
        f"{job}\n" + "\n".join(textwrap.wrap(readable_label(str(label)), 32)[:2])
        for job, label in zip(jobs, finished["label"])
    ]


def _first_of(drawn: int, finished: pd.DataFrame) -> str:
    return f" (the first {drawn} of {len(finished)} finished jobs)" if drawn < len(finished) else ""


def _wrap(text: str, width: int = 44) -> str:
    return "\n".join(textwrap.wrap(text, width)[:3]) or text


def _number(value: float) -> str:
    return f"{value:.4g}"
