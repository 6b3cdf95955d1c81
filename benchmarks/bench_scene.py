"""The scene's cost and effect: ``+experiment=predictive`` with and without ``scene=table`` (and ``scene=shelf``).

Per target it prints the solve time (the least of ``--repeats`` solves in this process, after a first
one: on a shared machine the other processes only ever add to a time), the smallest clearance to the table on the 10x grid (cm, negative: through it; for the run
without the scene, measured against the same table afterwards), the smallest clearance to the body,
and the literature criteria met; then the seed 21-DOF example's solve time (the least of as many solves, in the
same process, just after: the machine's load drifts over a run) and the ratio.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scene.py
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scene.py --shelf     # also targets above and below the shelf

With ``--end-postures`` it measures the clear end posture instead (:mod:`motionpred.framework.run.clear_posture`) on
:data:`END_POSTURE_TARGETS`, shelf and table targets above, below and beside the solids (one inside the shelf's
board, where none exists): per target the predicted posture's overlap, the end posture's clearance (or the run's
one-line error), the posture measure of the predicted and of the end posture (the weighted displacement from the
reference, plus the static effort where the prediction weighs one; "-" where no clearing was needed) with the overlap
of the posture cleared (the least-displacement one, where the straight-line posture overlaps), the posture
time (prediction and clearing, the least of ``--repeats`` after the run) and the motion's clearance on the 10x grid.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scene.py --end-postures
"""

from __future__ import annotations

import argparse

import motionpred.framework.run.pipeline as pipeline
import yaml
from motionpred.framework.config.loading import CONF_DIR
from motionpred.framework.errors import UserError
from motionpred.framework.results.metrics import compute_metrics, dense_trajectory
from motionpred.framework.run.clear_posture import posture_measure
from motionpred.framework.run.pipeline import build_plugins, build_problem, run
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.testing import composed_config

TARGETS = ((41, -55, 32), (30, -45, 10), (45, -35, 40), (55, -10, 20), (25, -60, 45), (60, -40, 0), (35, -20, 50))
SHELF_TARGETS = ((45, -30, 40), (50, -30, 15))
#: (scene, target cm) of ``--end-postures``: above the shelf's board (x 30 to 70, y -60 to 0, z 29 to 31), below it,
#: beside it, inside it; on and above the table (top at z -3.5).
END_POSTURE_TARGETS = (
    *(
        ("shelf", target)
        for target in (
            (50, -30, 45),
            (45, -30, 40),
            (60, -30, 40),
            (65, -45, 35),
            (40, -50, 50),
            (55, -10, 38),
            (35, -30, 34),
            (50, -30, 15),
            (60, -30, 24),
            (55, -5, 25),
            (50, 5, 30),
            (50, -65, 30),
            (75, -30, 30),
            (50, -30, 30),
        )
    ),
    *(("table", target) for target in ((40, -10, 3), (55, -10, 20), (60, -40, 2), (30, -60, 3))),
)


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


def measured_clearing(measures: list[tuple[float, float, float]]):
    """``pipeline.cleared_posture``, appending to ``measures`` at each call the overlap (cm, negative) of the posture
    it clears and the posture measure of that and of the end posture."""
    clearing = pipeline.cleared_posture

    def cleared(model, geometry, q, target, eps, weights, reference, effort=None, **options):
        moved = clearing(model, geometry, q, target, eps, weights, reference, effort=effort, **options)
        overlap = float(geometry.contacts(q[None]).distance.min())
        measures.append((overlap, *(posture_measure(p, weights, reference, effort) for p in (q, moved))))
        return moved

    return cleared


def end_postures(repeats: int) -> None:
    """Print the ``--end-postures`` figures (see the module)."""
    measures: list[tuple[float, float, float]] = []
    pipeline.cleared_posture = measured_clearing(measures)
    run(composed_config(["+experiment=predictive", "plots=false", "scene=shelf", "target=[50,-30,15]"]))
    cleared, seconds = 0, []
    for scene, target in END_POSTURE_TARGETS:
        overrides = [
            "+experiment=predictive",
            "plots=false",
            f"scene={scene}",
            f"target=[{target[0]},{target[1]},{target[2]}]",
        ]
        config = composed_config(overrides)
        blind = composed_config([*overrides, "objective.clearance.weight=0"])  # the scene drawn, not avoided
        plugins = build_plugins(blind)
        geometry = ClearanceGeometry.of_model(plugins.model, config.get("obstacles"))
        predicted = geometry.contacts(build_problem(blind, plugins)[0].context.q_final[None]).distance.min()
        head = f"scene={scene:<5} target {str(list(target)):<14} predicted {predicted:7.3f} cm ->"
        measures.clear()
        try:
            result = run(config)
        except UserError as error:
            print(f"{head} no clear end posture: {error}")
            continue
        times = [build_problem(config, build_plugins(config))[2] for _ in range(repeats)]
        end = geometry.contacts(result.problem.context.q_final[None]).distance.min()
        metrics = compute_metrics(result, dense_trajectory(result))
        worst = min(metrics["clearance_scene_cm"], metrics["clearance_body_cm"])
        measure = "measure -"
        if measures:
            measure = f"cleared from {measures[0][0]:.3f} cm, measure {measures[0][1]:.3f} -> {measures[0][2]:.3f}"
        cleared += end >= 0.0
        seconds.append(min(times))
        print(
            f"{head} {'clear' if end >= 0.0 else 'OVERLAPS'} {end:7.3f} cm, {measure}, posture {1000 * min(times):7.1f} "
            f"ms; motion {'ok ' if result.result.success else 'NOT'} 10x grid {worst:7.3f} cm "
            f"({'no collision' if metrics['collision_free'] else 'COLLISION'}), criteria {metrics['criteria_met']}/"
            f"{metrics['criteria_checked']}"
        )
    print(
        f"clear end postures: {cleared} of {len(END_POSTURE_TARGETS)} targets; posture time {1000 * min(seconds):.0f} "
        f"to {1000 * max(seconds):.0f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--shelf", action="store_true")
    parser.add_argument("--end-postures", action="store_true")
    args = parser.parse_args()
    if args.end_postures:
        end_postures(args.repeats)
        return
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
