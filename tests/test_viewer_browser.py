"""The viewer page in a real headless browser: Chromium from the system's packages driven by Playwright.

Skips where the ``playwright`` package or a ``chromium`` executable is missing (CI installs both:
``.ci/run``). Every request that is not for a local file is aborted and recorded; the page must make none.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report import viewer
from motionpred.framework.testing import composed_config
from PIL import Image, ImageChops

CHROMIUM = next((shutil.which(name) for name in ("chromium", "chromium-browser") if shutil.which(name)), None)
sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed (extra: test)")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium executable on PATH (apt-get install -y chromium)"),
]
ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"


def santos21_job(target_shift: float = 0.0) -> dict:
    """santos21 from its neutral posture to one reaching forward, minimum-jerk in 1 s, with obstacles and a load."""
    model = REGISTRY.create("model", composed_config([])["model"])
    tau = np.linspace(0.0, 1.0, 201)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = 30 * tau**2 - 60 * tau**3 + 30 * tau**4
    reach = np.zeros(model.dof)
    reach[14:18] = np.radians([-60.0, -60.0, 20.0, -40.0 + target_shift])
    start = model.neutral
    q = start + s[:, None] * (reach - start)
    dq = ds[:, None] * (reach - start)
    hand = model.fk(q)
    obstacles = {
        "spheres": [{"center": [35.0, -10.0, 20.0], "radius": 6.0}],
        "boxes": [{"center": [45.0, -30.0, -20.0], "size": [30.0, 40.0, 4.0]}],
        "capsules": [{"a": [55.0, 10.0, -20.0], "b": [55.0, 10.0, 30.0], "radius": 3.0}],
        "half_spaces": [{"normal": [0.0, 0.0, 1.0], "offset": -60.0}],
    }
    return viewer.viewer_job(
        model, tau, q, dq, hand, hand[-1], obstacles=obstacles, load={"mass_kg": 2.0}, title="santos21 reach"
    )


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield launched
        launched.close()


def open_page(browser, path: Path):
    """The page at ``path`` with every non-file request aborted; returns it and the lists of requests and errors."""
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    outside: list[str] = []
    errors: list[str] = []

    def refuse(route) -> None:
        outside.append(route.request.url)
        route.abort()

    page.route(lambda url: not url.startswith("file:"), refuse)
    page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(path.as_uri())
    page.wait_for_load_state("load")
    return page, outside, errors


def view_image(page, path: Path) -> Image.Image:
    page.locator("#view").screenshot(path=str(path))
    return Image.open(path).convert("RGB")


def keep(path: Path) -> None:
    if os.environ.get("MOTIONPRED_ARTIFACTS"):
        ARTIFACTS.mkdir(exist_ok=True)
        shutil.copy(path, ARTIFACTS / path.name)


def test_viewer_loads_offline_and_the_slider_moves_the_body(browser, tmp_path) -> None:
    path = viewer.write_viewer(tmp_path / "viewer.html", [santos21_job()])
    page, outside, errors = open_page(browser, path)
    assert page.locator("#title").inner_text() == "santos21 reach"
    assert page.locator("#clock").inner_text() == "t = 0.00 s"
    start = view_image(page, tmp_path / "viewer-start.png")
    page.locator("#time").fill("0.5")
    assert page.locator("#clock").inner_text() == "t = 0.50 s"
    middle = view_image(page, tmp_path / "viewer-middle.png")
    assert ImageChops.difference(start, middle).getbbox() is not None
    # the curves follow the slider too: the cursor moves on the hand-speed chart
    speed_start = page.locator("#speed").screenshot()
    page.locator("#time").fill("0.8")
    assert page.locator("#speed").screenshot() != speed_start
    # the view buttons turn the camera
    before = view_image(page, tmp_path / "viewer-3d.png")
    page.get_by_role("button", name="Top").click()
    assert ImageChops.difference(before, view_image(page, tmp_path / "viewer-top.png")).getbbox() is not None
    page.get_by_role("button", name="3-D").click()
    page.locator("#time").fill("0.5")
    page.screenshot(path=str(tmp_path / "viewer.png"), full_page=True)
    keep(tmp_path / "viewer.png")
    # play runs the clock on from the end back through the motion
    page.get_by_role("button", name="Play").click()
    page.wait_for_function("document.getElementById('clock').textContent !== 't = 0.50 s'")
    page.get_by_role("button", name="Pause").click()
    assert outside == [] and errors == []


def test_sweep_viewer_switches_between_jobs(browser, tmp_path) -> None:
    jobs = [{**santos21_job(), "name": "0: target=a"}, {**santos21_job(40.0), "name": "1: target=b"}]
    path = viewer.write_viewer(tmp_path / "viewer.html", jobs)
    page, outside, errors = open_page(browser, path)
    assert page.locator("#jobbar").is_visible()
    page.locator("#time").fill("1")
    first = view_image(page, tmp_path / "job0.png")
    page.locator("#job").select_option("1")
    assert page.locator("#title").inner_text() == "santos21 reach (1: target=b)"
    assert ImageChops.difference(first, view_image(page, tmp_path / "job1.png")).getbbox() is not None
    assert outside == [] and errors == []


def colour_pixels(image: Image.Image, hex_colour: str) -> int:
    """How many pixels of ``image`` have exactly the colour ``hex_colour`` (#rrggbb)."""
    wanted = tuple(int(hex_colour[k : k + 2], 16) for k in (1, 3, 5))
    return sum(count for count, colour in image.getcolors(1 << 20) if colour == wanted)


def test_sweep_viewer_overlays_jobs_in_their_own_colours(browser, tmp_path) -> None:
    jobs = [{**santos21_job(), "name": "0: target=a"}, {**santos21_job(40.0), "name": "1: target=b"}]
    page, outside, errors = open_page(browser, viewer.write_viewer(tmp_path / "viewer.html", jobs))
    page.locator("#time").fill("1")
    alone = view_image(page, tmp_path / "alone.png")
    page.locator("#overlaybox summary").click()
    page.locator('#overlays input[value="1"]').check()
    assert page.locator("#overlaycount").inner_text() == "2 jobs drawn"
    both = view_image(page, tmp_path / "overlay.png")
    keep(tmp_path / "overlay.png")
    # the selected job in the first job colour, the ticked one in the second; neither colour drawn for one job
    for colour in ("#1f77b4", "#d62728"):
        assert colour_pixels(alone, colour) == 0 and colour_pixels(both, colour) > 200
    legend = page.locator("#legend").inner_text()
    assert "0: target=a" in legend and "1: target=b" in legend
    # the hand-speed chart draws both jobs' curves in their colours
    assert colour_pixels(Image.open(io.BytesIO(page.locator("#speed").screenshot())).convert("RGB"), "#d62728") > 50
    page.locator('#overlays input[value="1"]').uncheck()
    assert ImageChops.difference(alone, view_image(page, tmp_path / "alone-again.png")).getbbox() is None
    assert outside == [] and errors == []


def test_sweep_report_embeds_the_viewer_and_switches_jobs_in_it(browser, tmp_path) -> None:
    import pandas as pd
    from motionpred.framework.report.report import write_report

    for number, shift in enumerate((0.0, 40.0)):
        folder = tmp_path / str(number)
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "overrides.yaml").write_text(f"- experiment=reach_{number}\n")
        viewer.write_viewer(folder / "viewer.html", [santos21_job(shift)])
    summary = pd.DataFrame({"job": [0, 1], "status": ["success", "success"], "folder": ["0", "1"]})
    page, outside, errors = open_page(browser, write_report(tmp_path, summary))
    frame = page.frame_locator("#viewer")
    assert frame.locator("#title").inner_text() == "santos21 reach (0: experiment=reach_0)"
    frame.locator("#time").fill("1")
    first = Image.open(io.BytesIO(frame.locator("#view").screenshot())).convert("RGB")
    frame.locator("#job").select_option("1")
    assert frame.locator("#title").inner_text() == "santos21 reach (1: experiment=reach_1)"
    second = Image.open(io.BytesIO(frame.locator("#view").screenshot())).convert("RGB")
    assert ImageChops.difference(first, second).getbbox() is not None
    page.locator("#viewer").scroll_into_view_if_needed()
    page.screenshot(path=str(tmp_path / "report-viewer.png"))
    keep(tmp_path / "report-viewer.png")
    assert outside == [] and errors == []
