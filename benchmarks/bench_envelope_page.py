"""The size and build time of ``envelope.html`` (the reach envelope's isosurface page) by grid.

Lays a synthetic envelope on santos21's default envelope box (the reach sphere's bounding box:
the shoulder centre at the neutral posture plus or minus the arm length): a target is reachable
within 0.9 arm lengths of the shoulder centre. Prints, per grid, the targets, the mesh's vertices
and triangles, the page's size in kB and the time to build and write it (no solving); with
``--draw`` also the time headless Chromium (Playwright, the system's ``chromium``) takes to draw
the view once (the median of 7 redraws, as when the page is dragged).

    python benchmarks/bench_envelope_page.py                          # 10x10x10, 22x22x21, 46x46x47
    python benchmarks/bench_envelope_page.py --counts 22,22,21 --draw
"""

from __future__ import annotations

import argparse
import shutil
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


def draw_milliseconds(pages: list[Path]) -> list[float]:
    """Per page, the median time (ms) of 7 redraws of its view in headless Chromium."""
    from playwright.sync_api import sync_playwright

    timing = "() => { const t = []; for (let k = 0; k < 7; k++) { const s = performance.now(); drawView(); t.push(performance.now() - s); } return t.sort((a, b) => a - b)[3]; }"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=shutil.which("chromium"), args=["--no-sandbox"])
        page = browser.new_page()
        times = []
        for path in pages:
            page.goto(path.as_uri())
            page.wait_for_load_state("load")
            times.append(float(page.evaluate(timing)))
        browser.close()
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", action="append", help="points along x,y,z (repeatable)")
    parser.add_argument("--draw", action="store_true", help="also time the drawing in headless Chromium")
    arguments = parser.parse_args()
    grids = [
        tuple(int(n) for n in text.split(",")) for text in arguments.counts or ["10,10,10", "22,22,21", "46,46,47"]
    ]
    model = REGISTRY.create("model", composed_config([])["model"])
    with tempfile.TemporaryDirectory() as folder:
        lines, pages = [], []
        for counts in grids:
            summary = reach_ball(model, counts)
            began = time.perf_counter()
            path = write_envelope_page(Path(folder) / "x".join(map(str, counts)), summary, model, "reach ball")
            seconds = time.perf_counter() - began
            mesh_vertices, faces = reach_surface(*reach_field(envelope_table(summary)))
            pages.append(path)
            lines.append(
                f"{'x'.join(map(str, counts))}: {len(summary)} targets, {len(mesh_vertices)} vertices, "
                f"{len(faces)} triangles, envelope.html {path.stat().st_size / 1000:.0f} kB, built in {seconds:.2f} s"
            )
        drawn = draw_milliseconds(pages) if arguments.draw else [None] * len(pages)
        for line, milliseconds in zip(lines, drawn):
            print(line + (f", drawn in {milliseconds:.0f} ms" if milliseconds is not None else ""))


if __name__ == "__main__":
    main()
