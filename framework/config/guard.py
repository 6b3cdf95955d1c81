"""Config files are data: checks of a ``motionpred`` command line before Hydra composes and acts on it.

Hydra itself calls code that its ``hydra`` node names: it instantiates ``hydra.callbacks``, the sweeper and
launcher (and an Optuna sampler), configures logging from ``hydra.job_logging`` (whose ``()`` and ``class``
keys name callables), sets ``hydra.job.env_set`` and runs a SLURM launcher's ``setup`` lines. So a config
file from a folder other than motionpred's own ``conf/`` (``--config-dir``, ``--config-path``,
``hydra.searchpath``, a plugin package's folder) may set only what an allowlist names
(:mod:`motionpred.framework.config.allowlist`): :func:`preflight` composes the config exactly as ``hydra.main``
will (same search path, same overrides), composes the baseline from the project's own files, and refuses every
difference the allowlist does not take, for the sweep and for each config group option a sweep chooses.
Whatever the command line itself sets is the user's. Always refused: ``--config-name`` of a config that is
not one of ``conf/`` and ``--experimental-rerun`` (which unpickles a file).

Before composing, every YAML file of the folders the command line adds (``--config-dir``, ``--config-path``,
``hydra.searchpath``) and of the plugin packages' folders is checked against the bounds of
:mod:`motionpred.framework.config.limits` (regular file, size, alias expansion, nesting), since Hydra loads them
whole; symlinked folders are followed once each. This relies on Hydra 1.3's own search-path and composition
functions (``hydra-core<1.4``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.types import RunMode
from motionpred.framework.config.allowlist import check_hydra
from motionpred.framework.config.containers import mapping_of
from motionpred.framework.config.input_files import read_bytes_limited
from motionpred.framework.config.limits import MAX_CONFIG_FILE_BYTES, MAX_CONFIG_FILES
from motionpred.framework.config.yaml_bounds import check_yaml_text
from motionpred.framework.errors import UserError
from omegaconf import DictConfig

#: The prefix of the search-path providers of plugin packages' config folders
#: (:class:`motionpred.framework.config.plugin_configs.PluginConfigs`).
PLUGIN_PROVIDER = "motionpred plugin"


def preflight(task_function: Callable[..., Any], argv: Sequence[str]) -> None:
    """Check a ``motionpred`` command line (``argv`` without the program name) before Hydra runs it.

    Raises
    ------
    UserError
        For more than one command (``-m --cfg job``), ``--experimental-rerun``, a ``--config-name`` outside
        ``conf/``, a config folder file beyond the bounds, or a config file from outside the project that
        sets what the allowlist does not take (see the module docstring).
    """
    from hydra._internal.utils import get_args_parser

    args = get_args_parser().parse_args(list(argv))
    show_cfg = args.cfg is not None
    commands = [
        name
        for name, given in (
            ("--run", args.run),
            ("--multirun", args.multirun),
            ("--cfg", show_cfg),
            ("--info", args.info is not None),
            ("--shell-completion", args.shell_completion),
        )
        if given
    ]
    if len(commands) > 1:
        raise UserError(
            f"{' and '.join(commands)} cannot be given together; give one of --run, --multirun, --cfg, "
            f"--info and --shell-completion"
        )
    if args.resolve and not (show_cfg or args.help):
        raise UserError("--resolve works only with --cfg or --help")
    if args.experimental_rerun is not None:
        raise UserError(
            "--experimental-rerun is refused: it unpickles the file it is given, which can run any code; "
            "run the job again with its overrides (its .hydra/overrides.yaml) instead"
        )
    check_config_name(args.config_name)
    for folder in config_folders(args):
        check_config_folder(folder)
    if args.help or args.hydra_help or commands and commands[0] not in ("--run", "--multirun"):
        return
    if not outside_config_folders(args):
        return  # every config file is the project's own
    with composer(task_function, args) as compose:
        config = compose(args.overrides, RunMode.MULTIRUN)
        jobs = [args.overrides]
        if config.hydra.mode == RunMode.MULTIRUN or args.multirun:
            jobs += one_choice_each(config, args.overrides, compose.is_group)
        for overrides in jobs:  # the keys the command line itself sets are args.overrides' only
            full = config if overrides is args.overrides else compose(overrides, RunMode.RUN)
            check_outside_config(full, compose.baseline(full, args.overrides), args.overrides, compose.is_group)


def check_config_name(name: str | None) -> None:
    """``--config-name`` may name only a primary config of ``conf/`` (``config``)."""
    from motionpred.framework.config.loading import CONF_DIR

    if name is None:
        return
    primaries = sorted(path.stem for path in CONF_DIR.glob("*.yaml"))
    if name.removesuffix(".yaml") not in primaries:
        raise UserError(
            f"--config-name: {name!r} is refused: it may name only a primary config of motionpred's conf/ "
            f"({', '.join(primaries)}); add your own files with --config-dir DIR and choose them as +experiment=NAME"
        )


def config_folders(args: Any) -> list[Path]:
    """The existing folders whose config files Hydra may load besides ``conf/``: ``--config-dir``,
    ``--config-path``, the command line's ``hydra.searchpath`` (``file://`` or plain paths) and the plugin
    packages' folders."""
    from motionpred.framework.config.plugin_configs import checked_config_dirs

    folders = [Path(folder) for folder in (args.config_dir, args.config_path) if folder is not None]
    folders += search_path_folders(args.overrides)
    folders += [folder for _, folder in checked_config_dirs()]
    return [folder for folder in folders if folder.is_dir()]


def search_path_folders(overrides: Sequence[str]) -> list[Path]:
    """The folders (``file://`` or plain paths) that a command line's ``hydra.searchpath`` adds."""
    folders = []
    for override in OverridesParser.create().parse_overrides(list(overrides)):
        if override.key_or_group == "hydra.searchpath":
            value = override.value()
            for entry in value if isinstance(value, list) else [value]:
                if not str(entry).startswith("pkg://"):
                    folders.append(Path(str(entry).removeprefix("file://")))
    return folders


def outside_config_folders(args: Any) -> bool:
    """Whether a config file may come from a folder other than the project's own ``conf/``: one the command line
    adds (``--config-dir``, ``--config-path``, ``hydra.searchpath``) or a plugin package's."""
    from motionpred.framework.config.plugin_configs import checked_config_dirs

    return (
        args.config_dir is not None
        or args.config_path is not None
        or any("hydra.searchpath" in override for override in args.overrides)
        or bool(checked_config_dirs())
    )


def command_line_keys(overrides: Sequence[str]) -> list[str]:
    """The config keys (``hydra.callbacks.x``) and groups (``hydra/job_logging``) a command line sets, as dotted
    keys."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    return [override.key_or_group.replace("/", ".") for override in parsed]


def check_outside_config(
    full: DictConfig, baseline: DictConfig, overrides: Sequence[str], is_group: Callable[[str], bool]
) -> None:
    """Refuse what a config file from outside the project sets in ``full`` beyond the allowlist
    (:mod:`motionpred.framework.config.allowlist`); ``baseline`` is composed from the project's own files, and
    ``is_group`` tells a config group (``experiment``, which a sweep may choose) from a field."""
    from motionpred.framework.config.allowlist import check_project_fields, declared_top_level

    keys = command_line_keys(overrides)
    fields = declared_top_level()
    check_hydra(
        full,
        baseline,
        keys,
        lambda field: (
            field != "allow_targets" and not field.startswith("hydra") and (field in fields or is_group(field))
        ),
    )
    check_project_fields(mapping_of(full), keys, fields)


def one_choice_each(config: DictConfig, overrides: Sequence[str], is_group: Callable[[str], bool]) -> list[list[str]]:
    """For each value of each swept config group (command line or ``hydra.sweeper.params``), the overrides that
    choose it alone: the sweep's fixed overrides plus that one choice.

    A job's ``hydra`` node (its logging, its environment) comes from its own config, so each group option a
    sweep may choose is checked once; other swept values (numbers) cannot bring a ``hydra`` node.
    """
    node = config.hydra.sweeper.get("params")
    params = mapping_of(node) if isinstance(node, DictConfig) else {}
    arguments = [*overrides, *(f"{key}={value}" for key, value in params.items())]
    parsed = OverridesParser.create().parse_overrides(arguments)
    fixed = [override.input_line for override in parsed if override.input_line and not override.is_sweep_override()]
    chosen: list[list[str]] = []
    for override in parsed:
        if not override.is_sweep_override() or not is_group(override.key_or_group):
            continue
        try:
            values = list(override.sweep_string_iterator())
        except Exception:  # an interval or another sweep that does not list values: numbers, not options
            continue
        chosen.extend([*fixed, f"{override.get_key_element()}={value}"] for value in values)
    return chosen


def check_config_folder(folder: Path) -> None:
    """Every YAML file below a config folder, at any depth and through symlinked folders (each real folder
    once): a regular file within :data:`MAX_CONFIG_FILE_BYTES` that does not expand beyond
    :data:`motionpred.framework.config.limits.MAX_YAML_NODES` nodes nor nest too deeply; at most
    :data:`MAX_CONFIG_FILES` files.

    A file that does not parse is left to Hydra, which reports it if it loads it.
    """
    for count, path in enumerate(yaml_files(folder), start=1):
        if count > MAX_CONFIG_FILES:
            raise UserError(
                f"config folder {folder} holds more than {MAX_CONFIG_FILES} YAML files "
                f"(motionpred.framework.config.limits.MAX_CONFIG_FILES); give a folder of config groups"
            )
        what = f"config file {path}"
        data = read_bytes_limited(what, path, MAX_CONFIG_FILE_BYTES)
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as error:
            raise UserError(
                f"{what} is not UTF-8 text (byte {data[error.start]:#04x} at offset {error.start}); save it as UTF-8"
            ) from None
        check_yaml_text(what, text, parse_errors=False)


def yaml_files(folder: Path) -> Iterator[Path]:
    """The ``.yaml``/``.yml`` files below ``folder``, symlinked folders followed, each real folder visited once."""
    seen: set[str] = set()
    for root, folders, files in os.walk(folder, followlinks=True):
        real = os.path.realpath(root)
        if real in seen:
            folders.clear()
            continue
        seen.add(real)
        folders.sort()
        for name in sorted(files):
            if name.endswith((".yaml", ".yml")):
                yield Path(root) / name


class composer:
    """Composes configs as ``hydra.main`` will for these arguments: the search path built the way Hydra's
    ``_run_hydra`` builds it (the app's config folder, ``--config-path``, ``--config-dir``, plugin folders).

    Use as ``with composer(app, args) as compose: compose(overrides, RunMode.RUN)``; ``compose.is_group(name)``
    tells a config group from a field.
    """

    def __init__(self, task_function: Callable[..., Any], args: Any) -> None:
        self.task_function = getattr(task_function, "__wrapped__", task_function)
        self.args = args
        self.config_name = args.config_name if args.config_name is not None else "config"

    def __enter__(self) -> "composer":
        from hydra._internal.hydra import Hydra
        from hydra._internal.utils import (
            create_automatic_config_search_path,
            detect_calling_file_or_module_from_task_function,
            detect_task_name,
        )
        from hydra.core.config_search_path import SearchPathQuery
        from hydra.errors import SearchPathException
        from motionpred.framework.config.loading import CONF_DIR

        calling_file, calling_module = detect_calling_file_or_module_from_task_function(self.task_function)
        config_path = self.args.config_path if self.args.config_path is not None else str(CONF_DIR)
        search_path = create_automatic_config_search_path(calling_file, calling_module, config_path)
        if self.args.config_dir is not None:
            folder = os.path.abspath(self.args.config_dir)
            if not os.path.isdir(folder):
                raise SearchPathException(f"Additional config directory '{folder}' not found")
            search_path.prepend(
                provider="command-line", path=f"file://{folder}", anchor=SearchPathQuery(provider="schema")
            )
        self.hydra = Hydra.create_main_hydra2(
            task_name=detect_task_name(calling_file, calling_module), config_search_path=search_path
        )
        return self

    def __exit__(self, *_: Any) -> None:
        from hydra.core.global_hydra import GlobalHydra

        GlobalHydra.instance().clear()

    def __call__(self, overrides: Sequence[str], mode: RunMode) -> DictConfig:
        """The config for ``overrides``; in ``MULTIRUN`` mode sweep overrides are left out, as Hydra leaves them
        out of a sweep's own config (the ``hydra`` node is the same in both modes)."""
        return self.hydra.compose_config(
            config_name=self.config_name, overrides=list(overrides), run_mode=mode, with_log_configuration=False
        )

    def baseline(self, full: DictConfig, overrides: Sequence[str]) -> DictConfig:
        """The config of the project's own files (``conf/``, Hydra's and its installed plugins') for the command
        line's ``hydra`` overrides and the Hydra config group options ``full`` chose (``hydra/sweeper=optuna``).

        Raises
        ------
        UserError
            When such an option is not on the project's own search path (it comes from a file outside).
        """
        from hydra._internal.config_loader_impl import ConfigLoaderImpl
        from hydra._internal.hydra import Hydra
        from hydra._internal.utils import create_automatic_config_search_path
        from hydra.errors import HydraException
        from motionpred.framework.config.loading import CONF_DIR

        search_path = create_automatic_config_search_path(None, "motionpred.framework.cli", str(CONF_DIR))
        # the implementation's list of elements (ConfigSearchPathImpl), which the interface does not declare
        search_path.config_search_path = [  # type: ignore[attr-defined]
            element
            for element in search_path.config_search_path  # type: ignore[attr-defined]
            if not element.provider.startswith(PLUGIN_PROVIDER)
        ]
        hydra = Hydra(task_name=str(full.hydra.job.name), config_loader=ConfigLoaderImpl(search_path))
        parsed = OverridesParser.create().parse_overrides(list(overrides))
        own = [
            override.input_line
            for override in parsed
            if override.input_line
            and override.key_or_group.startswith(("hydra.", "hydra/"))
            and override.key_or_group != "hydra.searchpath"
        ]
        given = {override.key_or_group for override in parsed}
        choices = {
            group: value
            for group, value in mapping_of(full.hydra.runtime.choices).items()
            if group.startswith("hydra/") and group not in given
        }

        def compose(extra: list[str]) -> DictConfig:
            try:
                return hydra.compose_config(
                    config_name=self.config_name,
                    overrides=[*own, *extra],
                    run_mode=RunMode.RUN,
                    with_log_configuration=False,
                )
            except HydraException as error:
                raise UserError(
                    f"{' '.join(extra) or 'the hydra node'}: a config file from outside motionpred's conf/ chooses "
                    f"a Hydra option that only such a folder provides, which is refused ({' '.join(str(error).split())[:160]})"
                ) from None

        baseline, extra = compose([]), []
        for depth in sorted({group.count("/") for group in choices}):  # hydra/sweeper before hydra/sweeper/sampler
            own_choices = mapping_of(baseline.hydra.runtime.choices)
            more = [
                f"{'' if group in own_choices else '+'}{group}={'null' if value is None else value}"
                for group, value in sorted(choices.items())
                if group.count("/") == depth and own_choices.get(group, ...) != value
            ]
            if more:
                extra += more
                baseline = compose(extra)
        return baseline

    def is_group(self, name: str) -> bool:
        """Whether ``name`` (``experiment``, ``model``, ``hydra/launcher``) is a config group on the search path."""
        return bool(self.hydra.config_loader.get_group_options(name))
