"""``motionpred-model``: print a model's table and draw its zero, neutral and predicted postures.

Usage::

    motionpred-model santos21 [--target X Y Z] [--out DIR] [--backend numpy|pytorch_kinematics]
    motionpred-model santos21 --urdf FILE

MODEL is a built-in model name (``conf/model/<name>.yaml``) or a path to a
model YAML file. The predicted posture is the least-discomfort posture that
puts the hand on the target (default: the seed's target 41 -55 32 cm). The
PNGs go to DIR (default ``model_<label>/`` in the current folder):
``zero.png``, ``neutral.png``, ``predicted.png`` and ``postures.png`` (the
three side by side). ``--urdf FILE`` instead writes a DH model as a URDF
file (metres, radians; links ``base`` to ``hand``, see
:mod:`motionpred.framework.kinematics.dh_urdf`) and draws nothing. A mistake the user can cause (unknown model, malformed
model file, unreachable target, a folder that cannot be written) prints one
line on stderr and exits with 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
from motionpred.framework.cli.errors import run_command
from motionpred.framework.errors import UserError

if TYPE_CHECKING:
    from motionpred.framework.model import KinematicModel

PROG = "motionpred-model"
#: The target of the seed's examples (Farrell 2004, Figs 4.6, 4.11), cm.
SEED_TARGET = (41.0, -55.0, 32.0)
BACKENDS = ("numpy", "pytorch_kinematics")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Print a kinematic model's DH table and draw its zero, neutral and predicted postures.",
    )
    parser.add_argument("model", help="a built-in model name (e.g. santos21) or a path to a model .yaml file")
    parser.add_argument(
        "--target",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        default=list(SEED_TARGET),
        help="target point for the predicted posture, cm, base frame (x forward, y left, z up); default: %(default)s",
    )
    parser.add_argument("--out", type=Path, default=None, help="folder for the PNGs; default: model_<label>/")
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=None,
        help="kinematics backend; default: the model file's (numpy unless it says otherwise)",
    )
    parser.add_argument(
        "--urdf",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the model (a DH model) as a URDF file (metres; links base to hand) instead of drawing",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``motionpred-model``; returns the exit status (0, or 2 on a user error)."""
    return run_command(PROG, build_parser(), argv, _run)


def _run(args: argparse.Namespace) -> int:
    # Imported here so that `--help` and argument errors stay fast.
    from motionpred.framework.config.loading import load_model
    from motionpred.framework.report.drawing import overlay_figure, posture_figure, save_figure
    from motionpred.framework.run.posture import predict_posture

    overrides = {} if args.backend is None else {"backend": args.backend}
    model = load_model(args.model, **overrides)
    if args.urdf is not None:
        return _write_urdf(model, args.urdf)
    target = np.asarray(args.target, dtype=float)
    print(f"model {model.label}: {model.dof} joints")
    print(model.describe())
    print()
    _print_masses(model)

    result = predict_posture(model, target)
    zero = np.zeros(model.dof)
    postures = {"zero": zero, "neutral": model.neutral, "predicted": result.q}
    scale = np.where(model.revolute, 180.0 / np.pi, 1.0)
    units = ["deg" if revolute else "cm" for revolute in model.revolute]
    width = max(len(name) for name in model.joint_names)
    print(
        f"predicted posture for target {_xyz(target)} cm "
        f"(hand {_xyz(model.fk(result.q))} cm, distance {result.distance:.3g} cm, "
        f"discomfort {result.objective:.4g}, {result.evaluations} evaluations, {result.seconds:.2f} s):"
    )
    for name, value, unit in zip(model.joint_names, result.q * scale, units):
        print(f"  {name:<{width}}  {value:9.3f} {unit}")
    print()

    out = Path(args.out) if args.out is not None else Path(f"model_{model.label}")
    written = []
    for title, q in postures.items():
        hand = model.fk(q)
        fig = posture_figure(
            model,
            q,
            titles=[f"{title}: hand {_xyz(hand)} cm"],
            target=target,
            suptitle=f"{model.label}: {title} posture",
        )
        written.append(save_figure(fig, out / f"{title}.png"))
    fig = posture_figure(
        model,
        np.stack(list(postures.values())),
        titles=list(postures),
        target=target,
        suptitle=f"{model.label}: zero, neutral and predicted postures, target {_xyz(target)} cm",
    )
    written.append(save_figure(fig, out / "postures.png"))
    fig = overlay_figure(
        model,
        np.stack([model.neutral, result.q]),
        target=target,
        title=f"{model.label}: neutral (faint) and predicted posture",
    )
    written.append(save_figure(fig, out / "overlay.png"))
    print("wrote:")
    for path in written:
        print(f"  {path}")
    return 0


def _write_urdf(model: KinematicModel, path: Path) -> int:
    """Write a DH model's URDF to ``path``; a model without a DH table is a user error."""
    from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT
    from motionpred.framework.dynamics.segments import body_inertials, dh_segments
    from motionpred.framework.kinematics.dh_urdf import dh_urdf

    table = getattr(model, "table", None)
    if table is None:
        raise UserError(
            f"--urdf: model {model.label} is not a DH table (a {type(model).__name__}); accepted: DH models"
        )
    inertials = body_inertials(dh_segments(model, table, DEFAULT_SUBJECT), model.dof)
    text = dh_urdf(table, model.label, model.lower, model.upper, model.joint_names, inertials)
    path.write_text(text, encoding="utf-8")
    print(f"wrote: {path} (URDF, metres; links base to hand; the default subject's segment inertials)")
    return 0


def _print_masses(model: KinematicModel) -> None:
    """The default subject's segments (de Leva 1996) on a DH model: mass and the joint whose body carries each."""
    from motionpred.framework.dynamics.anthropometry import DEFAULT_SUBJECT
    from motionpred.framework.dynamics.segments import dh_segments
    from motionpred.framework.kinematics.dh import DHTable

    table = getattr(model, "table", None)
    if not isinstance(table, DHTable):
        print("segment masses: a URDF model's own <inertial> elements (motionpred-model prints DH models' only)")
        print()
        return
    subject = DEFAULT_SUBJECT
    print(
        f"segment masses (de Leva 1996) of the default subject ({subject.sex}, {subject.mass_kg:g} kg,"
        f" {subject.stature_cm:g} cm):"
    )
    for segment in dh_segments(model, table, subject):
        carrier = model.joint_names[segment.body - 1] if segment.body else "base (no joint torque)"
        print(f"  {segment.name:<13} {segment.mass_kg:7.3f} kg  on {carrier}")
    print()


def _xyz(point: np.ndarray) -> str:
    return "(" + ", ".join(f"{value:.1f}" for value in np.asarray(point, dtype=float)) + ")"


if __name__ == "__main__":
    sys.exit(main())
