"""``motionpred-plugins``: every registered plugin, the package it comes from, what it does, its fields.

Usage::

    motionpred-plugins [KIND ...]

KIND is one or more of ``model``, ``path``, ``trajectory``, ``objective``,
``solver`` (default: all). For each plugin, kind by kind and name by name, it
prints the kind, the name and the package it comes from (``motionpred`` for
the built-in ones, else the installed distribution); the first line of its
docstring; its config fields, read from its constructor, with their types
and defaults; and the config files that choose it (a file of that kind's
config group whose ``name:`` is the plugin, in ``conf/`` or in a plugin
package's config folder), with the values they set. A broken plugin package
(a duplicate name, an entry point that fails to load) prints one line and
exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Sequence

from motionpred.framework.cli.errors import USAGE_STATUS, one_line
from motionpred.framework.errors import UserError

PROG = "motionpred-plugins"
#: Scalar values longer than this are shown by their field name only.
SHORT_VALUE = 40


def build_parser() -> argparse.ArgumentParser:
    from motionpred.framework.registry import KINDS

    parser = argparse.ArgumentParser(prog=PROG, description="List the registered motionpred plugins.")
    parser.add_argument(
        "kinds", nargs="*", metavar="KIND", help=f"plugin kinds to list: {', '.join(KINDS)} (default: all)"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``motionpred-plugins``; returns the exit status (0, or 2 on a bad KIND or a broken plugin package)."""
    from motionpred.framework.registry import KINDS

    parser = build_parser()
    args = parser.parse_args(argv)
    unknown = [kind for kind in args.kinds if kind not in KINDS]
    if unknown:
        parser.error(f"unknown KIND {unknown[0]!r}; accepted: {', '.join(KINDS)}")
    try:
        print("\n".join(listing(args.kinds)))
    except UserError as error:
        print(f"{PROG}: error: {one_line(str(error))}", file=sys.stderr)
        return USAGE_STATUS
    return 0


def listing(kinds: Sequence[str] = ()) -> list[str]:
    """The lines ``motionpred-plugins`` prints for the given kinds (all when empty)."""
    from motionpred.framework.plugin_fields import plugin_fields
    from motionpred.framework.registry import KINDS, REGISTRY

    lines: list[str] = []
    for kind in kinds or KINDS:
        choices = config_choices(kind)
        for name in REGISTRY.names(kind):
            cls = REGISTRY.get(kind, name)
            fields, open_ended = plugin_fields(cls)
            lines.append(f"{kind} {name}  ({REGISTRY.origin(kind, name)})")
            lines.append(f"    {description(cls)}")
            shown = [_field_line(field) for field in fields] + (["**kwargs (any other field)"] if open_ended else [])
            lines.extend(
                f"    {'fields:' if index == 0 else '':8} {text}" for index, text in enumerate(shown or ["none"])
            )
            found = choices.get(name, [])
            for index, (option, package, values) in enumerate(found):
                choose = f"objective=[..., {option}]" if kind == "objective" else f"{kind}={option}"
                lines.append(f"    {'config:' if index == 0 else '':8} {choose}  ({package}){_values(values)}")
            if not found:
                lines.append(f"    {'config:':8} none; add {kind}/<option>.yaml with name: {name}")
            lines.append("")
    return lines


def description(cls: type) -> str:
    """The first line of the class's own docstring."""
    doc = cls.__dict__.get("__doc__") or ""
    return doc.strip().splitlines()[0] if doc.strip() else "(no docstring)"


def config_choices(kind: str) -> dict[str, list[tuple[str, str, dict[str, Any]]]]:
    """Plugin name -> [(option, package, fields the file sets)] over the config files of ``kind``."""
    import yaml
    from motionpred.framework.config.containers import mapping_of
    from motionpred.framework.config.loading import CONF_DIR
    from motionpred.framework.config.plugin_configs import checked_config_dirs
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    choices: dict[str, list[tuple[str, str, dict[str, Any]]]] = {}
    sources: list[tuple[str, Path]] = [("motionpred", CONF_DIR), *checked_config_dirs()]
    for package, folder in sources:
        for file in sorted((folder / kind).glob("*.yaml")):
            try:
                node = OmegaConf.load(file)  # as Hydra reads it (a safe loader); interpolations left as written
            except (yaml.YAMLError, OmegaConfBaseException) as error:
                raise UserError(f"config file {file} cannot be read: {str(error).splitlines()[0]}") from None
            data = mapping_of(node) if isinstance(node, DictConfig) else {}
            values = {key: value for key, value in data.items() if key != "name"}
            choices.setdefault(str(data.get("name")), []).append((file.stem, package, values))
    return choices


def _field_line(field: Any) -> str:
    kind = f": {field.annotation}" if field.annotation else ""
    return f"{field.name}{kind}  (required)" if field.required else f"{field.name}{kind} = {field.default!r}"


def _values(values: dict[str, Any]) -> str:
    if not values:
        return ""
    shown = [f"{key}={value!r}" if _short(value) else key for key, value in values.items()]
    return ": sets " + ", ".join(shown)


def _short(value: Any) -> bool:
    return isinstance(value, (str, int, float, bool, type(None))) and len(repr(value)) <= SHORT_VALUE


if __name__ == "__main__":
    sys.exit(main())
