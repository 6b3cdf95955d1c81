"""DH model tables: a joint name given twice and a link of absurd length are refused in one line naming them."""

from __future__ import annotations

import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY

ROW = {"a": 30.0, "lower": -90.0, "upper": 90.0}


def model(*joints: dict) -> dict:
    return {"name": "dh", "label": "arm", "tool": [0.0, 0.0, 0.0], "joints": list(joints)}


def test_a_joint_name_given_twice_is_refused() -> None:
    with pytest.raises(UserError) as error:
        REGISTRY.create("model", model({**ROW, "name": "elbow"}, {**ROW, "name": "wrist"}, {**ROW, "name": "elbow"}))
    assert str(error.value) == (
        "model arm: joint name(s) 'elbow' given more than once; each joint needs a name of its own "
        "(trajectory.csv has a column per joint name)"
    )
    built = REGISTRY.create("model", model({**ROW, "name": "elbow"}, {**ROW, "name": "wrist"}))
    assert built.joint_names == ["elbow", "wrist"]


@pytest.mark.parametrize("field", ["d", "a"])
def test_a_link_beyond_the_position_bound_is_refused(field: str) -> None:
    with pytest.raises(UserError) as error:
        REGISTRY.create("model", model({**ROW, "name": "shoulder", field: 1e300}))
    assert str(error.value) == (
        f"model arm: joint 'shoulder': {field} must be at most 10000 cm in size "
        f"(motionpred.framework.config.limits.MAX_POSITION_CM); got 1e+300"
    )
    assert REGISTRY.create("model", model({**ROW, "name": "shoulder", field: 1e4})).dof == 1
