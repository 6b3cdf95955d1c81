"""A third-party plugin package, installed with pip, used from the command line; clashes; docs/plugins.md.

The example package ``tests/example_plugin`` (distribution ``motionpred-example-plugin``, module
``mp_example``) declares one ``motionpred.plugins`` entry point that registers a model, a path, a
trajectory, an objective and a solver and returns its config folder. The :func:`example_plugin`
fixture installs it (no dependencies, no build isolation) into a temporary folder that is put on
PYTHONPATH only for the processes that must see it, so the test environment is left as it was; a
second package made here, whose plugin takes the name of the built-in SQP solver, is installed
the same way.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.errors import UserError

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "tests" / "example_plugin"
DISTRIBUTION = "motionpred-example-plugin"
DOCS = REPO / "docs" / "plugins.md"
#: A run with every example plugin: the planar arm reaches from (65, 0, 0) to (30, 30, 0) cm along an arc.
ALL_FIVE = [
    "model=planar3",
    "path=arc",
    "path.direction=[0,1,0]",
    "trajectory=sine_series",
    "objective=[displacement,joint_velocity]",
    "solver=continuation",
    "target=[30,30,0]",
    "n_time=15",
    "eps=1e-2",
    "plots=false",
]
CLASH = {
    "pyproject.toml": """\
[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "motionpred-clash-plugin"
version = "0.1.0"

[project.entry-points."motionpred.plugins"]
clash = "mp_clash"

[tool.setuptools]
packages = ["mp_clash"]
""",
    "mp_clash/__init__.py": '''\
"""A plugin module that takes the name of motionpred's own interior point solver."""

from motionpred.framework.registry import register
from motionpred.framework.solver import Solver


@register("solver", "interior_point")
class Impostor(Solver):
    """Not an interior point solver."""

    def solve(self, problem, z0=None, callback=None):
        raise NotImplementedError
''',
}


def pip_install(*args: str) -> None:
    """``pip install --no-deps ARGS`` with this environment's setuptools, else with an isolated build (needs network).

    The environment's own setuptools builds in a second, offline; an older one (before 70.1, without the
    ``wheel`` package) cannot, and pip then fetches a build environment.
    """
    command = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", *args]
    if subprocess.run([*command, "--no-build-isolation"], capture_output=True, timeout=600).returncode != 0:
        isolated = subprocess.run(command, capture_output=True, text=True, timeout=600)
        assert isolated.returncode == 0, isolated.stderr


def on_python_path(folder: Path) -> dict[str, str]:
    """The environment variable that puts ``folder`` (an installed package) first on a process's Python path."""
    return {"PYTHONPATH": os.pathsep.join(filter(None, [str(folder), os.environ.get("PYTHONPATH")]))}


@pytest.fixture(scope="module")
def example_plugin(tmp_path_factory) -> dict[str, str]:
    """The environment for a process that sees the example plugin package, installed into a temporary folder."""
    source = tmp_path_factory.mktemp("example_source") / "example_plugin"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    target = tmp_path_factory.mktemp("example_installed")
    pip_install("--target", str(target), str(source))
    return on_python_path(target)


def run(module: str, args: list[str], tmp_path: Path | None = None, **env: str) -> subprocess.CompletedProcess:
    extra = [f"hydra.run.dir={tmp_path}"] if tmp_path is not None else []
    return subprocess.run(
        [sys.executable, "-m", module, *args, *extra],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        env={**os.environ, **env},
    )


@pytest.mark.slow
def test_every_example_plugin_runs_from_the_command_line(example_plugin: dict[str, str], tmp_path: Path) -> None:
    completed = run("motionpred.framework", ALL_FIVE, tmp_path, **example_plugin)
    assert completed.returncode == 0, completed.stderr
    assert re.search(r"motionpred: success: continuation: constraints met after \d+ round\(s\)", completed.stdout)
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["status"] == "success"
    assert result["plugins"] == {
        "model": "planar3",
        "path": "arc",
        "trajectory": "sine_series",
        "objective": ["displacement", "joint_velocity"],
        "solver": "continuation",
    }
    assert result["metrics"]["n_design_vars"] == 9  # 3 joints x 3 sine terms
    assert result["metrics"]["max_distance_cm"] ** 2 <= 1e-2 * 1.01
    problem = json.loads((tmp_path / "problem.json").read_text())
    assert problem["objectives"]["joint_velocity"] == {"name": "joint_velocity", "weight": 1.0}
    table = pd.read_csv(tmp_path / "trajectory.csv")
    assert list(table.columns[1:4]) == ["joint1_deg", "joint2_deg", "joint3_deg"] and len(table) == 15
    # half-way (t = 7/14) the path bows 5 cm off the straight line from (65, 0, 0) to (30, 30, 0), within the plane
    start, target = np.array([65.0, 0.0, 0.0]), np.array([30.0, 30.0, 0.0])
    middle = table.loc[7, ["path_x_cm", "path_y_cm", "path_z_cm"]].to_numpy(dtype=float)
    chord = (target - start) / np.linalg.norm(target - start)
    offset = middle - (start + target) / 2
    assert np.linalg.norm(offset) == pytest.approx(5.0, abs=1e-9) and abs(offset @ chord) < 1e-9


@pytest.mark.slow
def test_motionpred_plugins_lists_the_example_package(example_plugin: dict[str, str]) -> None:
    completed = run("motionpred.framework.cli.plugins", ["solver", "objective"], **example_plugin)
    assert completed.returncode == 0, completed.stderr
    expected = """\
solver continuation  (motionpred-example-plugin)
    L-BFGS-B on f + mu * (sum_j max(0, c_j)^2 + sum max(0, A z - b)^2), mu grown until every constraint holds.
    fields:  weight: float = 10.0
             growth: float = 10.0
             max_rounds: int = 15
    config:  solver=continuation  (motionpred-example-plugin): sets weight=10.0, growth=10.0, max_rounds=15
"""
    assert expected in completed.stdout
    assert (
        "objective joint_velocity  (motionpred-example-plugin)\n"
        "    f = sum_j sum_i w_i qdot_i(t_j)^2, w the model's discomfort weights: a slow, economical motion.\n"
        "    fields:  weight: float = 1.0\n"
        "    config:  objective=[..., joint_velocity]  (motionpred-example-plugin): sets weight=1.0\n"
    ) in completed.stdout
    assert (
        "solver interior_point  (motionpred)\n    Minimize the objectives subject to the path constraints"
        in completed.stdout
    )
    assert "\nmodel " not in completed.stdout  # only the kinds asked for


@pytest.fixture(scope="module")
def clash_package(tmp_path_factory) -> Path:
    """A folder holding the installed clashing package, for PYTHONPATH."""
    source = tmp_path_factory.mktemp("clash_source")
    for name, text in CLASH.items():
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        (source / name).write_text(text, encoding="utf-8")
    target = tmp_path_factory.mktemp("clash_installed")
    pip_install("--target", str(target), str(source))
    return target


@pytest.mark.slow
def test_a_duplicate_plugin_name_names_both_packages(clash_package: Path, tmp_path: Path) -> None:
    message = (
        "duplicate solver plugin name 'interior_point': registered by motionpred "
        "(motionpred.plugins.solvers.interior_point.InteriorPointSolver) and "
        "again by motionpred-clash-plugin (mp_clash.Impostor); uninstall one of the packages or rename "
        "one plugin"
    )
    env = on_python_path(clash_package)
    app = run("motionpred.framework", ["n_time=5"], tmp_path, **env)
    assert app.returncode == 2
    assert app.stderr == f"motionpred: error: {message}\n"
    listing = run("motionpred.framework.cli.plugins", [], **env)
    assert listing.returncode == 2
    assert listing.stderr == f"motionpred-plugins: error: {message}\n"


def test_a_config_file_from_two_sources_is_refused(tmp_path: Path, monkeypatch) -> None:
    import motionpred.framework.config.plugin_configs as plugin_configs

    (tmp_path / "solver").mkdir()
    (tmp_path / "solver" / "sqp.yaml").write_text("name: sqp\n", encoding="utf-8")
    monkeypatch.setattr(plugin_configs, "plugin_config_dirs", lambda: [("their-package", tmp_path)])
    with pytest.raises(UserError) as error:
        plugin_configs.checked_config_dirs()
    assert str(error.value) == (
        f"config solver/sqp.yaml is provided by motionpred ({REPO / 'conf' / 'solver' / 'sqp.yaml'}) and again by "
        f"their-package ({tmp_path / 'solver' / 'sqp.yaml'}); rename one, or uninstall one of the packages"
    )


def documented_files() -> dict[str, str]:
    """Each code block of docs/plugins.md marked ``<!-- file: PATH -->``, by PATH (relative to the example)."""
    text = DOCS.read_text(encoding="utf-8")
    blocks = re.findall(r"<!-- file: (\S+) -->\n```[a-z]*\n(.*?)```\n", text, flags=re.S)
    return dict(blocks)


def test_the_docs_show_the_example_package_as_it_is() -> None:
    shown = documented_files()
    files = sorted(
        str(path.relative_to(EXAMPLE))
        for path in EXAMPLE.rglob("*")
        if path.is_file()
        and path.suffix in (".py", ".yaml", ".toml")
        and "egg-info" not in str(path)
        and "__pycache__" not in str(path)
    )
    assert sorted(shown) == files
    for name, block in shown.items():
        assert block == (EXAMPLE / name).read_text(encoding="utf-8"), f"docs/plugins.md shows {name} out of date"
