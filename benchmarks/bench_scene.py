"""The scene's cost and effect: ``+experiment=predictive`` with and without ``scene=table`` (and ``scene=shelf``).

Per target it prints the solve time (the least of ``--repeats`` solves in this process, after a first
one: on a shared machine the other processes only ever add to a time), the smallest clearance to the table on the 10x grid (cm, negative: through it; for the run
without the scene, measured against the same table afterwards), the smallest clearance to the body,
and the literature criteria met; then the seed 21-DOF example's solve time (the least of as many solves, in the
same process, just after: the machine's load drifts over a run) and the ratio.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scene.py
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scene.py --shelf     # also targets above and below the shelf
"""

from __future__ import annotations

import argparse

import yaml
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.testing import composed_config

TARGETS = ((41, -55, 32), (30, -45, 10), (45, -35, 40), (55, -10, 20), (25, -60, 45), (60, -40, 0), (35, -20, 50))
SHELF_TARGETS = ((45, -30, 40), (50, -30, 15))


def solved(overrides: list[str], repeats: int):
    """The run of ``overrides`` and the least solve time (s) of ``repeats`` more."""
    config = composed_config(overrides)
    result = run(config)
    times = [run(config).result.solve_seconds for _ in range(repeats)]
    return result, min(times)


def line(name: str, result, seconds: float, scene: dict) -> str:
    dense = dense_trajectory(result)
    metrics = compute_metrics(result, dense)
    against = ClearanceGeometry.of_model(result.problem.model, scene).smallest(dense.q[0])
    return (
        f"  {name:<14} {'ok ' if result.result.success else 'NOT'} solve {1000 * seconds:7.1f} ms  "
        f"scene {against['clearance_scene_cm']:7.3f} cm ({against['clearance_scene_at']:<22}) "
        f"body {metrics['clearance_body_cm']:6.2f} cm  criteria {metrics['criteria_met']}/{metrics['criteria_checked']}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--shelf", action="store_true")
    args = parser.parse_args()
    scenes = {name: yaml.safe_load((CONF_DIR / "scene" / f"{name}.yaml").read_text()) for name in ("table", "shelf")}
    cases = [("table", target) for target in TARGETS]
    cases += [("shelf", target) for target in SHELF_TARGETS] if args.shelf else []
    seed = composed_config(["plots=false"])
    run(seed)
    ratios = []
    for scene, target in cases:
        base = ["+experiment=predictive", "plots=false", f"target=[{target[0]},{target[1]},{target[2]}]"]
        print(f"target {list(target)} cm, scene={scene}")
        plain, plain_seconds = solved(base, args.repeats)
        print(line("without scene", plain, plain_seconds, scenes[scene]))
        with_scene, scene_seconds = solved([*base, f"scene={scene}"], args.repeats)
        print(line(f"scene={scene}", with_scene, scene_seconds, scenes[scene]))
        seed_seconds = min(run(seed).result.solve_seconds for _ in range(args.repeats))
        ratios.append(scene_seconds / seed_seconds)
        print(
            f"  seed 21-DOF example just after: solve {1000 * seed_seconds:.1f} ms; with the scene {ratios[-1]:.2f} x it"
        )
    print(f"with a scene: {min(ratios):.2f} to {max(ratios):.2f} x the seed 21-DOF example's solve measured beside it")


if __name__ == "__main__":
    main()
