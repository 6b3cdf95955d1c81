"""Scene data a run may carry, checked: obstacles (which the arm avoids and the viewer draws) and a load at the hand.

Config fields (cm, N)::

    obstacles:
      spheres:     [{center: [x, y, z], radius: r}]
      boxes:       [{center: [x, y, z], size: [sx, sy, sz], rotation: 3x3 (optional, columns the box axes)}]
      capsules:    [{a: [x, y, z], b: [x, y, z], radius: r}]
      half_spaces: [{normal: [nx, ny, nz], offset: c}]    # the points x with normal . x <= c
    load: {mass_kg: m, force_n: [fx, fy, fz], label: text}  # mass_kg and/or force_n; label optional

A malformed entry (a wrong count of numbers, a radius or edge length not above 0, a zero normal, a
rotation whose columns are not orthonormal) raises a :class:`~motionpred.framework.errors.UserError`
naming the field. ``scene=table`` and ``scene=shelf`` (conf/scene/) set ``obstacles``; the arm avoids
them (docs/scene.md).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from motionpred.framework.errors import UserError

#: The obstacle kinds the page draws and the fields (with their lengths) each entry needs.
OBSTACLE_FIELDS: dict[str, dict[str, int]] = {
    "spheres": {"center": 3, "radius": 1},
    "boxes": {"center": 3, "size": 3},
    "capsules": {"a": 3, "b": 3, "radius": 1},
    "half_spaces": {"normal": 3, "offset": 1},
}


def scene_of(config: Mapping[str, Any]) -> tuple[dict[str, list[dict[str, Any]]], dict[str, Any] | None]:
    """The checked ``obstacles`` and ``load`` of a run's config (empty lists and None where absent)."""
    return checked_obstacles(config.get("obstacles")), checked_load(config.get("load"))


def checked_obstacles(obstacles: Mapping[str, Any] | None) -> dict[str, list[dict[str, Any]]]:
    """The obstacle lists, each entry checked against :data:`OBSTACLE_FIELDS`; a bad one raises a UserError."""
    checked: dict[str, list[dict[str, Any]]] = {kind: [] for kind in OBSTACLE_FIELDS}
    if obstacles is None:
        return checked
    if not isinstance(obstacles, Mapping):
        raise UserError(f"obstacles must map kinds ({', '.join(OBSTACLE_FIELDS)}) to lists; got {obstacles!r}")
    unknown = sorted(set(obstacles) - set(OBSTACLE_FIELDS))
    if unknown:
        raise UserError(f"obstacles: unknown kind {unknown[0]!r}; accepted: {', '.join(OBSTACLE_FIELDS)}")
    for kind, entries in obstacles.items():
        for number, entry in enumerate(entries or []):
            if not isinstance(entry, Mapping):
                fields = ", ".join(OBSTACLE_FIELDS[kind])
                raise UserError(f"obstacles.{kind}[{number}] must be a mapping with {fields}; got {entry!r}")
            item = {}
            for field, size in OBSTACLE_FIELDS[kind].items():
                item[field] = _numbers(f"obstacles.{kind}[{number}].{field}", entry.get(field), size)
            if kind == "boxes" and entry.get("rotation") is not None:
                rotation = _numbers(f"obstacles.boxes[{number}].rotation", np.ravel(entry["rotation"]).tolist(), 9)
                item["rotation"] = np.reshape(rotation, (3, 3)).tolist()
            _check_shape(f"obstacles.{kind}[{number}]", item)
            checked[kind].append(item)
    return checked


def _check_shape(where: str, item: Mapping[str, Any]) -> None:
    """A radius and edge lengths > 0, a normal not zero, a rotation with orthonormal columns (1e-6)."""
    if "radius" in item and item["radius"] <= 0:
        raise UserError(f"{where}.radius must be a number > 0 (cm); got {item['radius']!r}")
    if "size" in item and min(item["size"]) <= 0:
        raise UserError(f"{where}.size must be 3 numbers > 0 (cm); got {item['size']!r}")
    if "normal" in item and not np.any(item["normal"]):
        raise UserError(f"{where}.normal must not be zero; got {item['normal']!r}")
    rotation = item.get("rotation")
    if rotation is not None and not np.allclose(np.array(rotation).T @ np.array(rotation), np.eye(3), atol=1e-6):
        raise UserError(f"{where}.rotation must have orthonormal columns (the box's axes); got {rotation!r}")


def checked_load(load: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """A load at the hand with its label (e.g. ``"2 kg"``), or None where it carries nothing; a bad field raises a UserError."""
    if load is None:
        return None
    if not isinstance(load, Mapping):
        raise UserError(f"load must be a mapping with mass_kg and/or force_n; got {load!r}")
    mass = load.get("mass_kg")
    force = load.get("force_n")
    if not mass and force is None:
        return None
    checked: dict[str, Any] = {}
    words = []
    if mass is not None:
        checked["mass_kg"] = _numbers("load.mass_kg", mass, 1)
        words.append(f"{checked['mass_kg']:g} kg")
    if force is not None:
        checked["force_n"] = _numbers("load.force_n", force, 3)
        words.append(f"{np.linalg.norm(checked['force_n']):.3g} N")
    checked["label"] = str(load.get("label") or ", ".join(words))
    return checked


def _numbers(field: str, value: Any, size: int) -> Any:
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        array = np.empty(0)
    if array.size != size or not np.all(np.isfinite(array)):
        wanted = "a finite number" if size == 1 else f"{size} finite numbers"
        raise UserError(f"{field} must be {wanted}; got {value!r}")
    return float(array[0]) if size == 1 else array.tolist()
