"""The load and subject studies in one process, one line of JSON per case (docs/dynamics.md's tables).

The cases of ``+experiment=load_effect`` (0, 2, 5, 10 kg x 3 targets) and ``+experiment=subject_effect``
(the three presets with 5 kg x 3 targets), each solved in process with ``--n-time`` instants (15 by
default; the experiments use 43) with the end posture of the displacement alone (``posture_effort=0``;
benchmarks/study_load_posture.py measures the load study with the static effort): peak shoulder and torso
torques (N m), peak percent of strength, trunk range (deg), the final elbow angle (deg), effort (J),
iterations and seconds.

Run::

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_dynamics.py [--n-time 15]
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
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory, realism_settings  # noqa: E402
from motionpred.framework.run.pipeline import run  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

REACHES = ("seed_066", "ahead_080", "ahead_110")
STUDIES = {
    "load": [f"load.mass_kg={mass}" for mass in (0, 2, 5, 10)],
    "subject": ["subject=female_p05", "subject=male_p50", "subject=male_p95"],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-time", type=int, default=15)
    args = parser.parse_args()
    for study, settings in STUDIES.items():
        for reach in REACHES:
            for setting in settings:
                overrides = [
                    "+experiment=load_effect",
                    f"reach={reach}",
                    setting,
                    f"n_time={args.n_time}",
                    "posture_effort=0",
                ]
                config = composed_config(overrides + (["load.mass_kg=5"] if study == "subject" else []))
                began = time.perf_counter()
                solved = run(config)
                metrics = compute_metrics(solved, dense_trajectory(solved), realism_settings(Settings.parse(config)))
                final = solved.problem.samples(solved.result.z).q[0][-1]
                elbow = np.degrees(final[solved.problem.model.joint_names.index("elbow_flexion")])
                row = {
                    "study": study,
                    "reach": reach,
                    "setting": setting,
                    "success": solved.result.success,
                    "iterations": solved.result.iterations,
                    "seconds": round(time.perf_counter() - began, 1),
                    "shoulder_Nm": round(metrics["peak_torque_shoulder_Nm"], 1),
                    "torso_Nm": round(metrics["peak_torque_torso_Nm"], 1),
                    "strength_pct": round(metrics["peak_strength_pct"], 1),
                    "trunk_range_deg": round(metrics["trunk_range_deg"], 1),
                    "elbow_final_deg": round(float(elbow), 1),
                    "effort_J": round(metrics["effort_J"], 2),
                }
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
