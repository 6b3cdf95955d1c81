"""The ``motionpred`` console script: answers ``--help`` without starting Hydra, else runs the app.

Hydra's own ``--help`` composes every option of every config group (seconds);
this one lists the groups' options from the config folders (motionpred's
``conf/`` and those of installed plugin packages) and the top-level fields
with their comments from ``conf/config.yaml``, in a fraction of that.
``--hydra-help`` still gives Hydra's. When the run is done, the objects still alive are
left to the process's exit (:func:`leave_the_heap_to_the_exit`).
"""

from __future__ import annotations

import gc
import sys
from pathlib import Path

#: The config groups a user chooses options of, in the order they are listed.
GROUPS = ("model", "path", "trajectory", "objective", "solver", "subject", "motor_model", "experiment")
USAGE = """\
usage: motionpred [GROUP=OPTION ...] [FIELD=VALUE ...] [+experiment=NAME] [-m] [--cfg job] [--config-dir DIR]

Predicts a human upper-body motion by optimization: the hand on a path, the joints within their limits,
minimizing the chosen objectives. With no arguments: the 21-DOF example of Farrell's 2004 report. -m runs a sweep over
comma-separated values (motionpred -m +experiment=compare_seed); --cfg job prints the composed config
without running it; --config-dir DIR adds a folder of your own config files; --hydra-help: Hydra's options.
"""


#: How the config of an old option name begins (``solver=sqp``): it only names the new spelling, and is not listed.
OLD_NAME = "# Old name:"


def group_options(folders: list[Path]) -> dict[str, list[str]]:
    """The option names of each group in :data:`GROUPS` found in ``folders`` (each laid out like ``conf/``),
    without the old names (:data:`OLD_NAME`)."""
    options: dict[str, list[str]] = {group: [] for group in GROUPS}
    for folder in folders:
        for group in GROUPS:
            paths = sorted((folder / group).glob("*.yaml"))
            options[group].extend(
                path.stem for path in paths if not path.read_text(encoding="utf-8").startswith(OLD_NAME)
            )
    return options


def top_level_fields(config_file: Path) -> list[str]:
    """``  field: default  # comment`` for each top-level field of the primary config (not ``defaults``, ``hydra``)."""
    lines = []
    for line in config_file.read_text(encoding="utf-8").splitlines():
        if not line or line[0] in " #-" or line.startswith(("defaults:", "hydra:")):
            continue
        lines.append(f"  {line}")
    return lines


def help_text() -> str:
    """The text of ``motionpred --help``."""
    from motionpred.framework.config.loading import CONF_DIR
    from motionpred.framework.config.plugin_configs import checked_config_dirs

    folders = [CONF_DIR, *(folder for _, folder in checked_config_dirs())]
    lines = [USAGE, "config groups (GROUP=OPTION; an experiment is added with +experiment=NAME):"]
    for group, names in group_options(folders).items():
        lines.append(f"  {group:11s} {', '.join(names)}")
    lines += ["", "fields (FIELD=VALUE; a plugin's own as GROUP.FIELD=VALUE, listed by motionpred-plugins):"]
    lines += top_level_fields(CONF_DIR / "config.yaml")
    return "\n".join(lines)


def main() -> None:
    """Console script ``motionpred``."""
    if any(argument in ("--help", "-h") for argument in sys.argv[1:]):
        from motionpred.framework.cli.errors import run_reporting_errors

        run_reporting_errors(lambda: print(help_text()))
        return
    from motionpred.framework.cli.main import main as run_app

    try:
        run_app()
    finally:
        leave_the_heap_to_the_exit()


def leave_the_heap_to_the_exit() -> None:
    """Freeze the objects alive now (:func:`gc.freeze`), for the end of the command.

    The interpreter's finalization runs full garbage collections over everything still alive; after a
    solve (numba's typing and target contexts, the loaded kernels) they take 0.3-0.7 s, up to a quarter of a
    seed run. Frozen objects are skipped by them and freed with the process. Called when the work is
    done and its files are closed (atexit handlers, which flush the logs, still run).
    """
    gc.freeze()
