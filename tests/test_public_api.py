"""The public API for plugin authors: ``__all__`` of motionpred.framework and motionpred.framework.testing."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import motionpred.framework
import motionpred.framework.testing
import pytest

EXAMPLE_PLUGIN = Path(__file__).parent / "example_plugin"


@pytest.mark.parametrize("name", motionpred.framework.__all__)
def test_every_public_name_imports_as_the_object_of_its_module(name: str) -> None:
    namespace: dict[str, object] = {}
    exec(f"from motionpred.framework import {name}", namespace)
    defined = getattr(importlib.import_module(f"motionpred.framework.{motionpred.framework._MODULES[name]}"), name)
    assert namespace[name] is defined


def test_a_star_import_gives_exactly_the_public_names() -> None:
    namespace: dict[str, object] = {}
    exec("from motionpred.framework import *", namespace)
    assert sorted(key for key in namespace if key != "__builtins__") == sorted(motionpred.framework.__all__)


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="has no attribute 'Solvers'"):
        motionpred.framework.Solvers  # noqa: B018


@pytest.mark.parametrize("name", motionpred.framework.testing.__all__)
def test_every_testing_name_is_defined(name: str) -> None:
    assert callable(getattr(motionpred.framework.testing, name))


def test_the_example_plugin_imports_only_public_names() -> None:
    """What the example plugin (the one docs/plugins.md walks through) imports from the framework is public."""
    public = {
        "motionpred.framework.testing": set(motionpred.framework.testing.__all__),
        "": set(motionpred.framework.__all__),
    }
    used: list[tuple[str, str]] = []
    for path in sorted(EXAMPLE_PLUGIN.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("motionpred.framework"):
                used.extend((node.module or "", alias.name) for alias in node.names)
    assert len(used) >= 10
    missing = [
        f"{module}.{name}"
        for module, name in used
        if name not in public.get(module if module == "motionpred.framework.testing" else "", set())
    ]
    assert missing == []
