"""The framework's layers, read from its source with ``ast``.

The rules:

* ``results/`` never imports ``run/`` (the run flow uses the results, not the other way round);
* ``kinematics/`` never imports ``results/`` (the metrics use the kinematics);
* the interfaces at the framework's top (:data:`INTERFACES`: what a plugin implements or receives, and the
  run's record) import at run time nothing of the project but one another; an import under
  ``if TYPE_CHECKING:`` is for annotations only and is not counted;
* no module of the framework imports, at its top, a module that imports it back (directly or through others);
* no subpackage of the framework (``config``, ``run``, ...; a module at the top, such as ``registry``, counts as
  one of its own) imports, anywhere in it, one that imports it back (directly or through others).

For the first three rules and the last every import counts, at the top of a module or inside a function, so that a rule cannot
be dodged by importing late.
"""

from __future__ import annotations

import ast
import graphlib
import importlib
import pkgutil
from pathlib import Path

import motionpred.framework
import pytest

FRAMEWORK = Path(motionpred.framework.__file__).parent
PREFIX = "motionpred.framework."
FUNCTIONS = (ast.FunctionDef, ast.AsyncFunctionDef)
#: The interfaces at the framework's top, as module names below ``motionpred.framework``.
INTERFACES = frozenset(
    {
        "checks",
        "errors",
        "measures",
        "model",
        "objective",
        "part_weights",
        "path",
        "problem",
        "run_record",
        "solver",
        "trajectory",
    }
)


def module_name(path: Path) -> str:
    """The dotted name below ``motionpred.framework`` of the module at ``path`` (``results.metrics``)."""
    parts = path.relative_to(FRAMEWORK).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def resolved(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The absolute module name of a ``from ... import`` (relative ones resolved against ``module``)."""
    if node.level == 0:
        return node.module or ""
    base = ("motionpred.framework." + module).split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def type_checking_nodes(tree: ast.Module) -> set[int]:
    """The ids of the import nodes under an ``if TYPE_CHECKING:``."""
    ids: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            ids.update(id(inner) for statement in node.body for inner in ast.walk(statement))
    return ids


def project_imports(path: Path, run_time_only: bool = False, top_only: bool = False) -> set[str]:
    """The modules below ``motionpred.framework`` the file at ``path`` imports (dotted names below it).

    ``run_time_only`` leaves out the imports under ``if TYPE_CHECKING:``, ``top_only`` those inside functions.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = type_checking_nodes(tree) if run_time_only else set()
    if top_only:
        skipped |= {id(inner) for node in ast.walk(tree) if isinstance(node, FUNCTIONS) for inner in ast.walk(node)}
    module, is_package = module_name(path), path.name == "__init__.py"
    names: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = resolved(node, module, is_package)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return {name[len(PREFIX) :] for name in names if name.startswith(PREFIX)}


def sources(folder: str) -> list[Path]:
    """The Python files of the framework's subpackage ``folder``."""
    return sorted((FRAMEWORK / folder).rglob("*.py"))


def offenders(folder: str, forbidden: str) -> list[str]:
    """``file -> module`` for each import of ``forbidden`` (a subpackage) by a file of ``folder``."""
    return [
        f"{path.relative_to(FRAMEWORK)} -> {name}"
        for path in sources(folder)
        for name in sorted(project_imports(path))
        if name == forbidden or name.startswith(forbidden + ".")
    ]


def test_the_reader_finds_the_imports_it_is_asked_about() -> None:
    """The rules below read real imports: run/ imports results/, the metrics import the kinematics."""
    assert offenders("run", "results"), "run/ is known to import results/"
    assert offenders("results", "kinematics"), "results/ is known to import kinematics/"


@pytest.mark.parametrize("folder", sorted(info.name for info in pkgutil.iter_modules([str(FRAMEWORK)]) if info.ispkg))
def test_every_subpackage_imports(folder: str) -> None:
    """Each subpackage of the framework imports on its own (no import cycle breaks it)."""
    module = importlib.import_module(PREFIX + folder)
    assert module.__name__ == PREFIX + folder


@pytest.mark.parametrize("folder", ["results", "report", "export"])
def test_results_reports_and_exports_never_import_run(folder: str) -> None:
    """results/, report/ and export/ never import run/: data goes one way."""
    assert offenders(folder, "run") == []


def test_kinematics_never_imports_results() -> None:
    """kinematics/ never imports results/."""
    assert offenders("kinematics", "results") == []


@pytest.mark.parametrize("interface", sorted(INTERFACES))
def test_interfaces_import_only_one_another(interface: str) -> None:
    """An interface at the framework's top imports, at run time, only other interfaces."""
    imported = project_imports(FRAMEWORK / f"{interface}.py", run_time_only=True)
    outside = sorted(name for name in imported if name.split(".")[0] not in INTERFACES)
    assert outside == []


def test_the_run_record_imports_nothing_at_run_time() -> None:
    """framework/run_record.py has no dependencies of its own: its imports are for annotations only."""
    assert project_imports(FRAMEWORK / "run_record.py", run_time_only=True) == set()
    assert "problem" in project_imports(FRAMEWORK / "run_record.py")


def test_no_module_imports_itself_back_at_its_top() -> None:
    """The graph of the framework's top-of-module imports has no cycle (graphlib names one where it has)."""
    modules = {module_name(path): path for path in FRAMEWORK.rglob("*.py")}
    graph = {
        module: {name for name in project_imports(path, run_time_only=True, top_only=True) if name in modules}
        - {module}
        for module, path in modules.items()
    }
    assert "run.pipeline" in graph["run.batch.solve"] and "run_record" in graph["results.metrics"]
    order = list(graphlib.TopologicalSorter(graph).static_order())
    assert len(order) == len(modules)


def subpackage_graph() -> dict[str, set[str]]:
    """For each subpackage of the framework (a module at its top as one of its own), the others it imports at run
    time, at the top of a module or inside a function."""
    parts = {module_name(path).split(".")[0] for path in FRAMEWORK.rglob("*.py")} - {""}
    graph: dict[str, set[str]] = {part: set() for part in parts}
    for path in FRAMEWORK.rglob("*.py"):
        part = module_name(path).split(".")[0]
        if part:
            graph[part] |= {name.split(".")[0] for name in project_imports(path, run_time_only=True)} & parts - {part}
    return graph


def import_cycle(graph: dict[str, set[str]]) -> list[str]:
    """A cycle of ``graph`` (node -> the nodes it imports), as the nodes along it in import order, the first
    repeated at the end; empty where there is none."""
    try:
        list(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as error:
        return list(reversed(error.args[1]))  # graphlib lists each node before the one that imports it
    return []


def test_the_cycle_finder_names_a_cycle_through_three_subpackages() -> None:
    graph = {"config": {"registry"}, "registry": {"run"}, "run": {"config"}, "errors": set()}
    cycle = import_cycle(graph)
    assert len(cycle) == 4 and cycle[0] == cycle[-1] and set(cycle) == {"config", "registry", "run"}
    assert all(after in graph[before] for before, after in zip(cycle, cycle[1:]))
    assert import_cycle({"config": {"registry"}, "registry": {"errors"}, "errors": set()}) == []


def test_no_subpackage_imports_itself_back() -> None:
    """The graph of subpackage imports (every run-time import, function-level ones included) has no cycle."""
    graph = subpackage_graph()
    assert {"registry", "plugin_fields"} <= graph["config"] and "kinematics" in graph["numerics"]
    assert import_cycle(graph) == []
