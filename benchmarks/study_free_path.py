"""Free-path reaching from the rest posture: the literature criteria (docs/realism.md) per model and target.

Each model is a set of overrides on top of the free path from rest (``path=free
initial_posture=rest``, santos21, spine 200 / clavicle 5 posture weights, the penalty solver: with the path free only the ends are
constraints and they hold by construction). It prints, per model and target, whether the
solve converged, the criteria met of those checked and the figures behind them, then each
model's total.

Targets: the seed's (41, -55, 32) and the six the natural experiment was never tuned on.

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py            # every model
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --quick    # joint jerk on poly6 only
    OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py --start hanging
"""

from __future__ import annotations

import argparse
import time

from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config

TARGETS = ((41, -55, 32), (30, -45, 10), (45, -35, 40), (55, -10, 20), (25, -60, 45), (60, -40, 0), (35, -20, 50))
BASE = (
    "path=free",
    "initial_posture=rest",
    "posture_weights={torso:200,clavicle:5}",
    "solver=levenberg_marquardt",
    "plots=false",
)
JOINT_JERK = ("objective=[jerk]", "objective.jerk.part_weights={torso:200,clavicle:5}")
BSPLINE = ("trajectory=bspline", "trajectory.n_coeffs=12", "trajectory.zero_end_velocity=true")
POLY6 = ("trajectory=poly6",)


def composite(hand_weight: float) -> tuple[str, ...]:
    """Joint jerk (spine 200, clavicle 5) plus hand jerk at ``hand_weight``."""
    return (
        "objective=[jerk,hand_jerk]",
        "objective.jerk.part_weights={torso:200,clavicle:5}",
        f"objective.hand_jerk.weight={hand_weight:g}",
    )


#: The models: B-splines end at rest in velocity only (free end accelerations); the sixth-order
#: polynomial also in acceleration, as a minimum-jerk movement does.
MODELS = {
    "jerk bspline12": (*BSPLINE, *JOINT_JERK),
    "jerk poly6": (*POLY6, *JOINT_JERK),
    "jerk+hand_jerk 3e-3 poly6": (*POLY6, *composite(3e-3)),
    "jerk+hand_jerk 1e-2 poly6": (*POLY6, *composite(1e-2)),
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="joint jerk on poly6 only")
    parser.add_argument("--start", default="rest", help="initial_posture: rest (default) or hanging")
    args = parser.parse_args()
    models = {"jerk poly6": MODELS["jerk poly6"]} if args.quick else MODELS
    header = f"{'model':26s} {'target':16s} {'ok':3s} {'met':5s} " + " ".join(f"{h:>9s}" for _, h, _ in COLUMNS)
    print(header + "   solve s")
    for name, overrides in models.items():
        met = checked = 0
        for target in TARGETS:
            target_field = f"target=[{target[0]},{target[1]},{target[2]}]"
            config = composed_config([*BASE, *overrides, target_field, f"initial_posture={args.start}"])
            began = time.perf_counter()
            solved = run(config)
            seconds = time.perf_counter() - began
            metrics = compute_metrics(solved, dense_trajectory(solved))
            met += metrics["criteria_met"]
            checked += metrics["criteria_checked"]
            figures = " ".join(f"{fmt.format(metrics[key]):>9s}" for key, _, fmt in COLUMNS)
            print(
                f"{name:26s} {str(target):16s} {'y' if solved.result.success else 'n':3s} "
                f"{metrics['criteria_met']}/{metrics['criteria_checked']:<3d} {figures}   {seconds:.1f}"
            )
        print(f"{name:26s} total criteria met {met} of {checked}")


if __name__ == "__main__":
    main()
