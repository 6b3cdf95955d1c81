"""Finding and building plugins from their config files in ``conf/``."""

from __future__ import annotations

import io
from importlib.resources import files
from pathlib import Path
from typing import Any, Mapping, cast

import yaml
from motionpred.framework.config.limits import MAX_MODEL_FILE_BYTES
from motionpred.framework.config.yaml_bounds import read_yaml_text, yaml_error_line
from motionpred.framework.errors import UserError
from motionpred.framework.model import KinematicModel
from motionpred.framework.registry import REGISTRY
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

#: The built-in config groups (``conf/<kind>/<name>.yaml``), package data of ``motionpred.conf``.
CONF_DIR = Path(str(files("motionpred.conf")))


def plain(config: Mapping[str, Any] | DictConfig) -> dict[str, Any]:
    """A config as plain Python containers (OmegaConf nodes resolved)."""
    if isinstance(config, DictConfig):
        return OmegaConf.to_container(config, resolve=True)  # type: ignore[return-value]
    return dict(config)


def read_yaml(path: Path, max_bytes: int = MAX_MODEL_FILE_BYTES) -> dict[str, Any]:
    """A YAML mapping read as Hydra reads config files; a missing, oversized or malformed file is a :class:`UserError`.

    OmegaConf's loader is PyYAML's safe loader (no Python tags) that also reads
    ``1e-3`` as a number and refuses duplicate keys, so a file means the same
    here as in a Hydra config group; interpolations are resolved. Before it is
    loaded the file must be a regular file of at most ``max_bytes`` bytes whose
    aliases expand to at most :data:`motionpred.framework.config.limits.MAX_YAML_NODES` nodes
    (:mod:`motionpred.framework.config.yaml_bounds`).
    """
    what = f"file {path}"
    text = read_yaml_text(what, path, max_bytes)
    try:
        data = OmegaConf.to_container(OmegaConf.load(io.StringIO(text)), resolve=True)
    except yaml.YAMLError as error:
        raise UserError(yaml_error_line(what, error)) from None
    except OmegaConfBaseException as error:
        raise UserError(f"{what}: {' '.join(str(error).split('full_key:')[0].split())}") from None
    if not isinstance(data, dict):
        raise UserError(f"{what} must hold a mapping; got {type(data).__name__}")
    return cast("dict[str, Any]", data)


def model_config(name: str) -> dict[str, Any]:
    """The config of a built-in model by name, or of a model YAML file by path."""
    path = Path(name)
    if path.suffix not in (".yaml", ".yml"):
        path = CONF_DIR / "model" / f"{name}.yaml"
        if not path.exists():
            known = ", ".join(sorted(p.stem for p in (CONF_DIR / "model").glob("*.yaml")))
            raise UserError(f"model: unknown model {name!r}; known: {known} (or give a path to a model .yaml file)")
    return read_yaml(path)


def load_model(model: str | Mapping[str, Any] | DictConfig, **overrides: Any) -> KinematicModel:
    """Build a kinematic model.

    Parameters
    ----------
    model : str or mapping
        A built-in model name (``"santos21"``), a path to a model YAML file, or
        a config mapping whose ``name`` field is a registered model plugin.
    **overrides
        Fields that replace those of the config (e.g. ``backend="pytorch_kinematics"``).

    Returns
    -------
    KinematicModel
    """
    config = model_config(model) if isinstance(model, str) else plain(model)
    config.update(overrides)
    return REGISTRY.create("model", config)
