"""The end posture under a load: the load study's targets x loads, with and without the static effort.

For each target of ``+experiment=load_effect`` and each load (0, 2, 5, 10 kg) (``--study subject``: each
subject preset of ``+experiment=subject_effect`` with 5 kg), the final posture predicted with
``posture_effort=0`` (the displacement alone) and with the experiment's weight, one line of JSON each:
the end elbow flexion (deg, negative: flexed), the humeral elevation (deg: the upper arm's angle from
hanging straight down), the trunk's rotation from the all-zero start (deg) and how far the trunk top
moves toward the target (cm), the static shoulder torque of the end posture (N m, the norm of the
shoulder joints' torques), the largest static share of strength (%), and the prediction's time (ms).
With ``--motion`` each case is also solved (``--n-time`` instants) and the line gains the motion's peak
shoulder and torso torques (N m), its iterations and the solve's seconds.

Run::

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_load_posture.py [--study load|subject] [--motion] [--n-time 15]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from motionpred.framework.config.settings import Settings  # noqa: E402
from motionpred.framework.kinematics.body_frames import shoulder_centre, trunk_motion  # noqa: E402
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings  # noqa: E402
from motionpred.framework.results.realism import trunk_lean  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem, run  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

REACHES = ("seed_066", "ahead_080", "ahead_110")
#: The settings each study varies at every target.
STUDIES = {
    "load": [[f"load.mass_kg={mass}"] for mass in (0, 2, 5, 10)],
    "subject": [["load.mass_kg=5", f"subject={subject}"] for subject in ("female_p05", "male_p50", "male_p95")],
}


def posture_row(config: dict) -> dict:
    """The end posture's figures of one composed config."""
    plugins = build_plugins(config)
    model = plugins.model
    began = time.perf_counter()
    problem, target, _ = build_problem(config, plugins, Settings.parse(config))
    seconds = time.perf_counter() - began
    context = problem.context
    final = context.q_final
    names = model.joint_names
    elbow_index = names.index("elbow_flexion")
    upper_arm = model.joint_positions(final)[elbow_index] - shoulder_centre(model, final)
    elevation = np.degrees(np.arccos(-upper_arm[2] / np.linalg.norm(upper_arm)))
    angles, top = trunk_motion(model, np.vstack([context.q_init, final]))
    still = np.zeros((1, model.dof))
    dynamics = context.dynamics
    tau = dynamics.torques(final[None, :], still, still)[0]
    shoulder = np.array([part == "shoulder" for part in model.parts])
    return {
        "elbow_deg": round(float(np.degrees(final[elbow_index])), 1),
        "humeral_elevation_deg": round(float(elevation), 1),
        "trunk_deg": round(float(np.degrees(angles[-1])), 1),
        "trunk_lean_cm": round(trunk_lean(top, target), 2),
        "static_shoulder_Nm": round(float(np.linalg.norm(tau[shoulder])), 1),
        "static_strength_pct": round(float(100 * np.max(np.abs(tau) / dynamics.strength)), 1),
        "posture_ms": round(1e3 * seconds, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", choices=sorted(STUDIES), default="load")
    parser.add_argument("--motion", action="store_true", help="also solve each motion")
    parser.add_argument("--n-time", type=int, default=15)
    args = parser.parse_args()
    for reach in REACHES:
        for setting in STUDIES[args.study]:
            for effort in (["posture_effort=0"], []):
                overrides = ["+experiment=load_effect", f"reach={reach}", *setting, *effort]
                config = composed_config([*overrides, f"n_time={args.n_time}"])
                row = {"reach": reach, "setting": " ".join(setting), "posture_effort": config["posture_effort"]}
                row.update(posture_row(config))
                if args.motion:
                    began = time.perf_counter()
                    solved = run(config)
                    metrics = compute_metrics(
                        solved, dense_trajectory(solved), realism_settings(Settings.parse(config))
                    )
                    row.update(
                        success=solved.result.success,
                        iterations=solved.result.iterations,
                        solve_s=round(time.perf_counter() - began, 1),
                        peak_shoulder_Nm=round(metrics["peak_torque_shoulder_Nm"], 1),
                        peak_torso_Nm=round(metrics["peak_torque_torso_Nm"], 1),
                    )
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
