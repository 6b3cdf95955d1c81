"""Safe by default: no arbitrary ``_target_``, safe loaders, atomic writes, checked plugin fields and packages."""

from __future__ import annotations

import json
import os
from importlib.metadata import EntryPoint
from pathlib import Path
from typing import Mapping

import matplotlib.pyplot as plt
import motionpred.framework.registry as registry
import numpy as np
import pytest
import yaml
from app_runner import run_app
from motionpred.framework.config.loading import read_yaml
from motionpred.framework.config.targets import check_targets, find_targets
from motionpred.framework.errors import UserError
from motionpred.framework.plugin_fields import check_fields
from motionpred.framework.registry import REGISTRY, Registry
from motionpred.framework.report.drawing import save_figure
from motionpred.framework.results.atomic import write_atomic
from motionpred.plugins.models.urdf import declares_dtd
from motionpred.plugins.solvers.levenberg_marquardt import LevenbergMarquardtSolver

LEVENBERG_MARQUARDT = "motionpred.plugins.solvers.levenberg_marquardt.LevenbergMarquardtSolver"
INTERIOR_POINT = "motionpred.plugins.solvers.interior_point.InteriorPointSolver"
JOB = ["model=urdf_example", "target=[30,-40,10]", "n_time=11", "plots=false"]


# --- _target_ -----------------------------------------------------------------------------------------------


def test_find_targets_skips_hydra_and_names_each_place() -> None:
    config = {
        "hydra": {"callbacks": {"x": {"_target_": "a.B"}}},
        "solver": {"_target_": "m.S"},
        "objective": {"term": {"name": "jerk", "opts": [{"_target_": "os.system"}]}},
        "_target_": "top.T",
    }
    assert list(find_targets(config)) == [
        ("solver", "m.S"),
        ("objective.term.opts[0]", "os.system"),
        ("config", "top.T"),
    ]


@pytest.mark.parametrize(
    "config, message",
    [
        (
            {"solver": {"_target_": "os.system"}},
            "solver: _target_ 'os.system' is refused: motionpred builds only registered plugins, chosen by 'name:' (list "
            "them with motionpred-plugins); set allow_targets=true to let a plugin node name its class by _target_",
        ),
        (
            {"allow_targets": True, "target": {"_target_": "numpy.array"}},
            "target: _target_ 'numpy.array' is refused: only a plugin node (model, path, trajectory, solver, "
            "objective.<term>) may name a class by _target_, even with allow_targets=true",
        ),
        (
            {"allow_targets": True, "solver": {"name": "interior_point", "callback": {"_target_": "os.system"}}},
            "solver.callback: _target_ 'os.system' is refused: only a plugin node (model, path, trajectory, solver, "
            "objective.<term>) may name a class by _target_, even with allow_targets=true",
        ),
        ({"allow_targets": "yes"}, "allow_targets must be true or false; got 'yes'"),
    ],
)
def test_targets_are_refused(config: dict, message: str) -> None:
    with pytest.raises(UserError) as error:
        check_targets(config)
    assert str(error.value) == message


def test_allowed_target_must_be_a_plugin_class() -> None:
    assert check_targets({"allow_targets": True, "solver": {"_target_": "x.Y"}, "objective": {"t": {"_target_": "z"}}})
    built = REGISTRY.create("solver", {"_target_": LEVENBERG_MARQUARDT, "max_iter": 50}, allow_target=True)
    assert isinstance(built, LevenbergMarquardtSolver) and built.max_iter == 50
    for target, message in (
        ("os.system", "solver: _target_ 'os.system' is not a subclass of motionpred.framework.solver.Solver"),
        ("nowhere.Solver", "solver: _target_ 'nowhere.Solver' cannot be found: No module named 'nowhere'"),
    ):
        with pytest.raises(UserError) as error:
            REGISTRY.create("solver", {"_target_": target}, allow_target=True)
        assert str(error.value) == message
    with pytest.raises(
        UserError, match=r"^solver\.levenberg_marquardt: unknown field\(s\) 'maxiter'; accepted: weight, "
    ):
        REGISTRY.create("solver", {"_target_": LEVENBERG_MARQUARDT, "maxiter": 5}, allow_target=True)
    with pytest.raises(UserError, match=r"^solver: _target_ 'motionpred\.plugins\.solvers\.levenberg_marquardt\."):
        REGISTRY.create("solver", {"_target_": LEVENBERG_MARQUARDT})


def test_allow_targets_runs_a_plugin_named_by_its_class(tmp_path: Path, capsys) -> None:
    (tmp_path / "conf" / "solver").mkdir(parents=True)
    (tmp_path / "conf" / "solver" / "by_class.yaml").write_text(
        f"_target_: {INTERIOR_POINT}\nmax_iter: 1\n", encoding="utf-8"
    )
    alone = ["strategy.fallback=none", "strategy.path_fit=false"]
    args = [f"--config-dir={tmp_path / 'conf'}", *JOB, "solver=by_class", *alone]
    status, _, stderr = run_app(args, tmp_path / "refused", capsys)
    assert status == 2 and stderr.startswith(f"motionpred: error: solver: _target_ '{INTERIOR_POINT}' is refused")
    status, stdout, stderr = run_app([*args, "allow_targets=true"], tmp_path / "allowed", capsys)
    assert status == 0, stderr
    assert "interior point stopped: 1 iterations without convergence" in stdout
    assert json.loads((tmp_path / "allowed" / "result.json").read_text())["status"] == "not_converged"


# --- safe loaders -------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "name: !!python/object/apply:os.system [echo]\n",
            r"is not valid YAML: could not determine a constructor for the tag "
            r"'tag:yaml\.org,2002:python/object/apply:os\.system' \(line 1, column 7\)",
        ),
        ("name: dh\nname: urdf\n", r"is not valid YAML: found duplicate key name \(line 2, column 1\)"),
        (
            "joints: [1,\n",
            r"is not valid YAML: expected the node content, but found '<stream end>' \(line 2, column 1\)",
        ),
        ("- dh\n", r"must hold a mapping; got list"),
    ],
)
def test_model_files_are_read_safely(text: str, message: str, tmp_path: Path) -> None:
    path = tmp_path / "model.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(UserError, match=rf"^file {path} {message}$"):
        read_yaml(path)


def test_model_files_read_numbers_as_hydra_does(tmp_path: Path) -> None:
    path = tmp_path / "model.yaml"
    path.write_text("weight: 1e-3\nlimit: 1.0e4\nlabel: ${name}\nname: arm\n", encoding="utf-8")
    assert read_yaml(path) == {"weight": 0.001, "limit": 10000.0, "label": "arm", "name": "arm"}
    assert yaml.safe_load(path.read_text())["weight"] == "1e-3"  # what PyYAML alone would have made of it


def test_a_urdf_with_a_dtd_is_refused(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("do not read", encoding="utf-8")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY leak SYSTEM "{secret.as_uri()}">]>\n'
        f'<robot name="arm"><link name="&leak;"/></robot>\n',
        encoding="utf-8",
    )
    with pytest.raises(UserError) as error:
        REGISTRY.create("model", {"name": "urdf", "label": "arm", "file": str(urdf), "base_link": "a", "tip_link": "b"})
    assert str(error.value) == (
        f"model arm: file {urdf} declares a DTD (<!DOCTYPE ...>), which is refused: its "
        f"entities could read other files or grow without bound, and a URDF needs none"
    )
    assert not declares_dtd('<robot name="arm"><link name="a"/></robot>')
    assert not declares_dtd("<robot")  # malformed: left to the URDF parser's message


# --- atomic writes ------------------------------------------------------------------------------------------


def test_an_interrupted_write_leaves_the_old_file(tmp_path: Path) -> None:
    path = tmp_path / "result.json"
    write_atomic(path, lambda stream: stream.write('{"status": "success"}'))

    def half(stream) -> None:
        stream.write('{"status": "su')
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, half)
    assert path.read_text() == '{"status": "success"}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_atomic_files_get_the_usual_permissions(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "summary.csv", lambda stream: stream.write("a\n1\n"))
    finally:
        os.umask(old)
    assert (tmp_path / "summary.csv").stat().st_mode & 0o777 == 0o644


def test_plots_are_written_atomically(tmp_path: Path) -> None:
    figure = plt.figure()
    path = save_figure(figure, tmp_path / "plots" / "joints.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["joints.png"]


# --- plugin fields ------------------------------------------------------------------------------------------


class _Options:
    """A plugin-like class with one field of each simple type."""

    def __init__(
        self,
        count: int,
        scale: float = 1.0,
        flag: bool = False,
        label: str | None = None,
        table: list[float] | None = None,
        gains: Mapping[str, float] = (),
    ) -> None:
        self.count = count


@pytest.mark.parametrize(
    "values, message",
    [
        ({}, "solver.opts: required field(s) 'count' not set; e.g. solver.count=VALUE"),
        (
            {"count": 1, "cont": 2},
            "solver.opts: unknown field(s) 'cont'; accepted: count, scale, flag, label, table, gains",
        ),
        ({"count": 2.0}, "solver.count must be an integer; got 2.0"),
        ({"count": True}, "solver.count must be an integer; got True"),
        ({"count": 1, "scale": "big"}, "solver.scale must be a number; got 'big'"),
        ({"count": 1, "flag": "yes"}, "solver.flag must be true or false; got 'yes'"),
        ({"count": 1, "label": 3}, "solver.label must be a string or null; got 3"),
        ({"count": 1, "table": "1, 2"}, "solver.table must be a list or null; got '1, 2'"),
        ({"count": 1, "table": {"a": 1}}, "solver.table must be a list or null; got {'a': 1}"),
        ({"count": 1, "gains": [1.0]}, "solver.gains must be a mapping; got [1.0]"),
    ],
)
def test_plugin_fields_are_checked(values: dict, message: str) -> None:
    with pytest.raises(UserError) as error:
        check_fields("solver.opts", "solver", _Options, values)
    assert str(error.value) == message


def test_good_plugin_fields_pass() -> None:
    check_fields(
        "solver.opts",
        "solver",
        _Options,
        {"count": 3, "scale": 2, "flag": True, "label": None, "table": np.zeros(2), "gains": {"a": "anything"}},
    )


# --- plugin packages ----------------------------------------------------------------------------------------


def test_a_duplicate_name_names_both_packages() -> None:
    table = Registry()
    first, second = (
        type("First", (), {"__module__": "motionpred.plugins.solvers.mine"}),
        type("Second", (_Options,), {}),
    )
    table.add("solver", "mine", first)
    table.add("solver", "mine", first)  # the same class again is no clash
    with pytest.raises(UserError) as error:
        table.add("solver", "mine", second)
    assert str(error.value) == (
        "duplicate solver plugin name 'mine': registered by motionpred "
        "(motionpred.plugins.solvers.mine.First) and again by test_safety (test_safety.Second); "
        "uninstall one of the packages or rename one plugin"
    )


@pytest.fixture
def fresh_loading(monkeypatch):
    """load_plugins() made to run again over the entry points the test gives."""
    monkeypatch.setattr(registry, "_loaded", False)
    monkeypatch.setattr(registry, "_config_dirs", [])

    def use(*entries: EntryPoint) -> None:
        monkeypatch.setattr(registry, "entry_points", lambda group: list(entries))

    return use


def test_an_entry_point_that_fails_names_its_package(fresh_loading) -> None:
    fresh_loading(EntryPoint(name="broken", value="mp_nowhere:register", group=registry.ENTRY_POINT_GROUP))
    with pytest.raises(UserError) as error:
        registry.load_plugins()
    assert str(error.value) == (
        "plugin entry point 'broken' (mp_nowhere:register) of package mp_nowhere failed to "
        "load: ModuleNotFoundError: No module named 'mp_nowhere'"
    )


def test_config_folders_by_path_or_package(fresh_loading, tmp_path: Path) -> None:
    fresh_loading(EntryPoint(name="a", value="motionpred.framework.errors", group=registry.ENTRY_POINT_GROUP))
    assert registry.plugin_config_dirs() == []  # a module without CONFIG_DIR contributes none
    for folder, expected in (
        (tmp_path, tmp_path),
        ("pkg://plugins.solvers", Path(registry.__file__).parents[1] / "plugins" / "solvers"),
    ):
        assert registry._config_folder("entry point 'a'", folder) == expected.resolve()
    for folder, message in (
        (tmp_path / "absent", f"config folder '{tmp_path / 'absent'}' does not exist"),
        ("pkg://mp_nowhere.conf", "config folder 'pkg://mp_nowhere.conf': no package 'mp_nowhere.conf'"),
    ):
        with pytest.raises(UserError) as error:
            registry._config_folder("entry point 'a'", folder)
        assert str(error.value) == f"plugin entry point 'a': {message}"
