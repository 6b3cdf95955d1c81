"""``small_problem(parts=...)``: the small arm's joints given the body parts a term uses.

The objective with fields of its own shown in docs/plugins.md is run here, as the page says.
"""

import re
from pathlib import Path

import numpy as np
import pytest
from motionpred.framework import registry
from motionpred.framework.errors import UserError
from motionpred.framework.testing import (
    ARM_PARTS,
    check_objective_gradient,
    finite_difference,
    random_design,
    small_problem,
)

PAGE = Path(__file__).resolve().parents[1] / "docs" / "plugins.md"


@pytest.fixture
def part_velocity(monkeypatch: pytest.MonkeyPatch) -> type:
    """The class of the page's ``<!-- example: part_velocity -->`` block, not registered (the contract
    tests run every registered objective)."""
    block = re.search(r"<!-- example: part_velocity -->\n```python\n(.*?)```\n", PAGE.read_text(), flags=re.S)
    assert block, "docs/plugins.md lost its part_velocity example"
    monkeypatch.setattr(registry, "register", lambda kind, name: lambda cls: cls)
    namespace: dict = {}
    exec(compile(block.group(1), str(PAGE), "exec"), namespace)
    cls = namespace["PartVelocity"]
    cls.plugin_name = "part_velocity"
    return cls


def test_parts_default_and_chosen() -> None:
    assert small_problem().model.parts == list(ARM_PARTS) == ["shoulder", "elbow", "wrist"]
    problem = small_problem(parts=("torso", "torso", "shoulder"))
    assert problem.model.parts == ["torso", "torso", "shoulder"]
    assert problem.context.parts == ("torso", "torso", "shoulder")


@pytest.mark.parametrize("parts", [("torso", "torso"), ("torso", "spine", "wrist")])
def test_parts_refused(parts: tuple[str, ...]) -> None:
    with pytest.raises(ValueError, match="parts must be 3 of torso, clavicle"):
        small_problem(parts=parts)


def test_torso_term_is_blind_on_the_default_parts(part_velocity: type) -> None:
    problem = small_problem(objectives=[part_velocity(weight=2.0, part="torso")])
    value, gradient = problem.objective(random_design(problem))
    assert value == 0.0 and not np.any(gradient)


def test_part_velocity_on_the_parts_it_uses(part_velocity: type) -> None:
    parts = ("torso", "torso", "shoulder")
    torso, shoulder = part_velocity(weight=2.0, part="torso", scale=3.0), part_velocity(part="shoulder")
    problem = small_problem(objectives=[torso, shoulder], parts=parts)
    z = random_design(problem)
    velocity = problem.samples(z).q[1]
    assert np.sum(velocity[:, :2] ** 2) > 1e-3  # the torso joints move: the check below tests something
    value_torso, _ = problem.objective(z, [torso])
    value_shoulder, _ = problem.objective(z, [shoulder])
    np.testing.assert_allclose(value_torso, 2.0 * 3.0 * np.sum(velocity[:, :2] ** 2), rtol=1e-12)
    np.testing.assert_allclose(value_shoulder, np.sum(velocity[:, 2] ** 2), rtol=1e-12)
    check_objective_gradient(torso, problem, z)
    # The declared Hessian (constant_hessian) against central differences of the gradient.
    expected = finite_difference(lambda w: problem.objective(w, [torso])[1], z)
    np.testing.assert_allclose(problem.objective_hessian(z, [torso]), expected, rtol=1e-5, atol=1e-6)


def test_part_velocity_fields_checked(part_velocity: type) -> None:
    with pytest.raises(UserError, match="objective.part_velocity.part: 'spine' is not a body part"):
        part_velocity(part="spine")
    with pytest.raises(UserError, match="objective.part_velocity.scale must be a number > 0"):
        part_velocity(scale=0.0)
    with pytest.raises(UserError, match="objective.part_velocity.weight must be a number >= 0"):
        part_velocity(weight=-1.0)
