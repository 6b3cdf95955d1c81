"""The clear end posture weighs the same measure as the posture prediction: the static effort where it has one."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.load import Load
from motionpred.framework.run.clear_posture import CLEARANCE_AIM, cleared_posture
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.scene.clearance import ClearanceGeometry

pytest.importorskip("pinocchio")


def test_the_moved_posture_weighs_the_static_effort() -> None:
    """Across the chest to (55, -10, 20) with 10 kg in the hand: the posture predicted with the effort puts the upper
    arm 5.4 cm into the chest; moved clear with the effort it scores 6.90 in displacement + effort, against 7.10 for
    the posture moved by the displacement alone (which has the smaller displacement, 1.32 against 1.47)."""
    model = load_model("santos21")
    geometry = ClearanceGeometry.of_model(model, None)
    target, eps = np.array([55.0, -10.0, 20.0]), 1e-6
    effort = StaticEffort(body_dynamics(model, load=Load(mass_kg=10.0)), 3.0)
    predicted = predict_posture(model, target, eps, effort=effort).q
    assert geometry.smallest(predicted[None])["clearance_body_cm"] == pytest.approx(-5.37, abs=0.01)

    def displacement(q: np.ndarray) -> float:
        return float(np.sum(model.weights * (q - model.neutral) ** 2))

    held = cleared_posture(model, geometry, predicted, target, eps, model.weights, model.neutral, effort=effort)
    blind = cleared_posture(model, geometry, predicted, target, eps, model.weights, model.neutral)
    for moved in (held, blind):
        assert geometry.smallest(moved[None])["clearance_body_cm"] >= CLEARANCE_AIM - 1e-5
        assert np.sum((model.fk(moved) - target) ** 2) <= eps
    assert displacement(held) + effort.value(held) == pytest.approx(6.901, abs=2e-3)
    assert displacement(blind) + effort.value(blind) == pytest.approx(7.096, abs=2e-3)
    assert displacement(blind) < displacement(held)
