"""Plugins registered lazily: listed at once, imported only when first asked for; runs skip torch."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.registry import Registry


@pytest.fixture()
def lazy_module(tmp_path: Path, monkeypatch) -> tuple[Registry, str]:
    """A registry and a module on sys.path that registers solver 'slow' in it when imported."""
    registry = Registry()
    name = f"mp_lazy_{tmp_path.name.replace('-', '_')}"
    (tmp_path / f"{name}.py").write_text(
        "import sys\n"
        "from motionpred.framework.solver import Solver\n"
        "class Slow(Solver):\n"
        "    '''Imported on first use.'''\n"
        "    def solve(self, problem, z0=None):\n"
        "        raise NotImplementedError\n"
        "sys.modules['__lazy_registry__'].add('solver', 'slow', Slow)\n",
        encoding="utf-8",
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(sys.modules, "__lazy_registry__", registry)  # type: ignore[arg-type]
    return registry, name


def test_a_lazy_plugin_is_listed_before_and_imported_on_first_use(lazy_module: tuple[Registry, str]) -> None:
    registry, name = lazy_module
    registry.add_lazy("solver", "slow", name)
    assert "slow" in registry.names("solver") and name not in sys.modules
    cls = registry.get("solver", "slow")
    assert cls.__name__ == "Slow" and cls.plugin_name == "slow" and name in sys.modules


def test_a_lazy_module_that_does_not_register_its_name_is_an_error(lazy_module: tuple[Registry, str]) -> None:
    registry, name = lazy_module
    registry.add_lazy("solver", "other", name)
    with pytest.raises(UserError) as error:
        registry.get("solver", "other")
    assert str(error.value) == f"solver plugin 'other': module {name} was to register it and did not"


def test_a_lazy_name_taken_by_another_module_is_a_duplicate() -> None:
    registry = Registry()
    registry.add_lazy("model", "urdf", "one.module")
    with pytest.raises(
        UserError,
        match=r"^duplicate model plugin name 'urdf': registered by one\.module and again "
        r"by another\.module; uninstall one of the packages or rename one plugin$",
    ):
        registry.add_lazy("model", "urdf", "another.module")


@pytest.mark.slow
def test_a_run_of_the_numpy_model_imports_neither_torch_nor_pytorch_kinematics(tmp_path: Path) -> None:
    code = (
        "import sys; from motionpred.framework.run.pipeline import run; "
        "from motionpred.framework.testing import composed_config; "
        "run(composed_config(['n_time=5', 'solver=levenberg_marquardt'])); "
        "print(sorted(m for m in ('torch', 'pytorch_kinematics') if m in sys.modules))"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip() == "[]"


@pytest.mark.slow
def test_registering_the_plugins_imports_no_solver_numerics(tmp_path: Path) -> None:
    code = (
        "import sys; from motionpred.framework.registry import REGISTRY; "
        "names = REGISTRY.names('solver'); "
        "print(sorted(m for m in ('scipy.linalg', 'scipy.optimize', 'numba', 'nlopt', 'cyipopt') if m in sys.modules)); "
        "print(len(names))"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stderr
    imported, count = completed.stdout.split("\n")[:2]
    assert imported == "[]" and int(count) >= 8


@pytest.mark.slow
def test_a_default_run_imports_neither_scipy_optimize_nor_nlopt_nor_cyipopt(tmp_path: Path) -> None:
    code = (
        "import sys; from motionpred.framework.run.pipeline import run; "
        "from motionpred.framework.testing import composed_config; "
        "outcome = run(composed_config(['plots=false'])); "
        "print(outcome.plugins.solver.plugin_name, outcome.result.success); "
        "print(sorted(m for m in ('scipy.optimize', 'nlopt', 'cyipopt') if m in sys.modules))"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stderr
    solved, imported = completed.stdout.strip().split("\n")[-2:]
    assert solved == "interior_point True" and imported == "[]"


@pytest.mark.slow
def test_a_default_command_run_imports_neither_pandas_nor_matplotlib(tmp_path: Path) -> None:
    code = (
        "import sys; from motionpred.framework.cli.main import main; "
        f"sys.argv = ['motionpred', 'plots=false', 'hydra.run.dir={tmp_path / 'run'}']\n"
        "try:\n    main()\n"
        "finally:\n    print(sorted(m for m in ('pandas', 'matplotlib') if m in sys.modules))"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip().split("\n")[-1] == "[]"
    header = (tmp_path / "run" / "trajectory.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.startswith("t,") and "distance_cm" in header
