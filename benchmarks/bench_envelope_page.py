"""The size and build time of ``envelope.html`` (the reach envelope's isosurface page) by grid.

Lays a synthetic envelope on santos21's default envelope box (the reach sphere's bounding box:
the shoulder centre at the neutral posture plus or minus the arm length): a target is reachable
within 0.9 arm lengths of the shoulder centre. Prints, per grid, the targets, the mesh's vertices
and triangles, the page's size in kB and the time to build and write it (no solving).

    python benchmarks/bench_envelope_page.py                          # 10x10x10, 22x22x21, 46x46x47
    python benchmarks/bench_envelope_page.py --counts 22,22,21
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.envelope_plots import envelope_table
from motionpred.framework.report.envelope_viewer import reach_field, reach_surface, write_envelope_page
from motionpred.framework.testing import composed_config


def reach_ball(model, counts: tuple[int, int, int]) -> pd.DataFrame:
    """A summary on the default envelope box, reachable within 0.9 arm lengths of the shoulder centre."""
    centre, radius = shoulder_centre(model, model.neutral), arm_length(model)
    axes = [np.linspace(c - radius, c + radius, n) for c, n in zip(centre, counts)]
    points = np.stack([grid.ravel() for grid in np.meshgrid(*axes, indexing="ij")], axis=1)
    reachable = np.linalg.norm(points - centre, axis=1) < 0.9 * radius
    return pd.DataFrame(
        {"job": np.arange(len(points)), "target_x": points[:, 0], "target_y": points[:, 1], "target_z": points[:, 2]}
    ).assign(status="success", reachable=reachable)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", action="append", help="points along x,y,z (repeatable)")
    arguments = parser.parse_args()
    grids = [
        tuple(int(n) for n in text.split(",")) for text in arguments.counts or ["10,10,10", "22,22,21", "46,46,47"]
    ]
    model = REGISTRY.create("model", composed_config([])["model"])
    with tempfile.TemporaryDirectory() as folder:
        for counts in grids:
            summary = reach_ball(model, counts)
            began = time.perf_counter()
            path = write_envelope_page(Path(folder), summary, model, "synthetic reach ball")
            seconds = time.perf_counter() - began
            size = path.stat().st_size
            mesh_vertices, faces = reach_surface(*reach_field(envelope_table(summary)))
            print(
                f"{'x'.join(map(str, counts))}: {len(summary)} targets, {len(mesh_vertices)} vertices, "
                f"{len(faces)} triangles, envelope.html {size / 1000:.0f} kB, built in {seconds:.2f} s"
            )


if __name__ == "__main__":
    main()
