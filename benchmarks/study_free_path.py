"""Free-path reaching from the rest posture: the literature criteria (docs/realism.md) per model and target.

Each model is a set of overrides on top of the free path from rest (``path=free
initial_posture=rest``, santos21, spine 200 / clavicle 5 posture weights, the penalty solver: with the path free only the ends are
constraints and they hold by construction). It prints, per model and target, whether the
solve converged, the criteria met of those checked and the figures behind them, then each
model's total on the study's targets and on the targets chosen after it.

Targets: the seed's (41, -55, 32) and the six the natural experiment was never tuned on (the study's),
and four chosen after the study (``--targets new``): low ahead, high to the side, beyond arm's length
ahead and above the shoulder, and far to the side.

``--line-bound`` measures instead the straightest hand path a synchronous joint movement can give:
joint-space minimum jerk with every joint on one time profile moves the posture along the straight
joint-space line from the start to the end posture, so its hand path depends on the end posture only.
For each target it prints the straightness of that line to the predicted end posture and the least
found (SLSQP from the predicted one and five starts scattered about it) over every end posture that reaches the target, keeps each joint
more than 6 % of its range from its limits and the spine within 0.2 deg of its start, then the same
with the forearm rotation within 15 deg of the predicted end posture's (the hand's orientation kept);
for each it solves joint jerk on poly6 toward that end posture (the run's posture prediction replaced
by it) and prints the criteria that motion meets.

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py            # every model, every target
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --quick    # joint jerk on poly6 only
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --models "jerk poly6" "jerk+hand_jerk 1e-1 bspline10a"
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --models "predictive line 0" "predictive"
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --targets new
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --line-bound
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --start hanging
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --distances

``--distances`` scores the predictive experiment at targets along :data:`DIRECTIONS` from the shoulder centre at
the start posture, at :data:`REACH_RATIOS` arm lengths: the trunk's range against the reach ratio (docs/realism.md).
"""

from __future__ import annotations

import argparse
from types import SimpleNamespace
from unittest import mock

import numpy as np
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.results.realism import path_straightness
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config
from scipy.optimize import minimize

STUDY_TARGETS = (
    (41, -55, 32),
    (30, -45, 10),
    (45, -35, 40),
    (55, -10, 20),
    (25, -60, 45),
    (60, -40, 0),
    (35, -20, 50),
)
#: Chosen after the study: low ahead (75 % of arm length from the shoulder at rest), high to the side (63 %),
#: beyond reach ahead and above the shoulder (108 %), far to the side (83 %).
NEW_TARGETS = ((50, -15, 5), (20, -50, 60), (78, -30, 50), (10, -80, 25))
TARGET_SETS = {"study": STUDY_TARGETS, "new": NEW_TARGETS, "all": STUDY_TARGETS + NEW_TARGETS}
BASE = (
    "path=free",
    "initial_posture=rest",
    "posture_weights={torso:200,clavicle:5}",
    "solver=levenberg_marquardt",
    "plots=false",
)
JOINT_JERK = ("objective=[jerk]", "objective.jerk.part_weights={torso:200,clavicle:5}")
BSPLINE = ("trajectory=bspline", "trajectory.n_coeffs=12", "trajectory.zero_end_velocity=true")
#: Ten cubic B-spline coefficients, the first three and last three equal: at rest in velocity and acceleration.
BSPLINE_AT_REST = (
    "trajectory=bspline",
    "trajectory.n_coeffs=10",
    "trajectory.zero_end_velocity=true",
    "trajectory.zero_end_acceleration=true",
)
POLY6 = ("trajectory=poly6",)
#: Hand-jerk weights of the composite on the B-spline at rest (1e-3 to 1e-1: from a slight to a straight hand path).
HAND_JERK_WEIGHTS = (1e-3, 3e-3, 1e-2, 3e-2, 1e-1)


def composite(hand_weight: float) -> tuple[str, ...]:
    """Joint jerk (spine 200, clavicle 5) plus hand jerk at ``hand_weight``."""
    return (
        "objective=[jerk,hand_jerk]",
        "objective.jerk.part_weights={torso:200,clavicle:5}",
        f"objective.hand_jerk.weight={hand_weight:g}",
    )


#: Weights of the end posture's line straightness (``posture_straightness``) the study scores with joint jerk on
#: poly6 (1e4: the predictive experiment's).
STRAIGHTNESS_WEIGHTS = (1e3, 1e4, 3e4)
#: The predictive experiment as it is (joint jerk and clearance on poly6, its end posture for a straight line).
PREDICTIVE = ("+experiment=predictive",)
#: The models: B-splines end at rest in velocity only (free end accelerations) or, ``bspline10a``, in
#: acceleration too, as the sixth-order polynomial and a minimum-jerk movement do; ``line`` WEIGHT: the end
#: posture predicted for a straight joint-space line (``posture_straightness``); ``predictive``: the experiment
#: (with the clearance term), ``predictive line 0`` without the straight-line end posture.
MODELS = {
    "jerk bspline12": (*BSPLINE, *JOINT_JERK),
    "jerk poly6": (*POLY6, *JOINT_JERK),
    **{f"jerk poly6 line {w:g}": (*POLY6, *JOINT_JERK, f"posture_straightness={w:g}") for w in STRAIGHTNESS_WEIGHTS},
    "predictive": PREDICTIVE,
    "predictive line 0": (*PREDICTIVE, "posture_straightness=0"),
    "jerk+hand_jerk 3e-3 poly6": (*POLY6, *composite(3e-3)),
    "jerk+hand_jerk 1e-2 poly6": (*POLY6, *composite(1e-2)),
    "jerk bspline10a": (*BSPLINE_AT_REST, *JOINT_JERK),
    **{f"jerk+hand_jerk {w:g} bspline10a": (*BSPLINE_AT_REST, *composite(w)) for w in HAND_JERK_WEIGHTS},
}
COLUMNS = (
    ("hand_path_straightness", "straight", "{:.3f}"),
    ("hand_speed_peak_ratio", "peak/mean", "{:.2f}"),
    ("hand_speed_peak_fraction", "t_peak", "{:.2f}"),
    ("peak_time_spread_shoulder_elbow_s", "sh-el s", "{:.3f}"),
    ("joints_multi_peaked", "multi", "{:d}"),
    ("reversals_arm", "rev", "{:d}"),
    ("trunk_range_deg", "trunk", "{:.1f}"),
    ("near_limit_seconds", "limit s", "{:.2f}"),
)
#: Points of the joint-space line (its fraction from the start to the end posture) where --line-bound measures the hand.
LINE_POINTS = np.linspace(0.0, 1.0, 41)
#: --line-bound: the share of each joint's range kept from its limits, and the spine's freedom (rad, 0.2 deg).
LINE_LIMIT_MARGIN = 0.06
LINE_SPINE_FREEDOM = np.radians(0.2)
#: --line-bound's starts (the predicted end posture and others scattered about it by a normal spread, rad), and
#: how near (cm) an end posture found must put the hand to the target.
LINE_STARTS = 6
LINE_START_SPREAD = 0.5
LINE_REACH_CM = 1e-3
#: --line-bound's second search: the forearm rotation within 15 deg (rad) of the predicted end posture's.
LINE_FOREARM_FREEDOM = np.radians(15.0)

#: --distances: the directions from the shoulder centre (toward (78,-30,50); ahead at shoulder height; 45 deg to
#: the side, level) and the reach ratios (target distance over arm length) scored along each.
DIRECTIONS = {"toward (78,-30,50)": None, "ahead": (1.0, 0.0, 0.0), "45 deg side": (1.0, -1.0, 0.0)}
REACH_RATIOS = (0.7, 0.8, 0.95, 0.99, 1.01, 1.04, 1.08, 1.12, 1.16)


def config_of(overrides: tuple[str, ...], target: tuple[int, int, int], start: str) -> dict:
    """The composed config of one model (``overrides``) at one target from ``start``."""
    return composed_config(
        [*BASE, *overrides, f"target=[{target[0]},{target[1]},{target[2]}]", f"initial_posture={start}"]
    )


def seed_solve_seconds() -> float:
    """The seed 21-DOF example's solve (s), the second of two in this process (the first loads the kernels)."""
    run(composed_config(["plots=false"]))
    return run(composed_config(["plots=false"])).result.solve_seconds


def study(models: dict[str, tuple[str, ...]], targets: tuple[tuple[int, int, int], ...], start: str) -> None:
    """Print every model's criteria and figures per target, its totals on the study's and the new targets, and its
    slowest solve after the first against the seed example's solve in the same process."""
    seed = seed_solve_seconds()
    print(f"seed 21-DOF example solve: {1000 * seed:.1f} ms")
    header = f"{'model':30s} {'target':16s} {'ok':3s} {'met':5s} " + " ".join(f"{h:>9s}" for _, h, _ in COLUMNS)
    print(header + "   solve s  posture s")
    for name, overrides in models.items():
        totals = {"study": [0, 0], "new": [0, 0]}
        solves, postures, everything = [], [], 0
        for target in targets:
            solved = run(config_of(overrides, target, start))
            seconds = solved.result.solve_seconds
            solves.append(seconds)
            postures.append(solved.result.posture_seconds)
            metrics = compute_metrics(solved, dense_trajectory(solved))
            total = totals["study" if target in STUDY_TARGETS else "new"]
            total[0] += metrics["criteria_met"]
            total[1] += metrics["criteria_checked"]
            everything += metrics["criteria_met"] == metrics["criteria_checked"]
            figures = " ".join(f"{fmt.format(metrics[key]):>9s}" for key, _, fmt in COLUMNS)
            print(
                f"{name:30s} {str(target):16s} {'y' if solved.result.success else 'n':3s} "
                f"{metrics['criteria_met']}/{metrics['criteria_checked']:<3d} {figures}   {seconds:.3f}"
                f"    {solved.result.posture_seconds:.3f}"
            )
        summary = ", ".join(f"{key} targets {met} of {checked}" for key, (met, checked) in totals.items() if checked)
        steady = max(solves[1:], default=solves[0])
        print(
            f"{name:30s} criteria met: {summary}; every criterion at {everything} of {len(targets)} targets; slowest "
            f"solve after the first {steady / seed:.1f}x the seed's, slowest posture prediction "
            f"{1000 * max(postures[1:], default=postures[0]):.0f} ms"
        )


def hand_on_line(model, q_init: np.ndarray, q_end: np.ndarray) -> np.ndarray:
    """The hand (cm) at :data:`LINE_POINTS` of the joint-space line from ``q_init`` to ``q_end``, shape (P, 3)."""
    return np.array([model.fk(q_init + s * (q_end - q_init)) for s in LINE_POINTS])


def straightest_end(
    model, q_init: np.ndarray, q_final: np.ndarray, goal: np.ndarray, forearm_freedom: float | None
) -> np.ndarray:
    """The end posture (n,) reaching ``goal`` whose joint-space line from ``q_init`` bows the hand least.

    SLSQP on the summed squared distance of :func:`hand_on_line` from the start-target line, from
    ``q_final`` and from :data:`LINE_STARTS` - 1 starts scattered about it (the arm joints by
    :data:`LINE_START_SPREAD`), keeping the best that reaches the goal within :data:`LINE_REACH_CM`;
    every joint more than :data:`LINE_LIMIT_MARGIN` of its range from its limits, the spine within
    :data:`LINE_SPINE_FREEDOM` of its start and, unless ``forearm_freedom`` (rad) is None, the forearm
    rotation within it of ``q_final`` (the hand's orientation near the predicted one).
    """
    hand_start = model.fk(q_init)
    axis = (goal - hand_start) / np.linalg.norm(goal - hand_start)

    def bow(q_end: np.ndarray) -> float:
        offset = hand_on_line(model, q_init, q_end) - hand_start
        perpendicular = offset - np.outer(offset @ axis, axis)
        return float(np.sum(perpendicular**2)) / float(np.sum((goal - hand_start) ** 2))

    span = model.upper - model.lower
    lower, upper = model.lower + LINE_LIMIT_MARGIN * span, model.upper - LINE_LIMIT_MARGIN * span
    parts = np.array(model.parts)
    held = [("torso", q_init, LINE_SPINE_FREEDOM)]
    if forearm_freedom is not None:
        held.append(("forearm", q_final, forearm_freedom))
    for part, around, freedom in held:
        joints = parts == part
        lower[joints] = np.maximum(lower[joints], around[joints] - freedom)
        upper[joints] = np.minimum(upper[joints], around[joints] + freedom)
    scatter = np.random.default_rng(0).normal(0.0, LINE_START_SPREAD, (LINE_STARTS, q_final.shape[0]))
    scatter[0] = 0.0
    scatter[:, parts == "torso"] = 0.0
    best, least = q_final, np.inf
    for offset in scatter:
        found = minimize(
            bow,
            np.clip(q_final + offset, lower, upper),
            method="SLSQP",
            bounds=list(zip(lower, upper)),
            constraints=[{"type": "eq", "fun": lambda q: model.fk(q) - goal}],
            options={"maxiter": 300},
        )
        if np.linalg.norm(model.fk(found.x) - goal) < LINE_REACH_CM and bow(found.x) < least:
            best, least = found.x, bow(found.x)
    return best


def criteria_toward(q_end: np.ndarray, target: tuple[int, int, int], start: str) -> str:
    """Joint jerk on poly6 toward the end posture ``q_end`` (the posture prediction replaced by it): criteria met,
    checked and the names of those failed."""
    with mock.patch("motionpred.framework.run.pipeline.predict_posture", return_value=SimpleNamespace(q=q_end)):
        solved = run(config_of((*POLY6, *JOINT_JERK), target, start))
    metrics = compute_metrics(solved, dense_trajectory(solved))
    failed = [
        key.removeprefix("criterion_")
        for key, value in metrics.items()
        if key.startswith("criterion_") and value is False
    ]
    return f"{metrics['criteria_met']}/{metrics['criteria_checked']} {','.join(failed) or '-'}"


def line_bound(targets: tuple[tuple[int, int, int], ...], start: str) -> None:
    """Print, per target, the straightness of the joint-space line to the predicted end posture and the least found,
    with any forearm rotation and with it within :data:`LINE_FOREARM_FREEDOM` of the predicted, and the criteria
    joint jerk meets toward each."""
    print(
        f"{'target':16s} {'predicted':>9s} {'any end':>8s} {'moved deg':>9s} {'criteria':28s} "
        f"{'forearm kept':>12s} {'criteria':28s}"
    )
    for target in targets:
        solved = run(config_of((*POLY6, *JOINT_JERK), target, start))
        model, context = solved.problem.model, solved.problem.context
        q_init, q_final = context.q_init, context.q_final
        hand_start, goal = model.fk(q_init), np.asarray(target, dtype=float)
        row = f"{str(target):16s} {path_straightness(hand_on_line(model, q_init, q_final), hand_start, goal):9.3f}"
        for freedom in (None, LINE_FOREARM_FREEDOM):
            q_end = straightest_end(model, q_init, q_final, goal, freedom)
            bowed = path_straightness(hand_on_line(model, q_init, q_end), hand_start, goal)
            moved = "" if freedom is not None else f" {np.degrees(np.max(np.abs(q_end - q_final))):9.0f}"
            row += f" {bowed:{8 if freedom is None else 12}.3f}{moved} {criteria_toward(q_end, target, start):28s}"
        print(row, flush=True)


def distances(start: str) -> None:
    """Print the predictive experiment's trunk range, straightness, hand speed peak and criteria met at
    :data:`REACH_RATIOS` along each of :data:`DIRECTIONS`."""
    probe = run(config_of(PREDICTIVE, (78, -30, 50), start)).problem
    model, shoulder = probe.model, shoulder_centre(probe.model, probe.context.q_init)
    print(
        f"{'direction':20s} {'ratio':>5s} {'target':>20s} {'trunk':>6s} {'straight':>8s} "
        f"{'peak':>5s} {'t_peak':>6s}  met"
    )
    for name, direction in DIRECTIONS.items():
        axis = np.asarray((78.0, -30.0, 50.0) - shoulder if direction is None else direction, dtype=float)
        axis /= np.linalg.norm(axis)
        for ratio in REACH_RATIOS:
            target = tuple(float(x) for x in np.round(shoulder + ratio * arm_length(model) * axis, 2))
            solved = run(config_of(PREDICTIVE, target, start))
            metrics = compute_metrics(solved, dense_trajectory(solved))
            failed = [
                k.removeprefix("criterion_") for k, v in metrics.items() if k.startswith("criterion_") and v is False
            ]
            print(
                f"{name:20s} {ratio:5.2f} {str(target):>20s} {metrics['trunk_range_deg']:6.1f} "
                f"{metrics['hand_path_straightness']:8.3f} {metrics['hand_speed_peak_ratio']:5.2f} "
                f"{metrics['hand_speed_peak_fraction']:6.2f}  {metrics['criteria_met']}/{metrics['criteria_checked']}"
                f" {'y' if solved.result.success else 'n'} {','.join(failed) or '-'}",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="joint jerk on poly6 only")
    parser.add_argument("--models", nargs="+", choices=sorted(MODELS), help="these models only")
    parser.add_argument("--targets", choices=sorted(TARGET_SETS), default="all", help="the study's, the new or all")
    parser.add_argument("--line-bound", action="store_true", help="the straightest synchronous joint movement")
    parser.add_argument("--start", default="rest", help="initial_posture: rest (default) or hanging")
    parser.add_argument("--distances", action="store_true", help="predictive along directions at reach ratios")
    args = parser.parse_args()
    if args.distances:
        distances(args.start)
        return
    targets = TARGET_SETS[args.targets]
    if args.line_bound:
        line_bound(targets, args.start)
        return
    names = ["jerk poly6"] if args.quick else (args.models or list(MODELS))
    study({name: MODELS[name] for name in names}, targets, args.start)


if __name__ == "__main__":
    main()
