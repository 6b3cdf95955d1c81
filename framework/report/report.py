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
  (the first :data:`MAX_PANELS` finished jobs);
* trunk range and trunk net change against the reach ratio, where the jobs' targets lie
  at several reach ratios (:func:`reach_figure`);
* a map of the targets coloured by outcome and solve time, where the table has the
  columns ``target_x``, ``target_y``, ``target_z`` (cm).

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
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, NullFormatter
from motionpred.framework.errors import UserError
from motionpred.framework.model import BODY_PARTS, KinematicModel
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.convergence_plot import sweep_convergence_figure
from motionpred.framework.report.drawing import add_3d_axes, draw_postures, new_figure, part_legend_handles, save_figure
from motionpred.framework.report.motion_plots import SNAPSHOT_TIMES
from motionpred.framework.results.aggregate import CRASHED, MISSING, SUMMARY_FILE, job_config, status_counts
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.results.files import PROBLEM_FILE, TRAJECTORY_FILE

REPORT_FILE = "report.html"
#: Configurations drawn side by side in the joint and snapshot figures.
MAX_PANELS = 8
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
#: The key-metric table: column, heading, factor.
TABLE_COLUMNS: tuple[tuple[str, str, float], ...] = (
    ("job", "job", 1.0),
    ("label", "configuration", 1.0),
    ("status", "status", 1.0),
    ("model", "model", 1.0),
    ("trajectory", "trajectory", 1.0),
    ("objectives", "objective", 1.0),
    ("solver", "solver", 1.0),
    ("n_design_vars", "design vars", 1.0),
    ("max_distance_cm", "max distance (mm)", 10.0),
    ("eps_met_at_instants", "eps met", 1.0),
    ("max_violation", "max violation (cm^2)", 1.0),
    ("displacement", "displacement", 1.0),
    ("reach_ratio", "reach ratio", 1.0),
    ("reversals", "reversals", 1.0),
    ("reversals_arm", "arm reversals", 1.0),
    ("reversals_torso", "trunk reversals", 1.0),
    ("wasted_motion_deg", "wasted motion (deg)", 1.0),
    ("wasted_motion_fraction", "wasted motion (%)", 100.0),
    ("trunk_range_deg", "trunk range (deg)", 1.0),
    ("trunk_net_deg", "trunk net (deg)", 1.0),
    ("trunk_leans", "trunk leans", 1.0),
    ("minjerk_rms_deg", "min-jerk RMS (deg)", 1.0),
    ("peak_speed_deg_s", "peak speed (deg/s)", 1.0),
    ("peak_time_spread_s", "peak-time spread (s)", 1.0),
    ("near_limit_seconds", "near limit (s)", 1.0),
    ("max_end_velocity", "max end velocity (rad/t)", 1.0),
    ("iterations", "iterations", 1.0),
    ("solve_seconds", "solve (s)", 1.0),
    ("score", "score", 1.0),
)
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


def write_report(sweep_dir: Path, summary: pd.DataFrame) -> Path:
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
    figures: list[tuple[str, str]] = []
    makers: list[tuple[str, Callable[[], tuple[Figure, str] | None]]] = [
        ("report_metrics.png", lambda: metric_bars(finished)),
        ("report_solve_time.png", lambda: solve_time_figure(finished)),
        ("report_joints.png", lambda: joints_figure(sweep_dir, finished)),
        ("report_snapshots.png", lambda: snapshots_figure(sweep_dir, finished)),
        ("report_reach.png", lambda: reach_figure(finished)),
        ("report_targets.png", lambda: target_map(summary)),
        ("report_convergence.png", lambda: sweep_convergence_figure(sweep_dir, finished)),
    ]
    for name, make in makers:
        made = make()
        if made is None:
            (sweep_dir / name).unlink(missing_ok=True)  # an earlier report's figure that no longer applies
            continue
        save_figure(made[0], sweep_dir / name)
        figures.append((name, made[1]))
    page = report_html(sweep_dir, summary, figures)
    path = sweep_dir / REPORT_FILE
    write_atomic(path, lambda stream: stream.write(page))
    return path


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
            ax.set_xticks(positions)
            ax.set_xticklabels(_tick_labels(finished), fontsize=7)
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
    fig.tight_layout()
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
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("design variables")
    ax.set_ylabel("solve time (s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Solve time against problem size")
    fig.tight_layout()
    return fig, "Solve time against the number of design variables (o: success, x: not converged)"


def joints_figure(sweep_dir: Path, finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Joint trajectories of the first :data:`MAX_PANELS` finished jobs on a common scale.

    One column per job, one row per body part (prismatic joints in a row of their own,
    in cm); every panel of a row has the same y-limits, so a joint's excursion reads
    the same in every configuration.
    """
    jobs = _jobs_with_files(sweep_dir, finished)
    if not jobs:
        return None
    tables = [pd.read_csv(folder / TRAJECTORY_FILE) for _, folder in jobs]
    groups = [_joint_groups(table, _parts(folder)) for table, (_, folder) in zip(tables, jobs)]
    rows = _row_order(groups)
    fig = new_figure(3.0 * len(jobs) + 1.0, 1.9 * len(rows) + 1.2)
    first_in_row: dict[tuple[str, str], Any] = {}
    for column, ((row, _), table, grouped) in enumerate(zip(jobs, tables, groups)):
        for line, key in enumerate(rows):
            ax = fig.add_subplot(len(rows), len(jobs), line * len(jobs) + column + 1, sharey=first_in_row.get(key))
            first_in_row.setdefault(key, ax)
            for index, name in enumerate(grouped.get(key, [])):
                ax.plot(
                    table["t"],
                    table[name],
                    color=f"C{index % 10}",
                    lw=1,
                    label=name.rsplit("_", 1)[0].replace("_", " "),
                )
            if key in grouped:
                ax.legend(fontsize=5, loc="best", frameon=False)
            if line == 0:
                ax.set_title(_wrap(f"{row['job']}: {row['label']}", 36), fontsize=7)
            if column == 0:
                ax.set_ylabel(f"{key[0]}\n({key[1]})", fontsize=8)
            if line == len(rows) - 1:
                ax.set_xlabel("t", fontsize=8)
            ax.tick_params(labelsize=6)
            ax.grid(alpha=0.3)
    fig.suptitle("Joint trajectories (each row on one scale across the configurations)")
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig, "Joint trajectories per configuration, one row per body part on a common scale" + _first_of(
        len(jobs), finished
    )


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
        for number, (name, group) in enumerate(table.groupby("direction", sort=False)):
            ax.plot(
                group["reach_ratio"],
                group[column],
                marker="o",
                ms=4,
                ls="-" if joined else "",
                color=f"C{number % 10}" if joined else "C0",
                label=name if joined else None,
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
    fig.tight_layout()
    return fig, "Trunk range and net change against the reach ratio, per target direction from the shoulder"


def snapshots_figure(sweep_dir: Path, finished: pd.DataFrame) -> tuple[Figure, str] | None:
    """Posture overlays at :data:`~motionpred.framework.report.motion_plots.SNAPSHOT_TIMES` of the first finished jobs side by side."""
    jobs = _jobs_with_files(sweep_dir, finished)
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
    for ax, (row, folder, model) in zip(axes, drawn):
        table = pd.read_csv(folder / TRAJECTORY_FILE)
        columns = _joint_columns(table)
        values = np.stack([np.interp(SNAPSHOT_TIMES, table["t"], table[c]) for c in columns], axis=1)
        postures = np.where([c.endswith("_deg") for c in columns], np.radians(values), values)
        path = table[["path_x_cm", "path_y_cm", "path_z_cm"]].to_numpy()
        draw_postures(ax, model, postures, target=path[-1], path=path, alphas=alphas, linewidth=2.0)
        ax.set_title(_wrap(f"{row['job']}: {row['label']}"), fontsize=8)
    fig.legend(handles=part_legend_handles(drawn[0][2]), loc="lower center", ncol=6, fontsize=8, frameon=False)
    fig.suptitle(f"Postures at t = {', '.join(f'{t:g}' for t in SNAPSHOT_TIMES)} (later ones darker)")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.1, top=0.88, wspace=0.1, hspace=0.25)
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


def report_html(sweep_dir: Path, summary: pd.DataFrame, figures: list[tuple[str, str]]) -> str:
    """The report page: provenance, job counts, unfinished and failed jobs, the key-metric table, the figures."""
    counts = status_counts(summary)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>motionpred sweep report: {html.escape(sweep_dir.name)}</title>",
        "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse;font-size:0.85em}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}"
        "img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}figcaption{color:#555}</style></head><body>",
        f"<h1>Sweep report: {html.escape(str(sweep_dir))}</h1>",
        f"<p>Written {html.escape(time.strftime('%Y-%m-%d %H:%M:%S'))}; {len(summary)} jobs: "
        + html.escape(", ".join(f"{count} {status}" for status, count in counts.items()))
        + f'. Every job\'s row, all metrics: <a href="{SUMMARY_FILE}">{SUMMARY_FILE}</a>.</p>',
    ]
    for column, heading in (("git_commit", "git commit"), ("versions", "versions")):
        if column in summary.columns and len(summary) and str(summary[column].iloc[0]) not in ("", "nan"):
            parts.append(f"<p>{heading}: <code>{html.escape(str(summary[column].iloc[0]))}</code></p>")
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
    """The columns of :data:`TABLE_COLUMNS` that ``summary`` has, in display units and headings."""
    table = pd.DataFrame(index=summary.index)
    for column, heading, factor in TABLE_COLUMNS:
        if column in summary.columns:
            values = summary[column]
            if factor != 1.0:
                values = pd.to_numeric(values, errors="coerce") * factor
            table[heading] = values
    return table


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


def _jobs_with_files(sweep_dir: Path, finished: pd.DataFrame) -> list[tuple[pd.Series, Path]]:
    """The first :data:`MAX_PANELS` finished rows whose folder holds trajectory.csv, with that folder."""
    if "folder" not in finished.columns:
        return []
    jobs = []
    for _, row in finished.iterrows():
        folder = sweep_dir / str(row["folder"])
        if (folder / TRAJECTORY_FILE).is_file():
            jobs.append((row, folder))
        if len(jobs) == MAX_PANELS:
            break
    return jobs


def _joint_groups(table: pd.DataFrame, parts: list[str]) -> dict[tuple[str, str], list[str]]:
    """A trajectory.csv's joint columns by (body part, unit): ``deg`` for revolute, ``cm`` for prismatic joints."""
    groups: dict[tuple[str, str], list[str]] = {}
    for index, column in enumerate(_joint_columns(table)):
        part = parts[index] if index < len(parts) else "other"
        groups.setdefault((part, "deg" if column.endswith("_deg") else "cm"), []).append(column)
    return groups


def _row_order(groups: list[dict[tuple[str, str], list[str]]]) -> list[tuple[str, str]]:
    """The (part, unit) rows of the joint figure: body parts in chain order, degrees before centimetres."""
    keys = {key for grouped in groups for key in grouped}
    order = list(BODY_PARTS) + ["other"]
    return sorted(keys, key=lambda key: (order.index(key[0]) if key[0] in order else len(order), key[1] == "cm"))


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
    return [f"{job}\n" + "\n".join(textwrap.wrap(str(label), 32)[:2]) for job, label in zip(jobs, finished["label"])]


def _first_of(drawn: int, finished: pd.DataFrame) -> str:
    return f" (the first {drawn} of {len(finished)} finished jobs)" if drawn < len(finished) else ""


def _wrap(text: str, width: int = 44) -> str:
    return "\n".join(textwrap.wrap(text, width)[:3]) or text


def _number(value: float) -> str:
    return f"{value:.4g}"
