"""The reach envelope: a 3-D grid of targets around the body, each scored by the posture (or motion) reaching it.

``motionpred-batch +experiment=reach_envelope`` reads the config's ``envelope`` node
(:class:`EnvelopeSettings`): the grid's box (default: the bounding box of the arm's
reach sphere, the shoulder centre at the neutral posture plus or minus the arm length,
:mod:`motionpred.framework.kinematics.body_frames`), its points per axis or spacing, and
the mode. In ``posture`` mode (the default) each target's row comes from
:func:`posture_rows`: the seed's posture prediction
(:func:`motionpred.framework.run.posture.predict_posture`, a few ms per target), scored as

* ``reachable``: the hand gets within eps (cm^2) of the target within the joint limits;
* ``distance_cm``: the hand's distance to the target (for an unreachable target the closest
  distance found, an upper bound of the true one);
* ``displacement`` (rad^2) and ``discomfort`` (Marler & Yang, dimensionless): the measures a
  motion's metrics report (:mod:`motionpred.framework.measures`), at the predicted posture;
* ``effort``: sum_i (tau_i / S_i)^2, the static joint torques of the posture held against gravity
  (and the configured ``load``) over joint strength, where the dynamics exist (Pinocchio installed
  and a ``subject`` set); else the column is left out (:func:`effort_note` says why).

In ``motion`` mode each target is a batch's motion solve (its usual row), ``reachable`` where
it succeeded. The table, one row per target, and the reach-zone slices are written by
:func:`motionpred.framework.report.envelope_plots.write_envelope`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Iterator, Mapping, Sequence

import numpy as np
from motionpred.framework.checks import one_of, positive, positive_integer
from motionpred.framework.config.settings import Settings
from motionpred.framework.dynamics.anthropometry import subject_from_config
from motionpred.framework.dynamics.build import body_dynamics
from motionpred.framework.dynamics.inverse import InverseDynamics
from motionpred.framework.errors import UserError
from motionpred.framework.kinematics.body_frames import arm_length, shoulder_centre
from motionpred.framework.measures import discomfort, displacement
from motionpred.framework.model import KinematicModel
from motionpred.framework.objective import MotionContext, Samples
from motionpred.framework.run.batch.limits import MAX_TARGETS, target_count
from motionpred.framework.run.posture import OutOfReach, predict_posture
from motionpred.framework.run_record import Plugins

#: The config node of the envelope's settings.
ENVELOPE_KEY = "envelope"
MODES = ("posture", "motion")
#: Grid points per axis (x, y, z) by default: 46 x 46 x 47 = 99,452 targets (at most 100,000 in a batch).
DEFAULT_COUNTS = (46, 46, 47)
#: A target Newton's method misses is screened as out of reach where the hand stays farther than this (cm).
DEFAULT_SCREEN_CM = 0.1
AXES = ("x", "y", "z")


@dataclass(frozen=True)
class EnvelopeSettings:
    """The ``envelope`` node of a config.

    Attributes
    ----------
    mode : str
        ``posture`` (each target's predicted posture) or ``motion`` (each target's motion solve).
    counts : tuple of 3 int
        Grid points along x, y and z (used where ``spacing`` is None).
    spacing : float or None
        cm between grid points on every axis (the box's low corner is the first point).
    box : ndarray, shape (3, 2) or None
        cm, base frame: ``[[x_low, x_high], [y_low, y_high], [z_low, z_high]]``; None: the bounding
        box of the reach sphere (shoulder centre at the neutral posture, radius the arm length).
    screen_cm : float
        cm: ``predict_posture``'s ``screen_cm`` (a target Newton's method misses whose nearest hand
        position found stays farther than this is out of reach).
    """

    mode: str = "posture"
    counts: tuple[int, int, int] = DEFAULT_COUNTS
    spacing: float | None = None
    box: np.ndarray | None = None
    screen_cm: float = DEFAULT_SCREEN_CM

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> "EnvelopeSettings | None":
        """The settings of ``config[envelope]``; None where the config has no ``envelope`` node.

        Raises
        ------
        UserError
            For a value of the wrong type or outside its bounds, naming the field and what is accepted.
        """
        node = config.get(ENVELOPE_KEY)
        if node is None:
            return None
        if not isinstance(node, Mapping):
            raise UserError(f"{ENVELOPE_KEY} must be a mapping of mode, counts, spacing, box, screen_cm; got {node!r}")
        unknown = sorted(set(node) - {"mode", "counts", "spacing", "box", "screen_cm"})
        if unknown:
            raise UserError(
                f"{ENVELOPE_KEY}.{unknown[0]}: not a setting; accepted: mode, counts, spacing, box, screen_cm"
            )
        counts = node.get("counts", list(DEFAULT_COUNTS))
        if not isinstance(counts, (list, tuple)) or len(counts) != 3:
            raise UserError(f"{ENVELOPE_KEY}.counts must be 3 integers (x, y, z points); got {counts!r}")
        spacing = node.get("spacing")
        box = node.get("box")
        return cls(
            mode=one_of(f"{ENVELOPE_KEY}.mode", node.get("mode", "posture"), MODES),
            counts=tuple(positive_integer(f"{ENVELOPE_KEY}.counts", value) for value in counts),  # type: ignore[arg-type]
            spacing=None if spacing is None else positive(f"{ENVELOPE_KEY}.spacing", spacing),
            box=None if box is None else _box(box),
            screen_cm=positive(f"{ENVELOPE_KEY}.screen_cm", node.get("screen_cm", DEFAULT_SCREEN_CM)),
        )


def _box(box: Any) -> np.ndarray:
    try:
        values = np.array(box, dtype=float)
    except (TypeError, ValueError):
        values = np.empty(0)
    if values.shape != (3, 2) or not np.all(np.isfinite(values)) or not np.all(values[:, 1] > values[:, 0]):
        raise UserError(
            f"{ENVELOPE_KEY}.box must be [[x_low, x_high], [y_low, y_high], [z_low, z_high]] (cm, low < high); "
            f"got {box!r}"
        )
    return values


def envelope_centre(model: KinematicModel) -> np.ndarray:
    """The shoulder centre at the neutral posture, cm, shape (3,): the reach sphere's centre, the slices' crossing."""
    return shoulder_centre(model, model.neutral)


def envelope_box(model: KinematicModel, settings: EnvelopeSettings) -> np.ndarray:
    """The grid's box (3, 2) cm: the configured one, else the reach sphere's bounding box."""
    if settings.box is not None:
        return settings.box
    centre, radius = envelope_centre(model), arm_length(model)
    return np.stack([centre - radius, centre + radius], axis=1)


def envelope_axes(model: KinematicModel, settings: EnvelopeSettings) -> list[np.ndarray]:
    """The grid's values along x, y and z (cm): ``counts`` points over the box, or every ``spacing`` from its low corner."""
    box = envelope_box(model, settings)
    if settings.spacing is None:
        counts = list(settings.counts)
    else:
        counts = [int(min(np.floor((high - low) / settings.spacing + 1e-9) + 1, MAX_TARGETS + 1)) for low, high in box]
    target_count(f"{ENVELOPE_KEY} (the grid, {' x '.join(map(str, counts))})", int(np.prod(counts, dtype=float)))
    if settings.spacing is None:
        return [np.linspace(low, high, count) for (low, high), count in zip(box, counts)]
    return [low + settings.spacing * np.arange(count) for (low, _), count in zip(box, counts)]


def envelope_dynamics(config: Mapping[str, Any], plugins: Plugins, settings: Settings) -> InverseDynamics | None:
    """The body dynamics the effort is scored with: where a ``subject`` is set and Pinocchio is installed; else None."""
    if config.get("subject") is None:
        return None
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return None
    return body_dynamics(plugins.model, subject_from_config(config["subject"]), settings.load, settings.duration)


def effort_note(config: Mapping[str, Any]) -> str | None:
    """Why the envelope has no ``effort`` column (no ``subject``, or Pinocchio missing); None where it has one."""
    if config.get("subject") is None:
        return "effort omitted: no subject set (e.g. subject=male_p50 scores the posture's static torques)"
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return "effort omitted: the dynamics need Pinocchio (pip install 'motionpred[dynamics]')"
    return None


def score_posture(
    model: KinematicModel,
    target: np.ndarray,
    eps: float,
    dynamics: InverseDynamics | None = None,
    screen_cm: float = DEFAULT_SCREEN_CM,
) -> dict[str, Any]:
    """The envelope's scores of one target (cm, shape (3,)): its predicted posture's reach, discomfort and effort.

    Returns
    -------
    dict
        ``reachable`` (bool), ``distance_cm``; where reachable also ``displacement`` (rad^2),
        ``discomfort`` (dimensionless) and, with ``dynamics``, ``effort`` (dimensionless) and
        ``peak_torque_ratio`` (the largest |tau_i| / S_i).
    """
    try:
        posture = predict_posture(model, target, eps, screen_cm=screen_cm)
    except OutOfReach as error:
        return {"reachable": False, "distance_cm": error.gap_cm}
    q = posture.q
    hand, jacobian = model.fk_jacobian(q)
    context = MotionContext.of_model(model, np.ones(1), target[None, :], q, q, dynamics=dynamics)
    samples = Samples(
        q=np.concatenate([q[None, None, :], np.zeros((3, 1, model.dof))]),
        hand=hand[None, :],
        jacobian=jacobian[None, :, :],
        context=context,
    )
    scores: dict[str, Any] = {
        "reachable": True,
        "distance_cm": posture.distance,
        "displacement": displacement(samples)[0],
        "discomfort": discomfort(samples)[0],
    }
    if dynamics is not None:
        still = np.zeros((1, model.dof))
        ratio = dynamics.torques(q[None, :], still, still)[0] / dynamics.strength
        scores.update(effort=float(np.sum(ratio**2)), peak_torque_ratio=float(np.max(np.abs(ratio))))
    return scores


def posture_rows(
    config: Mapping[str, Any], plugins: Plugins, items: Sequence[tuple[int, list[float], bool]]
) -> Iterator[dict[str, Any]]:
    """One envelope row per target of a batch task (``(index, target cm, with files)``), as each is scored.

    The row: ``job`` (the target's index), ``label``, ``status`` (``success`` where scored, reachable or
    not; ``error`` with its ``message`` where the prediction failed otherwise), ``success``,
    ``target_x/y/z`` (cm), the scores of :func:`score_posture` and ``seconds`` (wall time).
    """
    settings = Settings.parse(config)
    envelope = EnvelopeSettings.from_config(config) or EnvelopeSettings()
    dynamics = envelope_dynamics(config, plugins, settings)
    for index, target, _ in items:
        began = time.perf_counter()
        point = np.asarray(target, dtype=float)
        row: dict[str, Any] = {
            "job": index,
            "label": f"({point[0]:g}, {point[1]:g}, {point[2]:g}) cm",
            "status": "success",
            "success": True,
            **{f"target_{axis}": float(value) for axis, value in zip(AXES, point)},
        }
        try:
            row.update(score_posture(plugins.model, point, settings.eps, dynamics, envelope.screen_cm))
        except Exception as error:  # noqa: BLE001 - every target must be reported; the message says what broke
            row.update(status="error", success=False, message=f"{type(error).__name__}: {error}")
        row["seconds"] = time.perf_counter() - began
        yield row
