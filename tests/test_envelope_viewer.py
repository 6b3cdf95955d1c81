"""``envelope.html``: the reach boundary of a synthetic envelope (a ball of reachable targets) as an isosurface.

The mesh is checked against the ball's radius, the page's data against the mesh and the body,
and the batch's report writes the page. The page in a browser: tests/test_envelope_viewer_browser.py.
"""

from __future__ import annotations

import json
import logging
import re

import numpy as np
import pandas as pd
import pytest
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report import envelope_viewer
from motionpred.framework.report.envelope_plots import envelope_table
from motionpred.framework.testing import composed_config

pytest.importorskip("skimage.measure", reason="scikit-image is not installed (extra: envelope)")

CENTRE = np.array([-0.1, -18.4, 29.8])
RADIUS = 50.0


def ball_summary(counts: tuple[int, int, int], radius: float = RADIUS, centre: np.ndarray = CENTRE) -> pd.DataFrame:
    """A batch summary on a grid over the ball's bounding box (plus 10 %): reachable within ``radius`` of ``centre``."""
    axes = [np.linspace(c - 1.1 * radius, c + 1.1 * radius, n) for c, n in zip(centre, counts)]
    x, y, z = (grid.ravel() for grid in np.meshgrid(*axes, indexing="ij"))
    inside = np.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2) < radius
    summary = pd.DataFrame(
        {
            "job": np.arange(x.size),
            "target_x": x,
            "target_y": y,
            "target_z": z,
            "status": "success",
            "reachable": inside,
        }
    )
    return summary.sample(frac=1.0, random_state=0)


def test_the_field_lays_each_target_on_its_grid_point():
    summary = ball_summary((4, 5, 6))
    axes, field = envelope_viewer.reach_field(envelope_table(summary))
    assert [axis.size for axis in axes] == [4, 5, 6]
    np.testing.assert_allclose(axes[1], np.linspace(CENTRE[1] - 55.0, CENTRE[1] + 55.0, 5))
    row = summary.iloc[7]
    point = [int(np.argmin(np.abs(axes[k] - row[f"target_{name}"]))) for k, name in enumerate("xyz")]
    assert field[tuple(point)] == float(row["reachable"])
    assert field.sum() == summary["reachable"].sum()


@pytest.mark.parametrize("counts", [(10, 10, 10), (22, 22, 21)])
def test_the_surface_lies_within_half_a_cell_of_the_ball(counts):
    axes, field = envelope_viewer.reach_field(envelope_table(ball_summary(counts)))
    vertices, faces = envelope_viewer.reach_surface(axes, field)
    cell = np.array([axis[1] - axis[0] for axis in axes])
    distance = np.linalg.norm(vertices - CENTRE, axis=1)
    assert faces.shape[1] == 3 and len(faces) > 100
    # a vertex halfway along a grid edge from a target inside (r < R) to one outside (r > R): |r - R| < cell / 2
    assert np.all(np.abs(distance - RADIUS) < cell.max() / 2)
    assert abs(distance.mean() - RADIUS) < cell.max() / 4
    # closed: every edge is shared by exactly two triangles
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert np.all(uses == 2)


def test_a_reachable_box_corner_closes_at_the_grid_boundary():
    summary = ball_summary((6, 6, 6))
    summary["reachable"] = True
    axes, field = envelope_viewer.reach_field(envelope_table(summary))
    vertices, _ = envelope_viewer.reach_surface(axes, field)
    low, high = np.array([axis[0] for axis in axes]), np.array([axis[-1] for axis in axes])
    cell = np.array([axis[1] - axis[0] for axis in axes])
    # the padding's unreachable layer puts the surface half a cell outside the box's faces
    np.testing.assert_allclose(vertices.min(axis=0), low - cell / 2)
    np.testing.assert_allclose(vertices.max(axis=0), high + cell / 2)


def test_no_reachable_target_gives_an_empty_mesh(tmp_path):
    summary = ball_summary((5, 5, 5))
    summary["reachable"] = False
    path = envelope_viewer.write_envelope_page(tmp_path, summary)
    data = page_json(path.read_text(encoding="utf-8"))
    assert data["vertices"] == [] and data["faces"] == [] and data["reachable"] == 0


def page_json(text: str) -> dict:
    match = re.search(r'<script type="application/json" id="envelope-data">(.*?)</script>', text, re.S)
    assert match is not None
    return json.loads(match.group(1).replace("<\\/", "</"))


def test_the_page_holds_the_rounded_mesh_and_the_neutral_body(tmp_path):
    model = REGISTRY.create("model", composed_config([])["model"])
    summary = ball_summary((10, 10, 10))
    path = envelope_viewer.write_envelope_page(tmp_path, summary, model, title="ball")
    assert path == tmp_path / envelope_viewer.PAGE_FILE
    data = page_json(path.read_text(encoding="utf-8"))
    axes, field = envelope_viewer.reach_field(envelope_table(summary))
    vertices, faces = envelope_viewer.reach_surface(axes, field)
    stored = np.asarray(data["vertices"]).reshape(-1, 3) * data["step_cm"]
    assert np.abs(stored - vertices).max() <= 0.05 + 1e-9
    np.testing.assert_array_equal(np.asarray(data["faces"]).reshape(-1, 3), faces)
    assert data["title"] == "ball" and data["counts"] == [10, 10, 10]
    assert data["targets"] == 1000 and data["reachable"] == int(summary["reachable"].sum())
    # the body at the neutral posture: its hand point is the model's hand there
    hand = np.asarray(data["body"]["points"][model.dof + 1])
    np.testing.assert_allclose(hand, model.fk(model.neutral[None, :])[0], atol=0.05)


def test_without_scikit_image_the_page_is_skipped_with_one_line(tmp_path, monkeypatch, caplog):
    import builtins

    real_import = builtins.__import__

    def refuse(name, *args, **kwargs):
        if name.startswith("skimage"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", refuse)
    with caplog.at_level(logging.WARNING):
        assert envelope_viewer.write_envelope_page(tmp_path, ball_summary((4, 4, 4))) is None
    assert len(caplog.records) == 1 and "scikit-image" in caplog.records[0].getMessage()
    assert not (tmp_path / envelope_viewer.PAGE_FILE).exists()


def test_the_envelope_batch_writes_the_page_beside_the_slices(tmp_path):
    from motionpred.framework.run.batch.driver import write_batch

    model = REGISTRY.create("model", composed_config([])["model"])
    envelope = {"mode": "posture", "model": model.label, "centre": CENTRE.tolist()}
    report = write_batch(tmp_path, ball_summary((6, 6, 6)), {"targets": 216}, envelope=envelope, model=model)
    assert report == tmp_path / "envelope_slices.png"
    data = page_json((tmp_path / envelope_viewer.PAGE_FILE).read_text(encoding="utf-8"))
    assert data["title"] == f"Reach envelope of {model.label} (posture mode)"
    assert data["targets"] == 216 and len(data["body"]["points"]) > model.dof + 1 and data["faces"]


def test_an_uneven_grid_puts_each_vertex_halfway_between_its_targets():
    # reachable where x <= 3 on x = 0, 1, 3, 7: the boundary's vertices halfway between 3 and 7
    x, y, z = (grid.ravel() for grid in np.meshgrid([0.0, 1.0, 3.0, 7.0], [0.0, 2.0], [0.0], indexing="ij"))
    table = pd.DataFrame({"job": np.arange(x.size), "target_x": x, "target_y": y, "target_z": z, "reachable": x <= 3})
    vertices, _ = envelope_viewer.reach_surface(*envelope_viewer.reach_field(table))
    # the padding lies a step past the ends (x = -1 and 11, y = -2 and 4, z = -1 and 1: 1 cm on an axis of one point);
    # the other vertices lie on the grid's own coordinates
    np.testing.assert_allclose(sorted(set(vertices[:, 0])), [-0.5, 0.0, 1.0, 3.0, 5.0])
    np.testing.assert_allclose(sorted(set(vertices[:, 1])), [-1.0, 0.0, 2.0, 3.0])
    np.testing.assert_allclose(sorted(set(vertices[:, 2])), [-0.5, 0.0, 0.5])
