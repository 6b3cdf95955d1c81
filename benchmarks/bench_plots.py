"""What each output of ``plots=true`` costs: every figure (PNG and SVG apart), the GIF and viewer.html.

Solves the seed's example once (``OVERRIDES`` change it), then draws and writes each output
``--repeats`` times into a temporary folder and prints the median wall time (s) and the size of
each file, and the solve time for comparison. The load of the machine moves the absolute times;
compare the lines of one run.

Usage::

    python benchmarks/bench_plots.py [--repeats 3] [OVERRIDES ...]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from motionpred.framework.report import motion_plots
from motionpred.framework.report.animation import FRAMES, write_animation
from motionpred.framework.report.drawing import overlay_figure, posture_figure, save_figure
from motionpred.framework.report.viewer import viewer_job, write_viewer
from motionpred.framework.results.atomic import write_atomic
from motionpred.framework.results.metrics import dense_trajectory
from motionpred.framework.run.pipeline import run
from motionpred.framework.testing import composed_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    began = time.perf_counter()
    solved = run(composed_config(args.overrides))
    print(f"solve (with posture prediction): {time.perf_counter() - began:.2f} s")
    dense = dense_trajectory(solved)
    model = solved.problem.model
    seconds = dense.times
    postures = motion_plots.snapshot_postures(solved)
    frame_times = np.linspace(0.0, 1.0, FRAMES)
    figures = {
        "joints": lambda: motion_plots.joint_figure(model, seconds, dense.q[0]),
        "velocities": lambda: motion_plots.velocity_figure(model, seconds, dense.q[0], dense.q[1]),
        "snapshots": lambda: posture_figure(model, postures, target=solved.target, path=dense.path),
        "overlay": lambda: overlay_figure(model, postures, target=solved.target, path=dense.path),
        "path": lambda: motion_plots.path_figure(solved, dense),
    }
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        rows = []
        for name, make in figures.items():
            for kind in ("png", "svg"):

                def write(make=make, kind=kind, name=name) -> Path:
                    fig = make()
                    path = out / f"{name}.{kind}"
                    if kind == "png":
                        return save_figure(fig, path)
                    write_atomic(path, lambda stream: fig.savefig(stream, format="svg"), mode="wb")
                    return path

                rows.append((f"{name}.{kind}", write))
        rows.append(
            (
                "motion.gif",
                lambda: write_animation(
                    out / "motion.gif",
                    model,
                    motion_plots.snapshot_postures(solved, frame_times),
                    frame_times,
                    target=solved.target,
                    hand_path=dense.path,
                ),
            )
        )
        rows.append(
            (
                "viewer.html",
                lambda: write_viewer(
                    out / "viewer.html",
                    [viewer_job(model, seconds, dense.q[0], dense.q[1], dense.path, solved.target)],
                ),
            )
        )
        total = 0.0
        for name, write in rows:
            times = []
            for _ in range(args.repeats):
                began = time.perf_counter()
                path = write()
                times.append(time.perf_counter() - began)
            median = statistics.median(times)
            total += median
            print(f"{name:18s} {median:6.2f} s  {path.stat().st_size / 1024:7.0f} kB")
        print(f"{'all outputs':18s} {total:6.2f} s (a figure's PNG and SVG each count its drawing)")


if __name__ == "__main__":
    main()
