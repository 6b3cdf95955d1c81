"""usage: motionpred-batch [OVERRIDES ...] [batch.KEY=VALUE ...]

The ``motionpred-batch`` command: one configuration toward many targets.

The overrides are ``motionpred``'s (the same config groups, experiments and
fields, composed the same way); the ``batch.*`` settings choose the targets and
the parallelism:

``batch.targets``
    ``grid`` (default) or a CSV file with columns ``x,y,z`` (cm; a regular file of at most
    16 MiB and 100000 rows).
``batch.x``, ``batch.y``, ``batch.z``
    The grid's axes (cm): a number, ``a,b,c``, ``[a,b,c]`` or an inclusive range
    ``start:stop:step``. An axis left out takes the experiment's sweep values
    (``hydra.sweeper.params`` ``grid.<axis>``, as in ``+experiment=sweep_targets``),
    else the config's target coordinate. A grid holds at most 100000 targets.
``batch.workers``
    Workers (default: the CPUs this process may use); with ``local``, 1 solves in this process.
``batch.chunk``
    Targets per task sent to a worker (default: the targets left / (8 workers), at most 64,
    down to 1 for the last tasks, so that the workers finish together).
``batch.executor``
    ``local`` (default: worker processes on this machine) or ``ray`` (Ray tasks; needs
    ``pip install 'motionpred[ray]'``).
``batch.ray_address``
    With ``ray``: the cluster to connect to (e.g. ``auto``); default: a local Ray instance
    of ``batch.workers`` CPUs, started and shut down by the batch.
``batch.warm_start``
    ``true`` or ``false`` (default): solve each task's targets in grid order, each from its
    nearest solved neighbour's motion (shifted to its own end postures), from the cold start
    where that fails.
``batch.files``
    The first this many targets also get their run files under ``targets/<index>/``
    (default 8: the report's joint and posture figures use them).
``batch.dir``
    Output folder (default ``outputs/batch/<date>/<time>``). A folder that holds another
    batch's results is refused unless ``batch.resume=true``.
``batch.resume``
    ``true``: keep the finished targets (``success``, ``not_converged``) of the batch in
    ``batch.dir`` (same config and targets) and solve the others. Default ``false``.
``batch.report``
    ``true`` (default) or ``false``: write report.html and its figures.

A config with an ``envelope`` node (``+experiment=reach_envelope``) is a reach
envelope: its grid (``envelope.counts`` or ``envelope.spacing`` over ``envelope.box``,
default the arm's reach sphere's bounding box) where no ``batch.x/y/z`` is given, each
target scored by its predicted posture (``envelope.mode=posture``, default) or solved as
a motion (``motion``); it also writes ``envelope.csv`` and ``envelope_slices.png``
(docs/batch.md).

It writes ``summary.csv`` (one row per target, the columns of a sweep's
summary), ``batch_rows.jsonl`` (each row as it arrives), ``batch_info.json``
(settings, counts, times, provenance) and the sweep report. Workers use one BLAS
thread each unless ``OPENBLAS_NUM_THREADS`` (or ``OMP_NUM_THREADS``,
``MKL_NUM_THREADS``) says otherwise.

A worker that dies (killed, out of memory) costs only the target it was solving:
it is retried once in a fresh worker, then reported ``crashed``. SIGINT or SIGTERM
stops the workers, writes the summary and report of what finished (the rest
``missing``) and exits with status 128 + the signal's number. Exit status 1 (with
one line on stderr) where targets crashed or are missing, 2 for a mistake in the
command, 0 when every target has its row.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")  # before numpy loads: the workers are the parallelism

import json  # noqa: E402
import signal  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Iterator, Sequence  # noqa: E402

import yaml  # noqa: E402
from hydra.errors import HydraException  # noqa: E402
from motionpred.framework.checks import one_of  # noqa: E402
from motionpred.framework.cli.errors import USAGE_STATUS, error_line, full_error_requested  # noqa: E402
from motionpred.framework.config.guard import check_config_folder, search_path_folders  # noqa: E402
from motionpred.framework.config.loading import CONF_DIR  # noqa: E402
from motionpred.framework.config.plugin_configs import checked_config_dirs, use_plugin_configs  # noqa: E402
from motionpred.framework.config.targets import SETTING, allowed_by_user  # noqa: E402
from motionpred.framework.errors import UserError  # noqa: E402
from motionpred.framework.report.in_advance import report_in_advance  # noqa: E402
from motionpred.framework.results.aggregate import CRASHED, MISSING, SUMMARY_FILE  # noqa: E402
from motionpred.framework.results.files import write_json  # noqa: E402
from motionpred.framework.results.provenance import (  # noqa: E402
    config_digest,  # noqa: E402
    git_commit,
    machine,
    package_versions,
)
from motionpred.framework.run.batch.driver import (  # noqa: E402
    BATCH_INFO_FILE,
    batch_targets,
    default_workers,
    run_batch,
    write_batch,
)
from motionpred.framework.run.batch.envelope import EnvelopeSettings, effort_note, envelope_centre  # noqa: E402
from motionpred.framework.run.batch.executors import EXECUTORS  # noqa: E402
from motionpred.framework.run.batch.resume import ROWS_FILE, finished_rows  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins  # noqa: E402
from motionpred.framework.run.run_lock import FolderRefused, held  # noqa: E402
from omegaconf import OmegaConf, open_dict  # noqa: E402
from omegaconf.errors import OmegaConfBaseException  # noqa: E402

PROG = "motionpred-batch"
#: The batch settings and their defaults (``workers`` None: :func:`motionpred.framework.run.batch.driver.default_workers`).
SETTINGS: dict[str, Any] = {
    "targets": "grid",
    "x": None,
    "y": None,
    "z": None,
    "workers": None,
    "chunk": None,
    "executor": "local",
    "ray_address": None,
    "warm_start": False,
    "files": 8,
    "dir": None,
    "resume": False,
    "report": True,
}
_INTEGERS = ("workers", "chunk", "files")
_BOOLEANS = ("warm_start", "resume", "report")
_STRINGS = ("targets", "dir", "executor", "ray_address")
#: Exit status of a batch where targets crashed or are missing (an interrupt: 128 + the signal's number).
INCOMPLETE_STATUS = 1


def split_arguments(arguments: Sequence[str]) -> tuple[dict[str, Any], list[str]]:
    """The ``batch.KEY=VALUE`` settings (parsed) and the other arguments (config overrides)."""
    settings = dict(SETTINGS)
    overrides = []
    for argument in arguments:
        if not argument.startswith("batch."):
            overrides.append(argument)
            continue
        key, equals, raw = argument[len("batch.") :].partition("=")
        if key not in SETTINGS or not equals:
            raise UserError(f"{argument!r}: batch settings are batch.KEY=VALUE with KEY one of {', '.join(SETTINGS)}")
        settings[key] = _setting(key, raw)
    return settings, overrides


def _setting(key: str, raw: str) -> Any:
    if key in ("x", "y", "z"):
        if ":" in raw or "," in raw and not raw.startswith("["):
            return raw
    elif key == "executor":
        return one_of("batch.executor", raw, EXECUTORS)
    elif key in _STRINGS:
        return raw
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        raise UserError(f"batch.{key}: cannot read {raw!r}") from None
    if key in _INTEGERS and value is not None and (not isinstance(value, int) or isinstance(value, bool)):
        raise UserError(f"batch.{key} must be an integer; got {raw!r}")
    if key in _BOOLEANS and not isinstance(value, bool):
        raise UserError(f"batch.{key} must be true or false; got {raw!r}")
    return value


def compose_config(overrides: list[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The motionpred config for ``overrides`` (checked as a job's) and its ``hydra`` node (unresolved).

    ``allow_targets`` is taken as ``motionpred`` takes it, from the command line or the environment only
    (:func:`motionpred.framework.config.targets.allowed_by_user`).
    """
    from hydra import compose, initialize_config_dir
    from motionpred.framework.cli.main import job_config

    use_plugin_configs()
    for folder in [*search_path_folders(overrides), *(folder for _, folder in checked_config_dirs())]:
        if folder.is_dir():
            check_config_folder(folder)  # alias bombs and deep nesting, before Hydra loads the files whole
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    hydra_node = OmegaConf.to_container(cfg.hydra, resolve=False)
    with open_dict(cfg):
        del cfg["hydra"]
    config = job_config(cfg)
    config[SETTING] = allowed_by_user(config, overrides)
    return config, hydra_node  # type: ignore[return-value]


def default_directory() -> Path:
    """``outputs/batch/<date>/<time>`` (with a suffix if that exists)."""
    base = Path("outputs") / "batch" / time.strftime("%Y-%m-%d") / time.strftime("%H-%M-%S")
    candidate, number = base, 1
    while candidate.exists():
        candidate, number = base.with_name(f"{base.name}_{number}"), number + 1
    return candidate


def batch(arguments: Sequence[str]) -> int:
    """Run the command; returns the exit status (0, :data:`INCOMPLETE_STATUS`, or 128 + a signal's number).

    The batch holds its folder while it runs (:func:`motionpred.framework.run.run_lock.held`, the lock
    of ``motionpred``'s runs): a second batch, run or sweep into the same folder is refused meanwhile.
    """
    began = time.perf_counter()
    settings, overrides = split_arguments(arguments)
    config, hydra_node = compose_config(overrides)
    targets = batch_targets(settings, {**config, "hydra": hydra_node})
    envelope = envelope_info(config)
    workers = settings["workers"] if settings["workers"] is not None else default_workers()
    directory = Path(settings["dir"]) if settings["dir"] else default_directory()
    digest = config_digest({**config, "target": None, "warm_start": settings["warm_start"]})
    # The sweep report's process is forked before the workers: it imports the report's modules while they solve.
    in_advance = settings["report"] and envelope is None
    with held(directory, "batch.dir"), report_in_advance(in_advance) as reporter:
        finished = claim_directory(directory, targets, digest, settings["resume"])
        info = {
            "command": [PROG, *arguments],
            "overrides": overrides,
            "settings": settings,
            "targets": len(targets),
            "workers": workers,
            "config_digest": digest,
            "started_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "git_commit": git_commit(),
            "versions": package_versions(),
            "machine": machine(),
        }
        if envelope is not None:
            info["envelope"] = envelope
        write_json(directory / BATCH_INFO_FILE, {**info, "state": "running"})
        print(
            f"{PROG}: {len(targets)} targets ({len(finished)} already finished), {workers} worker(s), "
            f"{settings['executor']} executor; output: {directory}",
            flush=True,
        )
        if envelope is not None and envelope.get("note"):
            print(f"{PROG}: reach envelope, {envelope['mode']} mode: {envelope['note']}", flush=True)
        step = max(1, len(targets) // 10)
        shown = [0]

        def progress(done: int, total: int, counts: dict[str, int], elapsed: float) -> None:
            if done - shown[0] >= step or done == total:
                shown[0] = done
                print(
                    f"{PROG}: [{done}/{total}] "
                    + ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
                    + f", {elapsed:.1f} s",
                    flush=True,
                )

        solving = time.perf_counter()
        with interrupts_as_keyboard_interrupt() as received:
            summary = run_batch(
                config,
                targets,
                workers=workers,
                chunk=settings["chunk"],
                directory=directory,
                files=settings["files"],
                progress=progress,
                executor=settings["executor"],
                warm_start=settings["warm_start"],
                ray_address=settings["ray_address"],
                finished=finished,
            )
        solve_seconds = time.perf_counter() - solving
        counts = {str(key): int(value) for key, value in summary["status"].value_counts().items()}
        info.update(status_counts=counts, solve_wall_seconds=solve_seconds, state="interrupted" if received else "done")
        reporting = time.perf_counter()
        model = build_plugins(config).model if envelope is not None else None
        report = write_batch(
            directory, summary, info, report=settings["report"] and not in_advance, envelope=envelope, model=model
        )
        if in_advance:
            report = reporter.write(directory, summary)
        report_seconds = time.perf_counter() - reporting
        print(
            f"{PROG}: {len(targets)} targets: "
            + ", ".join(f"{count} {status}" for status, count in counts.items())
            + f"; solving {solve_seconds:.1f} s wall, report {report_seconds:.1f} s, total "
            f"{time.perf_counter() - began:.1f} s"
        )
        for row in summary[summary["status"].isin(["error", CRASHED])].head(5).itertuples():
            print(f"{PROG}:   {row.status} at target {row.label}: {row.message}")
        print(f"{PROG}: summary: {directory / SUMMARY_FILE}" + (f"; report: {report}" if report else ""))
        lost = {status: counts[status] for status in (CRASHED, MISSING) if counts.get(status)}
        if lost:
            why = f" (interrupted by {signal.Signals(received[0]).name})" if received else ""
            print(
                f"{PROG}: incomplete: "
                + ", ".join(f"{n} {status}" for status, n in lost.items())
                + why
                + f"; batch.dir={directory} batch.resume=true solves them",
                file=sys.stderr,
            )
        if received:
            return 128 + received[0]
        return INCOMPLETE_STATUS if lost else 0


def envelope_info(config: dict[str, Any]) -> dict[str, Any] | None:
    """A reach envelope's facts for batch_info.json and its report (None without an ``envelope`` node):
    ``mode``, ``model``, the shoulder ``centre`` (cm) the slices cross and, where the effort is left out, a ``note``."""
    settings = EnvelopeSettings.from_config(config)
    if settings is None:
        return None
    model = build_plugins(config).model
    facts: dict[str, Any] = {
        "mode": settings.mode,
        "model": model.label,
        "centre": [round(float(value), 6) for value in envelope_centre(model)],
    }
    note = effort_note(config) if settings.mode == "posture" else None
    if note:
        facts["note"] = note
    return facts


def claim_directory(directory: Path, targets: Any, digest: str, resume: bool) -> dict[int, dict[str, Any]]:
    """Check the batch folder and return the finished rows to keep (resume), by target index.

    A folder holding another batch's results (summary.csv, batch_rows.jsonl) is refused unless
    resuming; a resumed folder must hold a batch of the same config (digest in batch_info.json)
    and the same targets.
    """
    taken = (directory / SUMMARY_FILE).exists() or (directory / ROWS_FILE).exists()
    if not resume:
        if taken:
            raise UserError(
                f"batch.dir: {directory} already holds a batch's results; set batch.resume=true to "
                f"finish it, or give another batch.dir"
            )
        directory.mkdir(parents=True, exist_ok=True)
        return {}
    if not taken:
        directory.mkdir(parents=True, exist_ok=True)
        return {}
    try:
        earlier = json.loads((directory / BATCH_INFO_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        earlier = {}
    if earlier.get("config_digest") != digest:
        raise UserError(
            f"batch.resume: {directory} holds a batch of another config (or no {BATCH_INFO_FILE}); "
            f"resume it with the same overrides and batch.warm_start, or give another batch.dir"
        )
    return finished_rows(directory, targets)


@contextmanager
def interrupts_as_keyboard_interrupt() -> Iterator[list[int]]:
    """SIGINT and SIGTERM raise KeyboardInterrupt while the batch solves; yields the signal numbers received.

    Only the first signal interrupts: a second one (a user pressing Ctrl-C twice) must not cut
    short the stopping of the workers and the writing of the summary.
    """
    received: list[int] = []

    def interrupt(number: int, frame: Any) -> None:
        received.append(number)
        if len(received) == 1:
            raise KeyboardInterrupt

    previous = {number: signal.signal(number, interrupt) for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield received
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def main(arguments: Sequence[str] | None = None) -> None:
    """Console script ``motionpred-batch``: a mistake, or a file that cannot be written (a full disk), ends it with one
    line on stderr and exit status 2 (the batch folder's lock is given back)."""
    arguments = list(sys.argv[1:] if arguments is None else arguments)
    if any(argument in ("-h", "--help") for argument in arguments):
        from motionpred.framework.cli.help_text import plain_text

        print(plain_text(__doc__), end="")
        return
    try:
        status = batch(arguments)
    except (UserError, HydraException, OmegaConfBaseException, FolderRefused, OSError) as error:
        if full_error_requested():
            raise
        print(f"{PROG}: error: {error_line(error)}", file=sys.stderr)
        sys.exit(USAGE_STATUS)
    sys.exit(status)


if __name__ == "__main__":
    main()
