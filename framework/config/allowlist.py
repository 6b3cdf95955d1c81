"""What a config file from outside the project may set: an allowlist, checked on the composed config.

A config file from a folder other than motionpred's own ``conf/`` (``--config-dir``, ``--config-path``,
``hydra.searchpath``, a plugin package's folder) is data. :func:`check_outside_config` compares the config
composed with those folders against the config composed from the project's own files with the same command
line (the *baseline*), and refuses every difference that is not allowed:

* outside ``hydra``: a top-level key must be a declared field (:data:`motionpred.framework.config.settings.FIELDS`,
  less ``allow_targets``), a plugin group (:data:`motionpred.framework.registry.KINDS`) or a field one of the
  project's own experiments adds (``reach``); a plugin node may hold only ``name`` and the fields its
  class's constructor declares (:mod:`motionpred.framework.plugin_fields`), and no ``_target_``;
* under ``hydra``: every key must equal the baseline's except those of :data:`HYDRA_KEYS` (documented in
  docs/safety.md), each with a plain value once its interpolations are resolved. A Hydra config group
  option (``hydra/sweeper: optuna``) may be chosen if the project's own search path has it: the baseline
  is composed with the same choice.

Whatever the command line itself sets is the user's and is not checked here.
"""

from __future__ import annotations

import re
from typing import Any, Callable, Iterator, Mapping, Sequence

from motionpred.framework.config.containers import mapping_of
from motionpred.framework.errors import UserError
from omegaconf import DictConfig, OmegaConf

#: Where a refusal points for what is accepted.
DOCS = "docs/safety.md"
#: Keys Hydra itself fills in when it composes (the choices made, where each file came from, the overrides
#: and the folder name made of them).
COMPUTED = ("hydra.runtime", "hydra.overrides", "hydra.job.override_dirname")
#: A name: letters, digits, ``_ . , -`` (a SLURM partition, an Optuna study).
_NAME = re.compile(r"[A-Za-z0-9_.,-]+")


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _name(value: Any) -> bool:
    return isinstance(value, str) and _NAME.fullmatch(value) is not None


def _direction(value: Any) -> bool:
    values = value if isinstance(value, list) else [value]
    return all(str(getattr(item, "name", item)) in ("minimize", "maximize") for item in values)


#: (pattern of a ``hydra`` key, test of its resolved value, what is accepted): what a config file from outside
#: the project may set under ``hydra``.
HYDRA_KEYS: tuple[tuple[str, Callable[[Any], bool], str], ...] = (
    (
        r"hydra\.mode",
        lambda value: str(value) in ("RUN", "MULTIRUN", "RunMode.RUN", "RunMode.MULTIRUN"),
        "RUN or MULTIRUN",
    ),
    (
        r"hydra\.sweeper\.params\.[^.]+(\.[^.]+)*",
        lambda value: isinstance(value, (str, int, float)),
        "a sweep of values",
    ),
    (r"hydra\.sweeper\.(n_trials|n_jobs|max_failure_rate|max_batch_size)", _number, "a number"),
    (
        r"hydra\.sweeper\.sampler\.(seed|n_startup_trials|n_ei_candidates|prior_weight|popsize|sigma0)",
        _number,
        "a number",
    ),
    (r"hydra\.sweeper\.direction", _direction, "minimize or maximize"),
    (r"hydra\.sweeper\.study_name", _name, "a name (letters, digits, _ . , -)"),
    (
        r"hydra\.launcher\.(n_jobs|timeout_min|cpus_per_task|gpus_per_node|tasks_per_node|mem_gb|mem_per_cpu|nodes"
        r"|array_parallelism|max_num_timeout|batch_size|pre_dispatch|verbose)",
        _number,
        "a number",
    ),
    (r"hydra\.launcher\.(partition|account|qos|constraint)", _name, "a name (letters, digits, _ . , -)"),
)


def flatten(node: Any, where: str) -> dict[str, Any]:
    """The leaves of a plain config below ``where``: dotted key -> value (a list or an empty mapping is a leaf)."""
    if isinstance(node, Mapping) and node:
        leaves: dict[str, Any] = {}
        for key, value in node.items():
            leaves.update(flatten(value, f"{where}.{key}"))
        return leaves
    return {where: node}


def set_on_command_line(path: str, keys: Sequence[str]) -> bool:
    """Whether a command-line key (``hydra.launcher.n_jobs``, ``hydra.sweeper``) sets ``path`` or a node above it."""
    return any(path == key or path.startswith(f"{key}.") for key in keys)


def hydra_differences(full: DictConfig, baseline: DictConfig, keys: Sequence[str]) -> Iterator[str]:
    """The ``hydra`` keys whose values differ between ``full`` and ``baseline`` (unresolved), less those Hydra
    computes (:data:`COMPUTED`) and those the command line sets."""
    ours = flatten(OmegaConf.to_container(full.hydra, resolve=False), "hydra")
    theirs = flatten(OmegaConf.to_container(baseline.hydra, resolve=False), "hydra")
    for path in sorted(set(ours) | set(theirs)):
        if path.startswith(COMPUTED) or set_on_command_line(path, keys):
            continue
        if path not in ours and any(other.startswith(f"{path}.") for other in ours):
            continue  # an empty node (params: null) filled in: its keys are checked
        if ours.get(path, ...) != theirs.get(path, ...):
            yield path


PARAMS = "hydra.sweeper.params."


def _node_and_key(config: DictConfig, path: str) -> tuple[Any, str]:
    """The parent node of a dotted ``path`` and the key in it (a sweep's param keys may hold dots themselves)."""
    if path.startswith(PARAMS):
        return config.hydra.sweeper.params, path.removeprefix(PARAMS)
    parent, _, key = path.rpartition(".")
    return OmegaConf.select(config, parent), key


def _unresolved(config: DictConfig, path: str) -> Any:
    """The value at ``path`` as written (interpolations not resolved), or ``"(removed)"`` where it is gone."""
    node, key = _node_and_key(config, path)
    if not isinstance(node, DictConfig) or key not in node:
        return "(removed)"
    value = node._get_node(key)
    if isinstance(value, DictConfig):
        return mapping_of(value)
    return value._value() if value is not None else "(removed)"


def _resolved(config: DictConfig, path: str) -> Any:
    """The value at ``path`` with its interpolations resolved (an exception where they do not resolve)."""
    node, key = _node_and_key(config, path)
    return node[key]


def check_hydra(full: DictConfig, baseline: DictConfig, keys: Sequence[str], declared: Callable[[str], bool]) -> None:
    """Refuse a ``hydra`` key that a config file from outside sets and :data:`HYDRA_KEYS` does not allow.

    Parameters
    ----------
    full, baseline : DictConfig
        The config composed with the outside folders, and from the project's own files.
    keys : sequence of str
        The dotted keys the command line sets.
    declared : callable
        Whether a top-level key of a sweep's params (``restarts``, ``objective``) is a declared field.

    Raises
    ------
    UserError
        Naming the key, and what is accepted there (or that nothing is).
    """
    for path in hydra_differences(full, baseline, keys):
        rule = next((rule for rule in HYDRA_KEYS if re.fullmatch(rule[0], path)), None)
        if rule is None:
            value = _unresolved(full, path)
            shown = value if value == "(removed)" else repr(value)
            raise UserError(
                f"{path}: {shown} comes from a config file outside motionpred's conf/, which may set under hydra "
                f"only the keys listed in {DOCS} (sweeper params over project fields, numeric sweeper and launcher "
                f"options); set it on the command line if you trust it"
            )
        _, accepts, accepted = rule
        try:
            value = _resolved(full, path)
        except Exception as error:  # noqa: BLE001 - any resolution failure: the value is not plain data
            raise UserError(
                f"{path}: its value from a config file does not resolve ({' '.join(str(error).split())[:120]}); "
                f"accepted: {accepted}"
            ) from None
        if isinstance(value, DictConfig) or not accepts(value):
            raise UserError(
                f"{path}: {value!r} from a config file is refused; accepted from a file outside conf/: {accepted}"
            )
        if path.startswith("hydra.sweeper.params."):
            field = path.removeprefix("hydra.sweeper.params.").split(".")[0].lstrip("+~")
            if not declared(field):
                raise UserError(
                    f"{path}: a sweep from a config file may sweep only the project's fields and config groups; "
                    f"{field!r} is not one (allow_targets is taken only from the command line or the environment)"
                )


#: Top-level nodes that hold data only, each checked where it is read: the solve strategy
#: (:class:`motionpred.framework.solve_strategy.StrategySettings`; its ``fallback`` names a solver plugin, not
#: code), the subject's body (:func:`motionpred.framework.dynamics.anthropometry.subject_from_config`) and the
#: obstacles the arm avoids and the viewer draws, which ``scene=table|shelf`` sets
#: (:func:`motionpred.framework.scene.obstacles.checked_obstacles`).
DATA_GROUPS = ("strategy", "subject", "obstacles")


def declared_top_level() -> frozenset[str]:
    """The top-level keys a config file may set: the settings' fields, the plugin groups, and the fields the
    project's own experiments add (``reach``, ``reach_targets``)."""
    import yaml
    from motionpred.framework.config.loading import CONF_DIR
    from motionpred.framework.config.settings import FIELDS
    from motionpred.framework.registry import KINDS

    keys = {*FIELDS, *KINDS, *DATA_GROUPS}
    for path in sorted((CONF_DIR / "experiment").glob("*.yaml")):
        node = yaml.safe_load(path.read_text(encoding="utf-8"))
        if isinstance(node, dict):
            keys.update(str(key) for key in node if key not in ("defaults", "hydra"))
    return frozenset(keys)


def allowed_on_command_line(keys: Sequence[str]) -> bool:
    """Whether the user allowed ``_target_``: ``allow_targets=true`` on the command line or
    ``MOTIONPRED_ALLOW_TARGETS=1`` (its value is checked where it is used)."""
    import os

    from motionpred.framework.config.targets import ENVIRONMENT, SETTING

    return os.environ.get(ENVIRONMENT) == "1" or SETTING in keys


def check_project_fields(config: Mapping[str, Any], keys: Sequence[str], declared: frozenset[str]) -> None:
    """Refuse a top-level key outside ``declared``, ``allow_targets`` set by a file, and in a plugin node a
    ``_target_`` (unless the user allowed it) or a field its class does not declare; keys the command line sets
    (``keys``) are the user's.

    Raises
    ------
    UserError
        Naming the key and what is accepted.
    """
    from motionpred.framework.config.targets import ENVIRONMENT, SETTING
    from motionpred.framework.registry import KINDS

    allowed = allowed_on_command_line(keys)
    if config.get(SETTING) is True and not allowed:
        raise UserError(
            f"{SETTING}: true comes from a config file and is refused: only the command line "
            f"({SETTING}=true) or the environment ({ENVIRONMENT}=1) may allow _target_"
        )
    for key, value in config.items():
        if key in KINDS:  # a group chosen on the command line may still get fields from a file
            for where, node in plugin_nodes(str(key), value):
                check_plugin_node(str(key), where, node, allowed)
        elif key not in ("hydra", SETTING, *declared) and not set_on_command_line(str(key), keys):
            raise UserError(
                f"{key}: not a field of motionpred, which a config file from outside its conf/ may not add; "
                f"accepted: {', '.join(sorted(declared - {SETTING}))} (see {DOCS}), or +{key}=VALUE on the command line"
            )


def plugin_nodes(kind: str, node: Any) -> Iterator[tuple[str, Any]]:
    """The plugin nodes of a group's node: the node itself, or each term of a collection (``objective``)."""
    if isinstance(node, Mapping) and "name" not in node and "_target_" not in node and node:
        if all(isinstance(term, Mapping) for term in node.values()):
            for term, value in node.items():
                yield f"{kind}.{term}", value
            return
    yield kind, node


def check_plugin_node(kind: str, where: str, node: Any, allowed: bool) -> None:
    """A plugin node from a file: ``name`` and its class's declared fields, or ``_target_`` if the user allowed it."""
    from motionpred.framework.plugin_fields import check_fields
    from motionpred.framework.registry import REGISTRY

    if not isinstance(node, Mapping):
        return  # not a node: the registry reports it when it builds the plugin
    if "_target_" in node:
        if not allowed:
            raise UserError(
                f"{where}: _target_ {node['_target_']!r} is refused: motionpred builds only registered plugins, "
                f"chosen by 'name:' (list them with motionpred-plugins); set allow_targets=true to let a plugin node "
                f"name its class by _target_"
            )
        return
    if "name" not in node:
        return
    cls = REGISTRY.get(kind, str(node["name"]))
    fields = {key: value for key, value in node.items() if key != "name"}
    prefix = f"{kind}.{cls.plugin_name}" if where != kind else kind
    check_fields(f"{kind}.{cls.plugin_name}", prefix, cls, fields)
