"""How the ``motionpred`` command reports a mistake: one line on stderr and exit status 2.

A :class:`~motionpred.framework.errors.UserError` raised in a job is reported by the
job itself (:mod:`motionpred.framework.cli.main`). What goes wrong before a job starts is
Hydra's: an unknown config group option (``solver=foo``), an override it
cannot parse, a key the config does not have, a plugin package that fails to
load (raised while Hydra builds its search path). Hydra prints those as
several lines and exits with 1; :func:`run_reporting_errors` makes each one
line that names the field and, for a config group, the known options.

Hydra prints its own report unless the environment variable
``HYDRA_FULL_ERROR=1`` makes it re-raise; so while the app runs,
:func:`run_reporting_errors` sets it (recording in ``MOTIONPRED_FULL_ERROR``
that the user did not) and catches the errors itself. A user who sets
``HYDRA_FULL_ERROR=1`` gets the full traceback of every error, user
mistakes included.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Callable, Sequence

import yaml
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from motionpred.framework.config.yaml_bounds import yaml_error_line
from motionpred.framework.errors import UserError
from motionpred.framework.run.run_lock import FolderRefused
from omegaconf.errors import OmegaConfBaseException

FULL_ERROR = "HYDRA_FULL_ERROR"
#: The user's own HYDRA_FULL_ERROR ("1" or "0") while motionpred sets that variable for Hydra.
USER_FULL_ERROR = "MOTIONPRED_FULL_ERROR"
#: Exit status of a run a user mistake stopped.
USAGE_STATUS = 2
OVERRIDE_GRAMMAR = "https://hydra.cc/docs/1.2/advanced/override_grammar/basic/"


def full_error_requested() -> bool:
    """Whether the user asked for full tracebacks (``HYDRA_FULL_ERROR=1``)."""
    return os.environ.get(USER_FULL_ERROR, os.environ.get(FULL_ERROR)) == "1"


def one_line(text: str) -> str:
    """``text`` with every run of whitespace, newlines included, made one space."""
    return " ".join(str(text).split())


def run_reporting_errors(app: Callable[[], None], prog: str = "motionpred") -> None:
    """Run a Hydra app; a configuration mistake ends it with one line on stderr and exit status 2.

    Raises
    ------
    SystemExit
        With status 2 after a :class:`~motionpred.framework.errors.UserError`, a Hydra
        error, an OmegaConf error, a YAML error in a config file, a refused
        output folder (:class:`~motionpred.framework.run.run_lock.FolderRefused`) or a file
        that cannot be written (``OSError``: a read-only or full disk); other
        exceptions (bugs) propagate with their traceback.
    """
    if full_error_requested():
        app()
        return
    saved = {name: os.environ.get(name) for name in (FULL_ERROR, USER_FULL_ERROR)}
    os.environ[USER_FULL_ERROR] = "0"
    os.environ[FULL_ERROR] = "1"
    try:
        app()
    except (UserError, HydraException, OmegaConfBaseException, yaml.YAMLError, OSError, FolderRefused) as error:
        print(f"{prog}: error: {error_line(error)}", file=sys.stderr)
        sys.exit(USAGE_STATUS)
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def error_line(error: BaseException) -> str:
    """One line for a user error, or for a Hydra, OmegaConf, YAML or file-system error, naming the field and what is accepted."""
    if isinstance(error, yaml.YAMLError):
        mark = getattr(error, "problem_mark", None)
        return yaml_error_line(f"config file {mark.name}" if mark is not None else "a config file", error)
    if isinstance(error, OSError) and not isinstance(error, HydraException):  # Hydra's missing config is an IOError
        return os_error_line(error)
    if isinstance(error, FolderRefused):
        return one_line(str(error))
    if isinstance(error, MissingConfigException) and error.missing_cfg_file:
        group, _, option = error.missing_cfg_file.rpartition("/")
        options = error.options if error.options is not None else group_options(group)
        if group and options:
            return f"{group}: unknown option {option!r}; known: {', '.join(options)}"
    if isinstance(error, OverrideParseException):
        reason = one_line(error.message.split("See https://")[0])
        return f"cannot parse the override {error.override!r}: {reason}; see {OVERRIDE_GRAMMAR}"
    cause = error.__cause__
    parent = getattr(cause, "parent_node", None)
    if isinstance(cause, OmegaConfBaseException) and "not in struct" in str(cause):
        renamed = renamed_field_line(str(cause.full_key), str(error))
        if renamed is not None:
            return renamed
    if isinstance(cause, OmegaConfBaseException) and "not in struct" in str(cause) and parent is not None:
        known = ", ".join(str(key) for key in parent.keys() if key != "hydra")
        added = str(error).rpartition(" use ")[2].strip()
        return f"{cause.full_key}: no such config field; known here: {known} (to add a new field, write {added})"
    if isinstance(error, OmegaConfBaseException):
        return one_line(str(error).split("full_key:")[0])
    text = str(error).split("Config search path:")[0].split("Set the environment variable HYDRA_FULL_ERROR")[0]
    return one_line(text)


def renamed_field_line(key: str, text: str) -> str | None:
    """The line for an override of a field that was renamed or removed (``restarts=2``, ``solver.retries=3``,
    ``solver.library=scipy``): its new spelling; None for any other field."""
    from motionpred.framework.solve_strategy import REMOVED, RENAMED

    if key in RENAMED:
        value = text.rpartition("=")[2].strip() if "=" in text else "VALUE"
        return f"{key} was renamed {RENAMED[key]}: write {RENAMED[key]}={value}; see docs/solvers.md"
    if key in REMOVED:
        return f"{key} was removed: {REMOVED[key]}; see docs/solvers.md"
    return None


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: Sequence[str] | None,
    command: Callable[[argparse.Namespace], int],
) -> int:
    """Parse ``argv`` with ``parser`` and return ``command(args)``: the exit status of a console script.

    argparse's own usage errors keep their status (2); a :class:`UserError` or an ``OSError`` in the command
    ends it with one line on stderr (``PROG: error: ...``) and status 2.
    """
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # argparse has printed its usage line and message
        return int(stop.code or 0)
    try:
        return command(args)
    except (UserError, OSError) as error:
        message = os_error_line(error) if isinstance(error, OSError) else " ".join(str(error).split())
        print(f"{prog}: error: {message}", file=sys.stderr)
        return 2


def os_error_line(error: OSError) -> str:
    """One line for a file operation that failed: ``cannot write FILE: No space left on device``."""
    where = f" {error.filename}" if error.filename else ""
    return one_line(f"cannot write{where}: {error.strerror or error}")


def group_options(group: str, argv: Sequence[str] | None = None) -> list[str]:
    """The options of a config group on motionpred's search path: third-party folders, and the
    ``--config-dir`` folders of the command line ``argv`` (default ``sys.argv``), included."""
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from motionpred.framework.config.loading import CONF_DIR

    if GlobalHydra.instance().is_initialized():
        options = GlobalHydra.instance().config_loader().get_group_options(group)
    else:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            options = GlobalHydra.instance().config_loader().get_group_options(group)
    for folder in config_dirs(sys.argv if argv is None else argv):
        options = [*options, *(path.stem for path in (Path(folder) / group).glob("*.yaml"))]
    return sorted(set(options))


def config_dirs(argv: Sequence[str]) -> list[str]:
    """The folders a command line adds to the config search path (``--config-dir DIR``, ``--config-dir=DIR``,
    ``-cd DIR``)."""
    folders = []
    for index, argument in enumerate(argv):
        if argument in ("--config-dir", "-cd") and index + 1 < len(argv):
            folders.append(argv[index + 1])
        elif argument.startswith("--config-dir="):
            folders.append(argument.partition("=")[2])
    return folders
