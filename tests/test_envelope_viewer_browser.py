"""``envelope.html`` in a real headless browser, with the viewer tests' Chromium, fixture and helpers.

Skips where scikit-image, the ``playwright`` package or a ``chromium`` executable is missing
(as tests/test_viewer_browser.py does). Every request that is not for a local file is aborted
and recorded; the page must make none.
"""

from __future__ import annotations

import pytest
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report import envelope_viewer
from motionpred.framework.testing import composed_config
from PIL import ImageChops
from test_envelope_viewer import ball_summary
from test_viewer_browser import CHROMIUM, browser, keep, open_page, view_image  # noqa: F401 (browser: a fixture)

pytest.importorskip("skimage.measure", reason="scikit-image is not installed (extra: envelope)")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium executable on PATH (apt-get install -y chromium)"),
]


def test_the_page_loads_offline_and_the_view_buttons_turn_the_surface(browser, tmp_path):  # noqa: F811
    model = REGISTRY.create("model", composed_config([])["model"])
    path = envelope_viewer.write_envelope_page(tmp_path, ball_summary((10, 10, 10)), model, title="ball envelope")
    page, outside, errors = open_page(browser, path)
    assert page.locator("#title").inner_text() == "ball envelope"
    assert "targets reachable on a 10 x 10 x 10 grid" in page.locator("#facts").inner_text()
    orbit = view_image(page, tmp_path / "envelope-3d.png")
    # the surface is drawn: many pixels of its blue (blue well above red and green)
    blue = sum(n for n, (r, g, b) in orbit.getcolors(1 << 20) if b > r + 40 and b > g + 10)
    assert blue > 20000
    page.get_by_role("button", name="Top").click()
    top = view_image(page, tmp_path / "envelope-top.png")
    assert ImageChops.difference(orbit, top).getbbox() is not None
    page.get_by_role("button", name="Front").click()
    assert ImageChops.difference(top, view_image(page, tmp_path / "envelope-front.png")).getbbox() is not None
    page.get_by_role("button", name="3-D").click()
    assert ImageChops.difference(orbit, view_image(page, tmp_path / "envelope-3d-again.png")).getbbox() is None
    page.screenshot(path=str(tmp_path / "envelope.png"), full_page=True)
    keep(tmp_path / "envelope.png")
    assert outside == [] and errors == []
