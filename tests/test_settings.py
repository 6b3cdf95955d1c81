"""The typed top-level settings: one schema, the defaults of conf/config.yaml, bounds checked once."""

from __future__ import annotations

import dataclasses

import pytest
import yaml
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.config.settings import FIELDS, Settings
from motionpred.framework.dynamics.load import load_from_config
from motionpred.framework.errors import UserError
from motionpred.framework.solve_strategy import StrategySettings


def test_the_schema_is_the_top_level_of_config_yaml() -> None:
    written = yaml.safe_load((CONF_DIR / "config.yaml").read_text(encoding="utf-8"))
    top = {key: value for key, value in written.items() if key not in ("defaults", "hydra", "strategy")}
    assert list(top) == list(FIELDS)
    defaults = {field.name: field.default for field in dataclasses.fields(Settings)}
    written_values = {**top, "target": tuple(top["target"]), "export": tuple(top["export"])}
    assert {**written_values, "load": load_from_config(top["load"])} == defaults
    assert Settings.parse(top) == Settings()


def test_parsed_values_are_typed() -> None:
    settings = Settings.parse({"target": [1, 2, 3], "start": [0, 0, 1], "threads": 3, "eps": 1})
    assert settings.target == (1.0, 2.0, 3.0) and settings.start == (0.0, 0.0, 1.0)
    assert settings.threads == 3 and settings.eps == 1.0 and isinstance(settings.eps, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.threads = 4  # type: ignore[misc]


@pytest.mark.parametrize(
    "config, message",
    [
        ({"export": ["fbx"]}, "export: unknown format 'fbx'; accepted: osim, trc, bvh, c3d or all"),
        ({"load": {"mass_kg": -1.0}}, "load.mass_kg must lie in [0, 50] kg; got -1.0"),
        ({"threads": 0}, "threads must be an integer >= 1; got 0"),
        (
            {"threads": 10**6},
            "threads must be at most 1024 (motionpred.framework.config.limits.MAX_THREADS); got 1000000",
        ),
        ({"n_time": 1}, "n_time must be an integer >= 2; got 1"),
        ({"plots": "yes"}, "plots must be true or false; got 'yes'"),
        ({"score": 3}, "score must be the name of a metric or null; got 3"),
        ({"limit_margin": 0.5}, "limit_margin must be a share of the joint range in (0, 0.5); got 0.5"),
        ({"final_posture_reference": "x"}, "final_posture_reference 'x' is not known; accepted: neutral, initial"),
        (
            {"start": [1e308, 0, 0]},
            "start must lie within 10000 cm of the base in each coordinate "
            "(motionpred.framework.config.limits.MAX_POSITION_CM); got [1e+308, 0.0, 0.0]",
        ),
    ],
)
def test_bad_values_name_the_field(config: dict, message: str) -> None:
    with pytest.raises(UserError) as error:
        Settings.parse(config)
    assert str(error.value) == message


@pytest.mark.parametrize(
    "node, message",
    [
        (
            {"restarts": 10**9},
            "strategy.restarts must be at most 1000 (motionpred.framework.config.limits.MAX_RESTARTS); got 1000000000",
        ),
        ({"restarts": -1}, "strategy.restarts must be an integer >= 0; got -1"),
        (
            {"retries": 10**9},
            "strategy.retries must be at most 100 (motionpred.framework.config.limits.MAX_RETRIES); got 1000000000",
        ),
    ],
)
def test_the_strategy_is_bounded(node: dict, message: str) -> None:
    with pytest.raises(UserError) as error:
        StrategySettings.from_config({"strategy": node})
    assert str(error.value) == message
