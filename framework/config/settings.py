"""The run's top-level settings: one frozen dataclass, parsed once from the composed config.

:class:`Settings` declares every top-level field of ``conf/config.yaml`` with its type and default; it is the
single source of those defaults in the code (a test keeps ``conf/config.yaml`` equal to them) and of their
checks: :meth:`Settings.parse` validates a composed config and returns the settings every module reads.
The plugin groups (``model``, ``objective``, ...) are not fields here: each plugin declares its own fields
by its constructor (:mod:`motionpred.framework.plugin_fields`), and the groups are the registry's
kinds (:data:`motionpred.framework.registry.KINDS`), so a new plugin or group needs no edit of this module;
the ``strategy`` node has its own schema
(:class:`motionpred.framework.solve_strategy.StrategySettings`).

To add a top-level field: add it to ``conf/config.yaml`` (with its comment, which ``motionpred --help`` shows),
add the field with the same default to :class:`Settings`, and check its value in :meth:`Settings.parse`;
a config file from outside the project may then set it (:mod:`motionpred.framework.config.allowlist`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from motionpred.framework.checks import one_of, positive, positive_integer, vector3
from motionpred.framework.config.limits import MAX_N_TIME, MAX_POSITION_CM, MAX_THREADS
from motionpred.framework.dynamics.load import Load, load_from_config
from motionpred.framework.errors import UserError
from motionpred.framework.export.writers import checked_formats

#: What the final posture's weighted displacement counts from (field ``final_posture_reference``).
FINAL_POSTURE_REFERENCES = ("neutral", "initial")
#: The static effort's weight in the end-posture prediction of a run with dynamics where ``posture_effort`` is
#: null (docs/dynamics.md: at 10 kg it lowers the end posture's static effort, the seed's run builds no dynamics).
DEFAULT_POSTURE_EFFORT = 3.0


@dataclass(frozen=True)
class Settings:
    """The top-level fields of a run's config (``conf/config.yaml``), checked.

    Attributes
    ----------
    target : tuple of 3 float
        cm, base frame: the hand path's end.
    start : tuple of 3 float or None
        cm; the hand's start point, only with ``initial_posture=predict``.
    initial_posture : str or list of float
        ``zeros``, ``neutral``, ``predict`` or n joint values (deg; cm for prismatic joints), checked
        against the model when it is built.
    final_posture_reference : str
        ``neutral`` or ``initial``.
    posture_weights : mapping or str or None
        Weights by body part of the predicted postures (checked by
        :func:`motionpred.framework.part_weights.checked_part_weights`).
    posture_effort : float or None
        Weight (>= 0, dimensionless) of the static effort ``sum_i (tau_i / S_i)^2`` in the final posture's
        prediction (:mod:`motionpred.framework.run.static_effort`); None: :data:`DEFAULT_POSTURE_EFFORT`
        where the run carries dynamics, else none; 0: the displacement alone.
    posture_straightness : float
        Weight (>= 0, dimensionless) of the hand's bow from the start-target line along the joint-space line
        from the initial to the final posture, in the final posture's prediction
        (:mod:`motionpred.framework.run.line_straightness`); 0: none (the seed's).
    n_time : int
        Instants on the path, 2 to :data:`~motionpred.framework.config.limits.MAX_N_TIME`.
    eps : float
        cm^2: the hand's squared distance to the path allowed at every instant.
    duration : float
        s: the movement's duration.
    reversal_threshold : float
        deg: the swing that makes a joint's direction reversal count.
    limit_margin : float
        Share of a joint's range, in (0, 0.5), within which it counts as near its limit.
    threads : int
        BLAS and OpenMP threads per process, 1 to :data:`~motionpred.framework.config.limits.MAX_THREADS`.
    plots, resume, allow_targets : bool
    export : tuple of str
        Formats the run also writes its motion in (:data:`motionpred.framework.export.writers.FORMATS`).
    load : Load
        What the hand carries (:func:`motionpred.framework.dynamics.load.load_from_config`).
    score : str or None
        The metric returned to an optimizing sweeper.
    """

    target: tuple[float, float, float] = (41.0, -55.0, 32.0)
    start: tuple[float, float, float] | None = None
    initial_posture: Any = "zeros"
    final_posture_reference: str = "neutral"
    posture_weights: Any = None
    posture_effort: float | None = None
    posture_straightness: float = 0.0
    n_time: int = 43
    eps: float = 1.0e-4
    duration: float = 1.0
    reversal_threshold: float = 2.0
    limit_margin: float = 0.05
    threads: int = 1
    plots: bool = True
    export: tuple[str, ...] = ()
    resume: bool = False
    allow_targets: bool = False
    load: Load = Load()
    score: str | None = None

    @classmethod
    def parse(cls, config: Mapping[str, Any]) -> "Settings":
        """The settings of a composed config (plain containers); a field it leaves out takes its default.

        Raises
        ------
        UserError
            For a value of the wrong type or outside its bounds, naming the field and what is accepted.
        """
        given = {field.name: config[field.name] for field in dataclasses.fields(cls) if field.name in config}
        values = {**{field.name: field.default for field in dataclasses.fields(cls)}, **given}
        for flag in ("plots", "resume", "allow_targets"):
            if not isinstance(values[flag], bool):
                raise UserError(f"{flag} must be true or false; got {values[flag]!r}")
        score = values["score"]
        if score is not None and not isinstance(score, str):
            raise UserError(f"score must be the name of a metric or null; got {score!r}")
        margin = positive("limit_margin", values["limit_margin"])
        if margin >= 0.5:
            raise UserError(f"limit_margin must be a share of the joint range in (0, 0.5); got {margin!r}")
        return cls(
            target=position("target", values["target"]),
            start=None if values["start"] is None else position("start", values["start"]),
            initial_posture=values["initial_posture"],
            final_posture_reference=one_of(
                "final_posture_reference", values["final_posture_reference"], FINAL_POSTURE_REFERENCES
            ),
            posture_weights=values["posture_weights"],
            posture_effort=effort_weight(values["posture_effort"]),
            posture_straightness=straightness_weight(values["posture_straightness"]),
            n_time=n_time(values["n_time"]),
            eps=positive("eps", values["eps"]),
            duration=positive("duration", values["duration"]),
            reversal_threshold=positive("reversal_threshold", values["reversal_threshold"]),
            limit_margin=margin,
            threads=at_most("threads", positive_integer("threads", values["threads"]), MAX_THREADS),
            plots=values["plots"],
            export=tuple(checked_formats("export", values["export"])),
            resume=values["resume"],
            allow_targets=values["allow_targets"],
            load=values["load"] if isinstance(values["load"], Load) else load_from_config(values["load"]),
            score=score,
        )


#: The names of the top-level fields, in the order of ``conf/config.yaml``.
FIELDS = tuple(field.name for field in dataclasses.fields(Settings))


def position(field: str, value: Any) -> tuple[float, float, float]:
    """A point (3,) cm from a config field, each coordinate within :data:`motionpred.framework.config.limits.MAX_POSITION_CM`."""
    point = vector3(field, value)
    if np.any(np.abs(point) > MAX_POSITION_CM):
        raise UserError(
            f"{field} must lie within {MAX_POSITION_CM:g} cm of the base in each coordinate "
            f"(motionpred.framework.config.limits.MAX_POSITION_CM); got {point.tolist()!r}"
        )
    x, y, z = (float(coordinate) for coordinate in point)
    return (x, y, z)


def effort_weight(value: Any) -> float | None:
    """``posture_effort``: null or a finite number >= 0."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
        raise UserError(
            f"posture_effort must be a number >= 0 (the static effort's weight in the end posture) or null; "
            f"got {value!r}"
        )
    return float(value)


def straightness_weight(value: Any) -> float:
    """``posture_straightness``: a finite number >= 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
        raise UserError(
            f"posture_straightness must be a number >= 0 (the weight of the hand line's bow in the end posture; "
            f"0: none); got {value!r}"
        )
    return float(value)


def n_time(value: Any) -> int:
    """``n_time``: an integer from 2 to :data:`motionpred.framework.config.limits.MAX_N_TIME`."""
    if not isinstance(value, int) or isinstance(value, bool) or value < 2:
        raise UserError(f"n_time must be an integer >= 2; got {value!r}")
    return at_most("n_time", value, MAX_N_TIME, "MAX_N_TIME")


def at_most(field: str, value: int, bound: int, name: str | None = None) -> int:
    """``value`` if it is at most ``bound`` (the constant ``name`` of :mod:`motionpred.framework.config.limits`)."""
    if value > bound:
        constant = name or f"MAX_{field.upper()}"
        raise UserError(
            f"{field} must be at most {bound} (motionpred.framework.config.limits.{constant}); got {value!r}"
        )
    return value
