"""The reach envelope's table and its reach zones: three orthogonal slices through the shoulder.

:func:`write_envelope` writes ``envelope.csv`` (one row per target of the grid, each
target once, in the grid's order) and ``envelope_slices.png``: the grid planes nearest
to the shoulder centre across x (the y-z plane), y (x-z) and z (x-y), each target's
cell coloured by its discomfort where it is reachable and grey where it is not, the
reach boundary drawn as a line. Both read the summary's columns as arrays (no per-row
Python loop), so a table of 100,000 targets is written and drawn in seconds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from motionpred.framework.results.files import write_csv

ENVELOPE_FILE = "envelope.csv"
SLICES_FILE = "envelope_slices.png"
AXES = ("x", "y", "z")
#: The table's columns, in order, where the summary has them.
COLUMNS = (
    "job",
    "target_x",
    "target_y",
    "target_z",
    "status",
    "reachable",
    "distance_cm",
    "displacement",
    "discomfort",
    "effort",
    "peak_torque_ratio",
    "message",
)


def envelope_table(summary: pd.DataFrame) -> pd.DataFrame:
    """The envelope's table from a batch summary (one row per target, ordered by ``job``).

    A motion batch's rows have no ``reachable`` column: a target is reachable there where its
    motion was solved (status ``success``), and ``distance_cm`` is the motion's largest distance
    to the path (``max_distance_cm``).
    """
    table = summary.sort_values("job").reset_index(drop=True)
    if "reachable" not in table.columns:
        table = table.assign(reachable=table["status"].eq("success"))
        if "max_distance_cm" in table.columns:
            table = table.assign(distance_cm=table["max_distance_cm"])
    table["reachable"] = table["reachable"].fillna(False).astype(bool)
    return table[[column for column in COLUMNS if column in table.columns]]


def write_envelope(directory: Path, summary: pd.DataFrame, centre: Sequence[float], title: str = "") -> list[Path]:
    """Write ``envelope.csv`` and ``envelope_slices.png`` into ``directory``; returns their paths.

    Parameters
    ----------
    summary : DataFrame
        A batch summary with ``job``, ``target_x/y/z`` (cm), ``status`` and, for a posture envelope,
        ``reachable`` and ``discomfort``.
    centre : sequence of 3 float
        The shoulder centre (cm): the slices are the grid planes nearest to it.
    title : str
        The figure's title (e.g. the model and the mode).
    """
    directory = Path(directory)
    table = envelope_table(summary)
    write_csv(directory / ENVELOPE_FILE, table)
    slices = directory / SLICES_FILE
    draw_slices(table, np.asarray(centre, dtype=float), slices, title)
    return [directory / ENVELOPE_FILE, slices]


def plane(
    table: pd.DataFrame, axis: int, centre: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """The grid plane across ``axis`` nearest to ``centre``: its two other axes' values and cells.

    Returns
    -------
    u, v : ndarray, shapes (U,), (V,)
        cm, the plane's axes (the other two axes in x, y, z order).
    reachable : ndarray, shape (V, U)
        1.0 reachable, 0.0 not, NaN where the grid has no target.
    discomfort : ndarray, shape (V, U)
        NaN where unreachable or without a value.
    value : float
        cm, the plane's coordinate along ``axis``.
    """
    points = table[[f"target_{name}" for name in AXES]].to_numpy(dtype=float)
    levels = np.unique(points[:, axis])
    value = float(levels[np.argmin(np.abs(levels - centre[axis]))])
    inside = np.isclose(points[:, axis], value, rtol=0.0, atol=1e-9)
    first, second = [other for other in range(3) if other != axis]
    u, column = np.unique(points[inside, first], return_inverse=True)
    v, row = np.unique(points[inside, second], return_inverse=True)
    reachable = np.full((v.size, u.size), np.nan)
    reachable[row, column] = table["reachable"].to_numpy()[inside].astype(float)
    values = np.full((v.size, u.size), np.nan)
    if "discomfort" in table.columns:
        scored = table["discomfort"].to_numpy(dtype=float)[inside]
        values[row, column] = np.where(reachable[row, column] > 0.5, scored, np.nan)
    return u, v, reachable, values, value


def draw_slices(table: pd.DataFrame, centre: np.ndarray, path: Path, title: str = "") -> None:
    """Three panels, the planes across x, y and z through ``centre``: discomfort where reachable, grey where not."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    panels = [plane(table, axis, centre) for axis in range(3)]
    scored = np.concatenate([values[np.isfinite(values)] for *_, values, _ in panels])
    positive = scored[scored > 0]
    norm = (
        LogNorm(vmin=positive.min(), vmax=positive.max()) if positive.size and positive.max() > positive.min() else None
    )
    figure, axes = plt.subplots(1, 3, figsize=(15, 5.2), constrained_layout=True)
    image = None
    for axis, (ax, (u, v, reachable, values, value)) in enumerate(zip(axes, panels)):
        others = [other for other in range(3) if other != axis]
        first, second = AXES[others[0]], AXES[others[1]]
        extent = _extent(u, v)
        ax.imshow(
            np.where(reachable == 0.0, 1.0, np.nan),
            origin="lower",
            extent=extent,
            cmap="Greys",
            vmin=0,
            vmax=5,
            aspect="equal",
            interpolation="nearest",
        )
        image = ax.imshow(
            values, origin="lower", extent=extent, cmap="viridis", norm=norm, aspect="equal", interpolation="nearest"
        )
        if u.size > 1 and v.size > 1 and np.nanmin(reachable) < 0.5 < np.nanmax(reachable):
            ax.contour(u, v, np.nan_to_num(reachable), levels=[0.5], colors="black", linewidths=1.0)
        ax.plot(centre[others[0]], centre[others[1]], "r+", markersize=12)
        share = np.nanmean(reachable) if np.isfinite(reachable).any() else 0.0
        ax.set_title(f"{AXES[axis]} = {value:.1f} cm: {100 * share:.0f} % reachable")
        ax.set_xlabel(f"{first} (cm)")
        ax.set_ylabel(f"{second} (cm)")
    if image is not None and np.isfinite(scored).any():
        figure.colorbar(
            image, ax=list(axes), shrink=0.8, label="discomfort at the predicted posture (grey: out of reach)"
        )
    figure.suptitle(title or "Reach zones through the shoulder centre (+)")
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _extent(u: np.ndarray, v: np.ndarray) -> tuple[float, float, float, float]:
    """imshow's extent: each cell centred on its grid point."""
    du = (u[-1] - u[0]) / (u.size - 1) if u.size > 1 else 1.0
    dv = (v[-1] - v[0]) / (v.size - 1) if v.size > 1 else 1.0
    return (u[0] - du / 2, u[-1] + du / 2, v[0] - dv / 2, v[-1] + dv / 2)
