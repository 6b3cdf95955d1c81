"""Criteria of a human-like reach: each realism metric against its value in the motor-control literature.

A criterion names one metric of ``result.json`` (:mod:`motionpred.framework.results.metrics`),
the value people show, the tolerance within which a run passes and its source; some apply only
within a range of reach ratios (the trunk is still within arm's length, a joint may need its
limit at the edge of the reachable space). ``docs/realism.md`` lists them with their reasons.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np


@dataclass(frozen=True)
class Criterion:
    """One literature criterion on a metric.

    Attributes
    ----------
    name : str
        Short name; the run's pass/fail goes under ``criterion_<name>``.
    metric : str
        The metric of ``result.json`` it checks.
    reference : float
        The value people (or the model the literature fits) show, unit of the metric.
    low, high : float
        The tolerance: the run passes where ``low <= value <= high``.
    per_duration : bool
        Whether the metric is in seconds and the bounds a share of the movement's duration.
    max_reach_ratio : float
        It applies to targets up to this reach ratio (``inf``: to every target).
    source : str
        Where the reference value comes from.
    """

    name: str
    metric: str
    reference: float
    low: float
    high: float
    source: str
    per_duration: bool = False
    max_reach_ratio: float = np.inf


#: The criteria, in the order of docs/realism.md.
CRITERIA: tuple[Criterion, ...] = (
    Criterion("straightness", "hand_path_straightness", 0.0, 0.0, 0.10, "Morasso 1981; Atkeson & Hollerbach 1985"),
    Criterion("speed_ratio", "hand_speed_peak_ratio", 1.875, 1.6, 2.1, "Flash & Hogan 1985; Nagasaki 1989"),
    Criterion("speed_peak_time", "hand_speed_peak_fraction", 0.5, 0.4, 0.6, "Flash & Hogan 1985; Nagasaki 1989"),
    Criterion(
        "shoulder_elbow_sync",
        "peak_time_spread_shoulder_elbow_s",
        0.0,
        0.0,
        0.10,
        "Soechting & Lacquaniti 1981; Kaminski et al. 1995",
        per_duration=True,
    ),
    Criterion("single_peaks", "joints_multi_peaked", 0.0, 0.0, 0.0, "Soechting & Lacquaniti 1981"),
    Criterion("no_reversals", "reversals_arm", 0.0, 0.0, 0.0, "Soechting & Lacquaniti 1981"),
    Criterion(
        "trunk_still", "trunk_range_deg", 0.0, 0.0, 5.0, "Kaminski et al. 1995; Levin et al. 2002", max_reach_ratio=0.8
    ),
    Criterion("off_limits", "near_limit_seconds", 0.0, 0.0, 0.0, "Cruse et al. 1990", max_reach_ratio=1.0),
)


def criterion_met(criterion: Criterion, metrics: Mapping[str, Any]) -> bool | None:
    """Whether a run's metrics pass ``criterion``; None where it does not apply (reach ratio) or the metric
    is missing or not finite.

    Parameters
    ----------
    criterion : Criterion
    metrics : mapping
        The run's metrics: ``criterion.metric``, ``reach_ratio`` and, for a criterion per duration,
        ``duration_s`` (s).
    """
    value = metrics.get(criterion.metric)
    ratio = metrics.get("reach_ratio", 0.0)
    if value is None or not np.isfinite(value) or ratio > criterion.max_reach_ratio:
        return None
    if criterion.per_duration:
        value = value / metrics["duration_s"]
    return bool(criterion.low <= value <= criterion.high)


def criteria_metrics(metrics: Mapping[str, Any]) -> dict[str, bool | int | None]:
    """``criterion_<name>`` (True, False, or None where it does not apply) for each of :data:`CRITERIA`,
    then ``criteria_met`` (count of True) and ``criteria_checked`` (count of those that apply)."""
    passed = {f"criterion_{criterion.name}": criterion_met(criterion, metrics) for criterion in CRITERIA}
    return {
        **passed,
        "criteria_met": sum(value is True for value in passed.values()),
        "criteria_checked": sum(value is not None for value in passed.values()),
    }
