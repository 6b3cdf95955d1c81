"""YAML bounds: deep nesting is one line everywhere; a long file without aliases is not an alias bomb."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from app_runner import run_app
from motionpred.framework.cli.model import main as model_main
from motionpred.framework.config.yaml_bounds import check_yaml_text, distinct_nodes, nesting_depth
from motionpred.framework.errors import UserError

JOB = ["target=[30,-40,10]", "n_time=11", "plots=false"]


def nested(levels: int) -> str:
    return "name: dh\nlabel: " + "[" * levels + "]" * levels + "\n"


def test_depth_and_distinct_nodes_count_as_written() -> None:
    assert nesting_depth(yaml.compose("a: [1, [2]]")) == 4  # mapping, list, list, scalar
    assert nesting_depth(yaml.compose("x: &l [[1]]\ny: [*l]")) == 5  # the alias nests its node one level deeper
    assert distinct_nodes(yaml.compose("x: &l [1, 2]\ny: [*l, *l]")) == 1 + (1 + 3) + (
        1 + 1
    )  # the map, x and its list of 2, y and its list


@pytest.mark.parametrize(
    "levels, message",
    [
        (200, "nests 201 levels deep, more than 100 (motionpred.framework.config.limits.MAX_YAML_DEPTH)"),
        (5000, "nests more than 100 levels deep (motionpred.framework.config.limits.MAX_YAML_DEPTH)"),
    ],
)
def test_deep_nesting_is_one_line(levels: int, message: str, tmp_path: Path, capsys) -> None:
    (tmp_path / "model").mkdir()
    path = tmp_path / "model" / "deep.yaml"
    path.write_text(nested(levels), encoding="utf-8")
    status, _, stderr = run_app([f"--config-dir={tmp_path}", "model=deep", *JOB], tmp_path / "run", capsys)
    assert status == 2
    assert stderr == f"motionpred: error: config file {path} is not valid YAML here: it {message}\n"
    assert model_main([str(path)]) == 2
    assert capsys.readouterr().err == f"motionpred-model: error: file {path} is not valid YAML here: it {message}\n"
    check_yaml_text("fine", nested(90))


@pytest.mark.slow  # about a minute: a run that reads a 10,000-row model
def test_a_long_model_without_aliases_is_refused_for_its_joints(tmp_path: Path, capsys) -> None:
    rows = [{"name": f"q{index}", "a": 1.0, "lower": -90.0, "upper": 90.0} for index in range(10_000)]
    (tmp_path / "model").mkdir()
    table = {"name": "dh", "label": "long", "tool": [0.0, 0.0, 0.0], "joints": rows}
    (tmp_path / "model" / "long.yaml").write_text(yaml.safe_dump(table), encoding="utf-8")
    status, _, stderr = run_app([f"--config-dir={tmp_path}", "model=long", *JOB], tmp_path / "run", capsys)
    assert status == 2
    assert stderr == (
        "motionpred: error: model long: 10000 joints; at most 100 are accepted "
        "(motionpred.framework.config.limits.MAX_JOINTS)\n"
    )
    with pytest.raises(UserError, match="expands to more than 100000 YAML nodes"):
        check_yaml_text(
            "bomb",
            "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
            + "".join(f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 10)}]\n" for i in range(5)),
        )
