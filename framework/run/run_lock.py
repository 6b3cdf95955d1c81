"""One run, one folder: a run or sweep never writes into a folder another live run holds or another run filled.

:class:`FolderLock`, a Hydra callback configured in ``conf/config.yaml`` before the sweep report, takes
the output folder when a run (``on_run_start``) or a sweep (``on_multirun_start``) starts, before Hydra
writes anything there, and gives it back at the end:

* the lock is the file ``.motionpred.lock`` (the owner's pid, host and start time), created atomically
  (a complete file linked into place, so two runs starting at once cannot both get it). A lock whose
  owner is gone (its pid is not alive on this host, or is this very process, which runs one app at a
  time) is stale and taken over; a lock from another host cannot be checked and counts as live.
* a run's folder may already hold a run only of the same config (its ``.hydra/config.yaml``, less
  ``resume`` and ``score``): the same command again, or ``resume=true``.
* a sweep's folder keeps ``.motionpred-sweep.json``, a digest of the sweep (its config, its sweep
  overrides and sweeper settings); a second sweep into that folder must have the same digest.

Every run folder is locked: a single run's, the sweep's, and each sweep job's (``on_job_start``); a run is
refused a folder inside a live sweep's folder, and a sweep one whose job folders a live run holds.
Symlinks at ``.hydra`` or at a result file are refused (a write would follow them elsewhere), and
``hydra.output_subdir`` must stay inside the run folder.

Hydra turns an exception in a callback into a warning, so a refusal is :class:`FolderRefused`, a
``BaseException`` that :func:`motionpred.framework.cli.errors.run_reporting_errors` reports as one line (exit 2).

Default folders cannot collide: ``hydra.run.dir`` and ``hydra.sweep.dir`` end in
``${motionpred_unique:}``, a short random suffix (resolver registered by :func:`register_resolver`).
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import socket
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from hydra.experimental.callback import Callback
from motionpred.framework.config.containers import list_of, mapping_of
from motionpred.framework.results.provenance import NOT_IN_DIGEST
from omegaconf import DictConfig, OmegaConf

LOCK_FILE = ".motionpred.lock"
SWEEP_FILE = ".motionpred-sweep.json"
#: The resolver that gives default output folders a unique suffix.
UNIQUE_RESOLVER = "motionpred_unique"
#: Files whose presence means a folder holds a run's results.
RESULT_FILES = ("result.json", "trajectory.csv", "problem.json")


class FolderRefused(BaseException):
    """A run or sweep refused at its start (its output folder, or a sweep setting that cannot work); the message
    is one line."""


def register_resolver() -> None:
    """Register ``${motionpred_unique:}``: 6 random hex digits, the same for every use within one config.

    The value is cached per config (``use_cache``), and Hydra copies that cache into each job of a
    sweep, so a sweep folder's name is the same in the launching process and its workers.
    """
    if not OmegaConf.has_resolver(UNIQUE_RESOLVER):
        OmegaConf.register_new_resolver(UNIQUE_RESOLVER, lambda: secrets.token_hex(3), use_cache=True)


def acquire(folder: Path, field: str) -> Path:
    """Take ``folder`` (created if needed) for this process; returns the lock file.

    Raises
    ------
    FolderRefused
        When a live run holds the folder, or the folder cannot be created.
    """
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise FolderRefused(f"{field}: cannot create {folder}: {error.strerror}") from None
    lock = folder / LOCK_FILE
    mine = {"pid": os.getpid(), "host": socket.gethostname(), "started_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    for _ in range(3):
        if _create(lock, mine, field):
            return lock
        holder = _read(lock)
        if holder is not None and not is_stale(holder):
            raise FolderRefused(
                f"{field}: {folder} is in use by the live run pid {holder.get('pid')} on host {holder.get('host')} "
                f"(since {holder.get('started_at')}; lock file {lock}); give another {field}, or leave it out for a "
                f"new folder"
            )
        lock.unlink(missing_ok=True)
    raise FolderRefused(f"{field}: cannot take {folder}: its lock file {lock} keeps changing")


@contextmanager
def held(folder: Path, field: str) -> Iterator[None]:
    """Hold ``folder`` (:func:`acquire`) for the ``with`` block; ``field`` names it in a refusal."""
    lock = acquire(folder, field)
    try:
        yield
    finally:
        release(lock)


def release(lock: Path) -> None:
    """Remove ``lock`` if this process holds it."""
    holder = _read(lock)
    if holder is not None and holder.get("pid") == os.getpid() and holder.get("host") == socket.gethostname():
        lock.unlink(missing_ok=True)


def is_stale(holder: dict[str, Any]) -> bool:
    """Whether a lock's owner is gone: its pid is not alive on this host, or is this process."""
    if holder.get("host") != socket.gethostname():
        return False
    pid = holder.get("pid")
    if not isinstance(pid, int) or pid <= 0 or pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # alive, another user's
        return False
    return False


def _create(lock: Path, record: dict[str, Any], field: str) -> bool:
    """Put a complete lock file in place unless one exists; False when one does."""
    temporary = lock.with_name(f"{lock.name}.{secrets.token_hex(6)}.tmp")
    try:
        temporary.write_text(json.dumps(record), encoding="utf-8")
        os.link(temporary, lock)
        return True
    except FileExistsError:
        return False
    except OSError as error:
        raise FolderRefused(f"{field}: cannot write in {lock.parent}: {error.strerror}") from None
    finally:
        temporary.unlink(missing_ok=True)


def _read(path: Path) -> dict[str, Any] | None:
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def check_folder_files(folder: Path, config: DictConfig, field: str) -> None:
    """Refuse symlinks at ``.hydra`` or the result files of ``folder``, and an ``hydra.output_subdir`` outside it.

    Raises
    ------
    FolderRefused
        Naming the path and why.
    """
    subdir = config.hydra.get("output_subdir")
    for name in (str(subdir or ".hydra"), *RESULT_FILES):
        if (folder / name).is_symlink():
            raise FolderRefused(
                f"{field}: {folder / name} is a symbolic link, which is refused (a write would follow it "
                f"elsewhere); remove it, or give another {field}"
            )
    if subdir is not None:
        parts = Path(os.path.normpath(str(subdir))).parts
        if Path(str(subdir)).is_absolute() or not parts or parts[0] in ("..", "."):
            raise FolderRefused(
                f"hydra.output_subdir: {str(subdir)!r} is refused: it must name a folder inside the run folder "
                f"{folder} (default .hydra)"
            )


def live_holder(folders: Iterator[Path]) -> Path | None:
    """The first of ``folders`` whose lock file a live run holds, or None."""
    for folder in folders:
        holder = _read(folder / LOCK_FILE)
        if holder is not None and not is_stale(holder):
            return folder
    return None


def job_part(config: DictConfig) -> dict[str, Any]:
    """A composed config less its ``hydra`` node and the keys that do not change results, unresolved."""
    container = mapping_of(config)
    return {key: value for key, value in container.items() if key != "hydra" and key not in NOT_IN_DIGEST}


def check_run_folder(folder: Path, config: DictConfig) -> None:
    """Refuse a run folder that holds a run of another config (``.hydra/config.yaml``) or unknown results."""
    saved = folder / ".hydra" / "config.yaml"
    if saved.is_file():
        try:
            theirs = OmegaConf.to_container(OmegaConf.load(saved), resolve=False)
        except Exception:  # an unreadable config is not this run's
            theirs = None
        if not isinstance(theirs, dict) or {k: v for k, v in theirs.items() if k not in NOT_IN_DIGEST} != job_part(
            config
        ):
            raise FolderRefused(
                f"hydra.run.dir: {folder} already holds another run (its .hydra/config.yaml is another config); give "
                f"another hydra.run.dir, or leave it out for a new folder"
            )
        return
    found = [name for name in RESULT_FILES if (folder / name).exists()]
    if found:
        raise FolderRefused(
            f"hydra.run.dir: {folder} already holds results ({', '.join(found)}) of a run whose config "
            f"is not there to compare; give another hydra.run.dir, or leave it out for a new folder"
        )


def sweep_identity(config: DictConfig) -> dict[str, Any]:
    """What makes a sweep the same sweep: its config, its sweep overrides and its sweeper (a digest), and when it began."""
    overrides = [
        str(item)
        for item in list_of(config.hydra.overrides.task)
        if str(item).lstrip("+~").split("=")[0] not in NOT_IN_DIGEST
    ]
    sweeper = OmegaConf.to_container(config.hydra.sweeper, resolve=False)
    text = json.dumps(
        {"config": job_part(config), "overrides": overrides, "sweeper": sweeper}, sort_keys=True, default=str
    )
    return {
        "digest": hashlib.sha256(text.encode("utf-8")).hexdigest(),
        "started_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "overrides": overrides,
    }


def check_sweep_folder(folder: Path, identity: dict[str, Any], resume: bool) -> None:
    """Refuse a sweep folder that holds another sweep (:data:`SWEEP_FILE` of another digest).

    A folder with job folders but no :data:`SWEEP_FILE` (a sweep of an older motionpred) is taken only
    with ``resume=true``, whose per-job config digests keep the results apart.
    """
    theirs = _read(folder / SWEEP_FILE)
    if theirs is not None:
        if theirs.get("digest") != identity["digest"]:
            raise FolderRefused(
                f"hydra.sweep.dir: {folder} already holds another sweep (begun {theirs.get('started_at')}, overrides "
                f"{' '.join(theirs.get('overrides') or []) or 'none'}); give another hydra.sweep.dir, or leave it out "
                f"for a new folder"
            )
        return
    if not resume and any(folder.glob("*/.hydra")):
        raise FolderRefused(
            f"hydra.sweep.dir: {folder} already holds job folders of a sweep whose config is not "
            f"recorded; give another hydra.sweep.dir, or resume=true to resume it"
        )


class FolderLock(Callback):
    """Takes the run's or sweep's output folder at its start and gives it back at its end."""

    def __init__(self) -> None:
        self.lock: Path | None = None
        self.job_lock: Path | None = None

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        folder = Path(str(config.hydra.run.dir))
        check_folder_files(folder, config, "hydra.run.dir")
        sweep = live_holder(iter(folder.resolve().parents))
        if sweep is not None:
            raise FolderRefused(
                f"hydra.run.dir: {folder} lies inside {sweep}, which a live run or sweep holds; give another "
                f"hydra.run.dir, or leave it out for a new folder"
            )
        self.lock = acquire(folder, "hydra.run.dir")
        try:
            check_run_folder(folder, config)
        except FolderRefused:
            release(self.lock)
            raise

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        """A sweep job takes its own folder too (a single run's is taken by :meth:`on_run_start`)."""
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        if HydraConfig.get().mode != RunMode.MULTIRUN:
            return
        folder = Path(HydraConfig.get().runtime.output_dir)
        check_folder_files(folder, config, "hydra.sweep.subdir")
        self.job_lock = acquire(folder, "hydra.sweep.subdir")

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        if self.job_lock is not None:
            release(self.job_lock)
            self.job_lock = None

    def on_run_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self.lock is not None:
            release(self.lock)

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        folder = Path(str(config.hydra.sweep.dir))
        for job in sorted(folder.glob("*/")) if folder.is_dir() else []:
            check_folder_files(job, config, "hydra.sweep.dir")
        held_job = live_holder(iter(sorted(path for path in folder.glob("*") if path.is_dir())))
        if held_job is not None:
            raise FolderRefused(
                f"hydra.sweep.dir: its job folder {held_job} is held by a live run; give another hydra.sweep.dir, "
                f"or leave it out for a new folder"
            )
        self.lock = acquire(folder, "hydra.sweep.dir")
        identity = sweep_identity(config)
        try:
            check_sweep_folder(folder, identity, config.get("resume") is True)
            (folder / SWEEP_FILE).write_text(json.dumps(identity, indent=2), encoding="utf-8")
        except OSError as error:
            release(self.lock)
            raise FolderRefused(f"hydra.sweep.dir: cannot write in {folder}: {error.strerror}") from None
        except FolderRefused:
            release(self.lock)
            raise

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self.lock is not None:
            release(self.lock)
