"""The ``motionpred`` Hydra app: one motion prediction per job.

A user mistake ends a job with one line on stderr (``motionpred: error: ...``),
an ``error`` result.json and exit status 2 (a multirun records it and goes
on); Hydra's own composition errors are made one line too
(:mod:`motionpred.framework.cli.errors`). With ``resume=true`` a job whose folder already
holds its complete result is skipped (:mod:`motionpred.framework.run.resume`). Config files
of third-party plugin packages are put on Hydra's search path on import
(:mod:`motionpred.framework.config.plugin_configs`). Before Hydra runs, the command line is
checked (:mod:`motionpred.framework.config.guard`: config files may not name code);
each run or sweep takes its output folder for itself (:mod:`motionpred.framework.run.run_lock`).
"""

from __future__ import annotations

import math
import sys
import traceback
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from motionpred.framework.cli.errors import (
    USAGE_STATUS,
    full_error_requested,
    one_line,
    os_error_line,
    run_reporting_errors,
)
from motionpred.framework.config.guard import preflight
from motionpred.framework.config.loading import CONF_DIR, plain
from motionpred.framework.config.plugin_configs import use_plugin_configs
from motionpred.framework.config.settings import Settings
from motionpred.framework.config.targets import SETTING, allowed_by_user
from motionpred.framework.errors import UserError
from motionpred.framework.run.run_lock import register_resolver
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

use_plugin_configs()
register_resolver()


def predict(config: dict[str, Any], directory: Path, settings: Settings | None = None) -> dict[str, Any]:
    """Run one configured motion prediction and write its files into ``directory``; returns the metrics.

    ``settings`` are the config's top-level fields, parsed from ``config`` where not given.

    The plots and the exports (``settings.export``, checked with the settings before the solve) come first and
    result.json last, so a folder with a complete result.json holds the whole run.
    """
    from motionpred.framework.results.files import write_run
    from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings
    from motionpred.framework.run.pipeline import run
    from motionpred.framework.scene.obstacles import scene_of

    settings = Settings.parse(config) if settings is None else settings
    obstacles, load = scene_of(config)  # checked before the solve: a bad entry costs no solve
    solved = run(config, settings)
    dense = dense_trajectory(solved)
    metrics = compute_metrics(solved, dense, realism_settings(settings))
    if settings.plots:
        from motionpred.framework.report.motion_plots import write_motion_plots

        write_motion_plots(directory, solved, dense, settings.duration, obstacles=obstacles, load=load)
        from motionpred.framework.report.torque_plots import write_torque_plot

        write_torque_plot(directory, solved)
    if settings.export:
        from motionpred.framework.export.run_motion import run_motion
        from motionpred.framework.export.writers import write_exports
        from motionpred.framework.results.files import problem_record, trajectory_table

        motion = run_motion(
            problem_record(solved, config), trajectory_table(solved, settings.duration), settings.duration
        )
        write_exports(directory, motion, list(settings.export))
    write_run(directory, solved, metrics, config)
    return {"success": solved.result.success, "message": solved.result.message, "metrics": metrics}


def summary_lines(outcome: dict[str, Any], directory: Path) -> list[str]:
    """A few lines for the terminal: status, distance, displacement, counts, times, the output folder."""
    m = outcome["metrics"]
    status = "success" if outcome["success"] else "NOT CONVERGED"
    return [
        f"motionpred: {status}: {outcome['message']}",
        f"  hand-to-path distance: max {10 * m['max_distance_cm']:.4f} mm at the {m['n_time']} instants, "
        f"max {10 * m['max_distance_dense_cm']:.4f} mm on the 10x grid",
        f"  displacement {m['displacement']:.4f} rad^2 (weighted)  reversals >= {m['reversal_threshold_deg']:g} deg "
        f"{m['reversals']} (arm {m['reversals_arm']})  wasted motion {100 * m['wasted_motion_fraction']:.0f} %  "
        f"trunk range {m['trunk_range_deg']:.1f} deg",
        f"  literature criteria met {m['criteria_met']} of {m['criteria_checked']} (docs/realism.md): "
        f"straightness {m['hand_path_straightness']:.3f}, hand speed peak/mean {m['hand_speed_peak_ratio']:.2f} "
        f"at {m['hand_speed_peak_fraction']:.2f} of the movement",
        f"  {m['n_design_vars']} design variables, {m['iterations']} iterations, {m['evaluations']} evaluations; "
        f"solve {1000 * m['solve_seconds']:.1f} ms, posture prediction {1000 * m['posture_seconds']:.1f} ms, "
        f"kernel loading {1000 * m['kernel_seconds']:.0f} ms",
        *clearance_lines(m),
        f"  output: {directory}",
    ]


def clearance_lines(metrics: dict[str, Any]) -> list[str]:
    """The arm's smallest clearances on the 10x grid (docs/scene.md), where the run measured them: one line."""
    body = metrics.get("clearance_body_cm")
    if body is None or not math.isfinite(body):
        return []
    scene = metrics.get("clearance_scene_cm")
    to_scene = (
        "" if scene is None or not math.isfinite(scene) else f"scene {scene:.3f} cm ({metrics['clearance_scene_at']}), "
    )
    verdict = "no collision" if metrics["collision_free"] else "COLLISION"
    return [f"  clearance on the 10x grid: {to_scene}body {body:.3f} cm ({metrics['clearance_body_at']}): {verdict}"]


def score(name: Any, outcome: dict[str, Any]) -> float | None:
    """The metric ``name`` (config field ``score``) of a successful run, for a sweeper that optimizes it (Optuna).

    None when ``name`` is null or the solve did not succeed (Optuna then records a failed trial).
    """
    if name is None:
        return None
    metrics = outcome["metrics"]
    numeric = sorted(
        key for key, value in metrics.items() if isinstance(value, (int, float)) and not isinstance(value, bool)
    )
    if name not in numeric:
        raise UserError(f"score: {name!r} is not a numeric metric; accepted: {', '.join(numeric)}")
    return float(metrics[name]) if outcome["success"] else None


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> float | None:
    """Hydra entry: solve, write outputs, print a summary; a user error ends the job with one line.

    Returns the metric named by the config field ``score`` (see :func:`score`). The modules a solve needs are
    imported here, so that a mistake on the command line is reported before they load.
    """
    from motionpred.framework.numerics.kernel_timing import announce_compiles
    from motionpred.framework.results.files import RESULT_FILE, error_record, write_json
    from motionpred.framework.run.resume import NO_RESULT, completed

    directory = Path(HydraConfig.get().runtime.output_dir)
    multirun = HydraConfig.get().mode == RunMode.MULTIRUN
    config: dict[str, Any] | None = None
    kept = False  # a complete result found by resume=true, never to be overwritten
    try:
        config = job_config(cfg)
        config[SETTING] = allowed_by_user(config, list(HydraConfig.get().overrides.task))
        settings = Settings.parse(config)
        if settings.resume:
            record, reason = completed(directory / RESULT_FILE, config)
            if record is not None:
                kept = True
                print(f"motionpred: resume: skipped, {directory} holds the complete result (status {record['status']})")
                return score(settings.score, record)
            if reason != NO_RESULT:
                print(f"motionpred: resume: running {directory} again: {reason}")
        announce_compiles(sys.stderr)
        outcome = predict(config, directory, settings)
        value = score(settings.score, outcome)
    except (UserError, OSError) as error:
        line = os_error_line(error) if isinstance(error, OSError) else one_line(str(error))
        if not kept:
            try:
                write_json(directory / RESULT_FILE, error_record(line, config))
            except OSError:  # the folder cannot take it either (read-only, full): the line says why
                pass
        print(f"motionpred: error: {line}", file=sys.stderr)
        if full_error_requested():
            traceback.print_exc()
        if not multirun:
            sys.exit(USAGE_STATUS)
        return None
    for line in summary_lines(outcome, directory):
        print(line)
    if not outcome["success"]:
        print(
            f"motionpred: warning: the solver stopped without meeting its tolerance: {outcome['message']}",
            file=sys.stderr,
        )
    return value


def job_config(cfg: DictConfig) -> dict[str, Any]:
    """The job's config as plain containers, after the checks no plugin makes.

    Raises
    ------
    UserError
        For a mandatory value left unset (``???``), an interpolation that does
        not resolve, or a top-level field that :class:`~motionpred.framework.config.settings.Settings` refuses.
    """
    try:
        missing = sorted(OmegaConf.missing_keys(cfg))
        config = plain(cfg)
    except OmegaConfBaseException as error:
        raise UserError(f"config: {one_line(str(error).split('full_key:')[0])}") from None
    if missing:
        raise UserError(
            f"{missing[0]} is required but not set (it is ??? in its config); "
            f"give it on the command line, e.g. {missing[0]}=VALUE"
        )
    Settings.parse(config)
    return config


def checked_app() -> None:
    """The app, once :func:`motionpred.framework.config.guard.preflight` has checked its command line."""
    preflight(app, sys.argv[1:])
    app()


def main() -> None:
    """Console script ``motionpred``: the app, with configuration mistakes reported in one line (exit 2)."""
    run_reporting_errors(checked_app)
