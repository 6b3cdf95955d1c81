"""Derive the `rest` posture of santos15 and santos21: the hand resting on a table in front of the body.

The posture of least discomfort (the model's weights, from its neutral posture) with the
spine upright, every joint off its limits by 5 % of its range (the realism criterion), the elbow and wrist centres on the table top (z = 0, the torso centre's
height), the elbow flexed 90 deg (the upper arm square to the forearm) and no nearer the
midline than the shoulder (beside the trunk, not inside it), and the hand point at the given place on the table; solved by SLSQP from the neutral and
from perturbed copies of it (the best feasible result). It prints the values written as
`postures.rest` in conf/model/<model>.yaml (deg; cm for prismatic joints).

    python benchmarks/derive_rest_posture.py            # both models at their documented hand points
    python benchmarks/derive_rest_posture.py santos15 30 -22 0
"""

from __future__ import annotations

import sys

import numpy as np
from motionpred.framework.model import KinematicModel
from motionpred.framework.registry import REGISTRY
from motionpred.framework.testing import composed_config
from scipy.optimize import minimize

#: The hand point of each model at rest (cm): santos15's thumb point at (30, -22, 0); santos21's
#: middle fingertip, 19 cm from the wrist instead of 10, lies 12 cm further ahead for the same forearm.
HAND_POINTS = {"santos15": (30.0, -22.0, 0.0), "santos21": (42.0, -22.0, 0.0)}
STARTS = 24
#: Share of each joint's range kept free at both limits (docs/realism.md, `limit_margin`).
LIMIT_MARGIN = 0.05


def rest_posture(model: KinematicModel, hand: np.ndarray, starts: int = STARTS) -> np.ndarray:
    """The least-discomfort posture (rad/cm), shape (n,), with the forearm on the table and the hand at ``hand``."""
    names = model.joint_names
    shoulder = model.parts.index("shoulder")
    elbow, wrist = names.index("elbow_flexion"), names.index("wrist_flexion")  # frames at the elbow, wrist
    torso = np.array([part == "torso" for part in model.parts])
    band = LIMIT_MARGIN * (model.upper - model.lower)

    def landmarks(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        origins = model.joint_positions(q)
        return origins[shoulder], origins[elbow], origins[wrist]

    def on_table(q: np.ndarray) -> np.ndarray:
        top, middle, end = landmarks(q)
        return np.array([middle[2] - hand[2], end[2] - hand[2], (top - middle) @ (end - middle)])

    constraints = [
        {"type": "eq", "fun": lambda q: model.fk(q) - hand},
        {"type": "eq", "fun": on_table},
        {"type": "ineq", "fun": lambda q: np.array([landmarks(q)[0][1] - landmarks(q)[1][1]])},
        {"type": "eq", "fun": lambda q: q[torso]},
    ]
    rng = np.random.default_rng(0)
    best = None
    for index in range(starts):
        guess = np.clip(
            model.neutral + (index > 0) * rng.normal(0.0, 0.3, model.dof), model.lower + band, model.upper - band
        )
        found = minimize(
            lambda q: float(np.sum(model.weights * (q - model.neutral) ** 2)),
            guess,
            method="SLSQP",
            bounds=list(zip(model.lower + band, model.upper - band)),
            constraints=constraints,
            options={"maxiter": 500, "ftol": 1e-12},
        )
        violation = max(
            float(np.max(np.abs(item["fun"](found.x)) if item["type"] == "eq" else -item["fun"](found.x)))
            for item in constraints
        )
        if violation < 1e-6 and (best is None or found.fun < best.fun):
            best = found
    if best is None:
        raise SystemExit(f"{model.label}: no feasible rest posture for the hand at {hand.tolist()}")
    return best.x


def main(argv: list[str]) -> None:
    chosen = {argv[0]: tuple(map(float, argv[1:4]))} if argv else HAND_POINTS
    for label, point in chosen.items():
        model = REGISTRY.create("model", composed_config([f"model={label}"])["model"])
        q = rest_posture(model, np.array(point))
        values = np.round(np.where(model.revolute, np.degrees(q), q), 2) + 0.0
        rounded = np.where(model.revolute, np.radians(values), values)
        elbow = model.joint_positions(rounded)[model.joint_names.index("elbow_flexion")]
        print(f"{label}: hand {np.round(model.fk(rounded), 2).tolist()} cm, elbow centre {np.round(elbow, 1).tolist()}")
        print(f"  rest: [{', '.join(f'{value:g}' for value in values)}]")


if __name__ == "__main__":
    main(sys.argv[1:])
