"""OmegaConf nodes as plain Python containers, typed (``OmegaConf.to_container`` returns a union of every kind)."""

from __future__ import annotations

from typing import Any, cast

from omegaconf import DictConfig, ListConfig, OmegaConf


def mapping_of(node: DictConfig, resolve: bool = False) -> dict[str, Any]:
    """A mapping node as a dict (interpolations resolved where ``resolve``; config keys are strings)."""
    return cast("dict[str, Any]", OmegaConf.to_container(node, resolve=resolve))


def list_of(node: ListConfig, resolve: bool = False) -> list[Any]:
    """A list node as a list (interpolations resolved where ``resolve``)."""
    return cast("list[Any]", OmegaConf.to_container(node, resolve=resolve))
