"""What the commands print: plain-text help, units beside every value, a line while kernels compile."""

import pytest
from motionpred.framework.cli import batch, launch, model, plugins, report
from motionpred.framework.cli.help_text import plain_text
from motionpred.framework.config.loading import load_model

_MARKUP = ("``", ":mod:", ":func:", ":class:", "::")


def test_plain_text_drops_the_markup() -> None:
    text = plain_text('"""\nUsage::\n\n    cmd ``x``\n\nSee :mod:`a.b` and :func:`~c.d`.\n\n::\n\n    y\n"""')
    assert text == '"""\nUsage:\n\n    cmd x\n\nSee a.b and c.d.\n\n\n    y\n"""\n'


def test_batch_help_is_plain_text(capsys: pytest.CaptureFixture[str]) -> None:
    batch.main(["--help"])
    out = capsys.readouterr().out
    assert out.startswith("usage: motionpred-batch [OVERRIDES ...] [batch.KEY=VALUE ...]\n")
    assert "batch.targets\n    grid (default) or a CSV file" in out
    assert not [mark for mark in _MARKUP if mark in out]


@pytest.mark.parametrize("module", [model, plugins, report])
def test_argparse_help_is_plain_text(module, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        module.build_parser().parse_args(["--help"])
    out = capsys.readouterr().out
    assert stop.value.code == 0 and out.startswith(f"usage: {module.PROG}")
    assert not [mark for mark in _MARKUP if mark in out]


def test_motionpred_help_is_plain_text() -> None:
    text = launch.help_text()
    assert text.startswith("usage: motionpred ")
    solvers = next(line.split(None, 1)[1] for line in text.splitlines() if line.startswith("  solver ")).split(", ")
    assert solvers[:3] == ["gauss_newton_sqp", "interior_point", "ipopt"]
    assert "sqp" not in solvers and "penalty" not in solvers  # the old names only name the new ones
    assert not [mark for mark in _MARKUP if mark in text]


def _row(table: str, joint: str) -> list[str]:
    return next(line.split() for line in table.splitlines() if f" {joint} " in line)


def test_model_table_states_its_units() -> None:
    header = load_model("santos21").describe().splitlines()[0]
    for column in ("theta (deg)", "d (cm)", "a (cm)", "alpha (deg)", "unit"):
        assert column in header
    # conf/model/santos21.yaml: theta 53.130102, a 5, alpha 0, limits -20..20 (degrees in the file).
    row = _row(load_model("santos21").describe(), "upperthoracic_axial_rotation")
    assert row[2:] == ["revolute", "53.13", "0", "5", "0", "deg", "-20", "20", "0", "40", "torso"]
    # santos15's clavicle is prismatic: its limits are in cm, its DH angles still in degrees.
    row = _row(load_model("santos15").describe(), "shoulder_elevation")
    assert row[2:] == ["prismatic", "0", "0", "18", "-90", "cm", "-4", "11", "0", "0.017", "clavicle"]


def test_a_run_prints_a_unit_beside_every_value(tmp_path) -> None:
    from motionpred.framework.cli.main import summary_lines

    metrics = {
        "max_distance_cm": 0.01,
        "max_distance_dense_cm": 0.0124,
        "n_time": 43,
        "displacement": 110.5614,
        "reversal_threshold_deg": 2.0,
        "reversals": 22,
        "reversals_arm": 7,
        "wasted_motion_fraction": 0.5,
        "trunk_range_deg": 13.8,
        "n_design_vars": 84,
        "iterations": 46,
        "evaluations": 115,
        "solve_seconds": 0.0211,
        "posture_seconds": 0.0022,
        "kernel_seconds": 0.4,
        "criteria_met": 5,
        "criteria_checked": 8,
        "hand_path_straightness": 0.1234,
        "hand_speed_peak_ratio": 1.876,
        "hand_speed_peak_fraction": 0.5,
    }
    lines = summary_lines({"success": True, "message": "converged", "metrics": metrics}, tmp_path)
    assert lines[1] == "  hand-to-path distance: max 0.1000 mm at the 43 instants, max 0.1240 mm on the 10x grid"
    assert lines[2] == (
        "  displacement 110.5614 rad^2 (weighted)  reversals >= 2 deg 22 (arm 7)  wasted motion 50 %  "
        "trunk range 13.8 deg"
    )
    assert lines[3] == (
        "  literature criteria met 5 of 8 (docs/realism.md): straightness 0.123, hand speed peak/mean 1.88 at 0.50 "
        "of the movement"
    )
    assert lines[4].endswith("solve 21.1 ms, posture prediction 2.2 ms, kernel loading 400 ms")
