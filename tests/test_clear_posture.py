"""The clear end posture: the same measure as the posture prediction (the static effort where it has one), clear
above the shelf where a local search from the predicted posture was not, the same bit for bit, and one line where
none exists."""

from __future__ import annotations

import json
import re

import motionpred.framework.run.clear_posture as clear_posture
import motionpred.framework.run.pipeline as pipeline
import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.load import Load
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.clear_posture import CLEARANCE_AIM, NoClearPosture, cleared_posture
from motionpred.framework.run.pipeline import END_POSTURE_TIGHTENING, build_plugins, build_problem, run
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.run.static_effort import StaticEffort
from motionpred.framework.scene.clear_starts import SWIVEL_COUNT
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.testing import composed_config


def test_the_moved_posture_weighs_the_static_effort() -> None:
    """Across the chest to (55, -10, 20) with 10 kg in the hand: the posture predicted with the effort puts the upper
    arm 5.4 cm into the chest; moved clear with the effort it scores 6.90 in displacement + effort, against 7.10 for
    the posture moved by the displacement alone (which has the smaller displacement, 1.32 against 1.47)."""
    pytest.importorskip("pinocchio")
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


def _end_posture(target: str, *extra: str) -> tuple[np.ndarray, np.ndarray, ClearanceGeometry]:
    """The predicted end posture (the scene drawn, not avoided) and the run's end posture of ``+experiment=predictive
    scene=shelf`` at ``target``, and the run's geometry."""
    overrides = ["+experiment=predictive", "scene=shelf", f"target={target}", "plots=false", *extra]
    blind = composed_config([*overrides, "objective.clearance.weight=0"])
    predicted = build_problem(blind, build_plugins(blind))[0].context.q_final
    config = composed_config(overrides)
    problem = build_problem(config, build_plugins(config))[0]
    return predicted, problem.context.q_final, problem.context.clearance


def _clearing_call(monkeypatch, scene: str, target: str) -> dict:
    """The arguments of the run's :func:`cleared_posture` call under ``+experiment=predictive scene=<scene>`` at
    ``target``, by name."""
    calls = []

    def recorded(model, geometry, q, target, eps, weights, reference, effort=None):
        calls.append(dict(model=model, geometry=geometry, q=q, target=target, eps=eps, weights=weights))
        calls[-1].update(reference=reference, effort=effort)
        return q

    with monkeypatch.context() as patch:
        patch.setattr(pipeline, "cleared_posture", recorded)
        config = composed_config(["+experiment=predictive", f"scene={scene}", f"target={target}", "plots=false"])
        build_problem(config, build_plugins(config))
    assert len(calls) == 1
    return calls[0]


def _measure(call: dict, p: np.ndarray) -> float:
    """The posture measure of the call's prediction at ``p`` (n,): weighted displacement plus static effort."""
    effort = 0.0 if call["effort"] is None else call["effort"].value(p)
    return float(np.sum(call["weights"] * (p - call["reference"]) ** 2)) + effort


def _counting_swivels(monkeypatch) -> list[int]:
    """Count the calls of :func:`swivel_starts` from :func:`cleared_posture` (one entry a call)."""
    counted: list[int] = []
    swivels = clear_posture.swivel_starts

    def counting(*arguments):
        counted.append(1)
        return swivels(*arguments)

    monkeypatch.setattr(clear_posture, "swivel_starts", counting)
    return counted


def test_a_shallow_overlap_is_cleared_from_the_predicted_posture_alone(monkeypatch) -> None:
    """On the table at (40, -10, 3) the predicted posture's forearm lies 1.98 cm in the table top (shallower than
    SHALLOW_CM): its own solve ends clear at measure 1.454 (the predicted posture's 1.398), no swivelled start is
    built, and the search from all 12 starts (forced by SHALLOW_CM = 0) finds no lower measure."""
    call = _clearing_call(monkeypatch, "table", "[40,-10,3]")
    geometry, q = call["geometry"], call["q"]
    assert geometry.contacts(q[None]).distance.min() == pytest.approx(-1.98, abs=0.01)
    counted = _counting_swivels(monkeypatch)
    moved = cleared_posture(**call)
    assert counted == []
    assert geometry.contacts(moved[None]).distance.min() >= CLEARANCE_AIM - 1e-5
    assert np.sum((call["model"].fk(moved) - call["target"]) ** 2) <= call["eps"]
    assert _measure(call, q) == pytest.approx(1.398, abs=2e-3)
    assert _measure(call, moved) == pytest.approx(1.454, abs=2e-3)
    monkeypatch.setattr(clear_posture, "SHALLOW_CM", 0.0)
    searched = cleared_posture(**call)
    assert counted == [1]
    assert _measure(call, searched) >= _measure(call, moved) - 1e-3


def test_a_deep_overlap_above_the_board_takes_the_swivelled_starts(monkeypatch) -> None:
    """At (50, -30, 45) the predicted forearm crosses the shelf's board 3.81 cm deep (deeper than SHALLOW_CM): the
    swivelled starts are built and the end posture measures 3.195 (the same, bit for bit, where the predicted
    posture's own solve is tried first and refused: SHALLOW_CM infinite); that own solve (kept with SHALLOW_CM and
    ACCEPTED_RATIO infinite) ends clear too but at 14.42, over ACCEPTED_RATIO times the predicted posture's 2.268."""
    call = _clearing_call(monkeypatch, "shelf", "[50,-30,45]")
    geometry, q = call["geometry"], call["q"]
    assert geometry.contacts(q[None]).distance.min() == pytest.approx(-3.81, abs=0.01)
    counted = _counting_swivels(monkeypatch)
    moved = cleared_posture(**call)
    assert counted == [1]
    assert geometry.contacts(moved[None]).distance.min() >= CLEARANCE_AIM - 1e-5
    assert _measure(call, q) == pytest.approx(2.268, abs=2e-3)
    assert _measure(call, moved) == pytest.approx(3.195, abs=2e-3)
    ratio = clear_posture.ACCEPTED_RATIO
    monkeypatch.setattr(clear_posture, "SHALLOW_CM", np.inf)
    refused = cleared_posture(**call)
    assert counted == [1, 1] and refused.tobytes() == moved.tobytes()
    monkeypatch.setattr(clear_posture, "ACCEPTED_RATIO", np.inf)
    own = cleared_posture(**call)
    assert counted == [1, 1]
    assert geometry.contacts(own[None]).distance.min() >= CLEARANCE_AIM - 1e-5
    assert _measure(call, own) == pytest.approx(14.42, abs=0.01)
    assert _measure(call, own) > ratio * _measure(call, q)


@pytest.mark.slow
def test_above_the_shelf_where_the_local_search_failed_the_end_posture_and_the_motion_are_clear() -> None:
    """At (65, -45, 35), 4 cm above the board and 5 cm from its far edge, the predicted posture's forearm crosses the
    board (3.7 cm deep); moved out from the predicted posture, the reference or the middle of the limits, the arm
    stayed in it. From the swivelled starts the end posture is clear by the aim, the hand within eps of the target,
    and the motion to it clear of the board and the body on the 10x grid."""
    predicted, moved, geometry = _end_posture("[65,-45,35]")
    assert geometry.contacts(predicted[None]).distance.min() == pytest.approx(-3.680, abs=0.01)
    target, eps = np.array([65.0, -45.0, 35.0]), 1e-4 * END_POSTURE_TIGHTENING
    assert np.sum((load_model("santos21").fk(moved) - target) ** 2) <= eps
    assert geometry.contacts(moved[None]).distance.min() >= CLEARANCE_AIM - 1e-5
    result = run(composed_config(["+experiment=predictive", "scene=shelf", "target=[65,-45,35]", "plots=false"]))
    metrics = compute_metrics(result, dense_trajectory(result))
    assert result.result.success and metrics["eps_met_dense_10x"]
    assert metrics["clearance_scene_cm"] >= 0.0 and metrics["clearance_body_cm"] >= 0.0 and metrics["collision_free"]


@pytest.mark.slow
def test_the_clear_end_posture_is_the_same_bit_for_bit() -> None:
    """Two runs' searches from the same predicted posture give the same end posture, every bit of it."""
    first = _end_posture("[50,-30,45]")[1]
    second = _end_posture("[50,-30,45]")[1]
    assert first.tobytes() == second.tobytes()


def test_a_target_inside_the_board_ends_in_one_line(tmp_path, capsys) -> None:
    """At (50, -30, 30), the board's centre, the hand's last sphere (radius r, on the hand point) lies r + 1 cm (the
    board's half thickness) less the hand's tolerance inside the board whatever the posture: exit status 2 and one
    line naming the target and the obstacle, before any start is tried; the run directory holds no results but the
    error's record."""
    from app_runner import run_app

    config = composed_config(["+experiment=predictive", "scene=shelf", "target=[50,-30,30]"])
    geometry = ClearanceGeometry.of_model(build_plugins(config).model, config.get("obstacles"))
    inside = geometry.radius[-1] + 1.0 - np.sqrt(1e-4 * END_POSTURE_TIGHTENING)
    line = (
        f"target [50.0, -30.0, 30.0] cm: the hand there lies {inside:.3g} cm inside obstacles.boxes[0] whatever the "
        "posture of santos21, so no end posture clears the scene; move the target or the obstacle"
    )
    with pytest.raises(NoClearPosture, match=re.escape(line)):
        build_problem(config, build_plugins(config))
    status, _, err = run_app(["+experiment=predictive", "scene=shelf", "target=[50,-30,30]"], tmp_path, capsys)
    assert status == 2 and err.strip().splitlines() == [f"motionpred: error: {line}"]
    assert sorted(path.name for path in tmp_path.iterdir()) == [".hydra", ".motionpred.lock", "main.log", "result.json"]
    record = json.loads((tmp_path / "result.json").read_text())
    assert record["status"] == "error" and record["message"] == line


def test_where_no_start_gives_a_clear_posture_the_search_ends_in_one_line() -> None:
    """A target inside a closed box (six walls 1 cm thick, 10 cm from it): the hand fits inside, the forearm cannot
    reach it without crossing a wall, so no start ends clear, whatever the evaluations (40 a start here): the line
    names the target, the walls and the starts."""
    model = load_model("santos21")
    target, eps = np.array([50.0, -30.0, 15.0]), 1e-6
    walls = [
        {"center": (target + 10.5 * sign * axis).tolist(), "size": np.where(axis > 0, 1.0, 22.0).tolist()}
        for axis in np.eye(3)
        for sign in (-1.0, 1.0)
    ]
    geometry = ClearanceGeometry.of_model(model, {"boxes": walls})
    predicted = predict_posture(model, target, eps).q
    with pytest.raises(NoClearPosture) as raised:
        cleared_posture(model, geometry, predicted, target, eps, model.weights, model.neutral, max_evaluations=40)
    walls_named = ", ".join(f"obstacles.boxes[{k}]" for k in range(6))
    assert re.fullmatch(
        re.escape(
            "target [50.0, -30.0, 15.0] cm: no end posture of santos21 found with the hand there and the arm clear of "
            f"the scene ({walls_named}) and of the body ({SWIVEL_COUNT} starts; "
        )
        + r"(the least overlap with the hand there [0-9.]+ cm|none reached it)\); move the target or the obstacles",
        str(raised.value),
    )
