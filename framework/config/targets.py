"""``_target_`` in a config: refused unless ``allow_targets=true``, and then only at a plugin node.

motionpred builds only registered plugins, chosen by their ``name:``
(:mod:`motionpred.framework.registry`). A config that names a class to build by
``_target_`` (Hydra's instantiate convention) is refused with one clear
line, so a config file from elsewhere cannot make a run import and call
arbitrary code. With ``allow_targets=true`` a plugin node (``model``,
``path``, ``trajectory``, ``solver``, ``objective.<term>``) may give
``_target_: package.module.Class`` instead of ``name:``; the class must
subclass that kind's interface (:func:`motionpred.framework.plugin_targets.target_class`) and gets the node's
other fields as keywords, checked like a registered plugin's. The
``hydra`` node is Hydra's own and is not looked at here
(:mod:`motionpred.framework.config.guard` checks it).

``allow_targets`` is the user's own decision: the ``motionpred`` app takes it
from the command line (``allow_targets=true``) or the environment
(``MOTIONPRED_ALLOW_TARGETS=1``) only, never from a config file
(:func:`allowed_by_user`), so that a config file cannot both allow
``_target_`` and use it.
"""

from __future__ import annotations

import os
from typing import Any, Iterator, Mapping, Sequence

from motionpred.framework.errors import UserError
from motionpred.framework.plugin_targets import INTERFACES, TARGET

#: The setting that lets plugin nodes name their class by ``_target_``.
SETTING = "allow_targets"
#: The environment variable that allows ``_target_`` like ``allow_targets=true`` on the command line.
ENVIRONMENT = "MOTIONPRED_ALLOW_TARGETS"


def check_targets(config: Mapping[str, Any]) -> bool:
    """Refuse every ``_target_`` in ``config`` (outside ``hydra``) unless allowed; returns the setting.

    Raises
    ------
    UserError
        For ``allow_targets`` that is not a bool; for any ``_target_`` when it
        is false; for a ``_target_`` outside a plugin node when it is true.
    """
    allowed = config.get(SETTING, False)
    if not isinstance(allowed, bool):
        raise UserError(f"{SETTING} must be true or false; got {allowed!r}")
    for where, target in find_targets(config):
        if not allowed:
            raise UserError(
                f"{where}: _target_ {target!r} is refused: motionpred builds only registered plugins, chosen by "
                f"'name:' (list them with motionpred-plugins); set {SETTING}=true to let a plugin node name its "
                f"class by _target_"
            )
        if not is_plugin_node(where):
            raise UserError(
                f"{where}: _target_ {target!r} is refused: only a plugin node (model, path, trajectory, "
                f"solver, objective.<term>) may name a class by _target_, even with {SETTING}=true"
            )
    return allowed


def allowed_by_user(config: Mapping[str, Any], overrides: Sequence[str]) -> Any:
    """``allow_targets`` as the user gave it: true from the command line ``overrides`` or ``MOTIONPRED_ALLOW_TARGETS=1``.

    Returns the setting to use: True when the environment allows targets, else the config's value
    (a value that is not a bool is returned as it is, for :func:`check_targets` to report).

    Raises
    ------
    UserError
        When ``allow_targets`` is true but neither the command line nor the environment set it
        (a config file did).
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if os.environ.get(ENVIRONMENT) == "1":
        return True
    allowed = config.get(SETTING, False)
    if allowed is not True:
        return allowed
    keys = [override.key_or_group for override in OverridesParser.create().parse_overrides(list(overrides))]
    if SETTING not in keys:
        raise UserError(
            f"{SETTING}: true comes from a config file and is refused: only the command line "
            f"({SETTING}=true) or the environment ({ENVIRONMENT}=1) may allow _target_"
        )
    return True


def find_targets(node: Any, where: str = "") -> Iterator[tuple[str, Any]]:
    """Every ``(config path, target)`` of a ``_target_`` key in a plain config, skipping ``hydra``."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            path = f"{where}.{key}" if where else str(key)
            if path == "hydra":
                continue
            if key == TARGET:
                yield where or "config", value
            else:
                yield from find_targets(value, path)
    elif isinstance(node, (list, tuple)):
        for index, value in enumerate(node):
            yield from find_targets(value, f"{where}[{index}]")


def is_plugin_node(where: str) -> bool:
    """Whether a config path is a plugin node: ``model``, ``path``, ... or ``objective.<term>``."""
    kind, _, rest = where.partition(".")
    return (kind in INTERFACES and kind != "objective" and not rest) or (
        kind == "objective" and bool(rest) and "." not in rest and "[" not in rest
    )
