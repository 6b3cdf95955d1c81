"""The sweep report's ranking of configurations by criteria met, against hand-made summaries."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from motionpred.framework.registry import REGISTRY
from motionpred.framework.report.model_ranking import (
    configurations_and_targets,
    failures_table,
    profiles_figure,
    ranking_html,
    ranking_table,
)
from motionpred.framework.results.criteria import CRITERIA
from motionpred.framework.testing import composed_config

REPO = Path(__file__).resolve().parents[1]
CHECKED = ("straightness", "shoulder_elbow_sync", "trunk_still")


def summary() -> pd.DataFrame:
    """Three models at two targets; model c's far job failed (no criteria), its near job stopped short."""
    rows = [
        ("motor_model=a reach=near", "success", (True, True, True)),
        ("motor_model=a reach=far", "success", (False, True, None)),
        ("motor_model=b reach=near", "success", (True, True, True)),
        ("motor_model=b reach=far", "success", (True, True, None)),
        ("motor_model=c reach=near", "not_converged", (False, False, True)),
        ("motor_model=c reach=far", "error", (None, None, None)),
    ]
    records = []
    for label, status, values in rows:
        record = {"label": label, "status": status, **{f"criterion_{n}": v for n, v in zip(CHECKED, values)}}
        record["criteria_met"] = sum(v is True for v in values) if status != "error" else None
        record["criteria_checked"] = sum(v is not None for v in values) if status != "error" else None
        records.append(record)
    return pd.DataFrame(records)


def test_ranking_counts_criteria_met_per_configuration_and_criterion() -> None:
    table = ranking_table(summary())
    # Hand counts: b meets 3 + 2 of 3 + 2, a 3 + 1 of 3 + 2, c 1 of 3 (its failed job does not count).
    assert table["configuration"].tolist() == ["motor_model=b", "motor_model=a", "motor_model=c"]
    assert table["rank"].tolist() == [1, 2, 3]
    assert table["criteria met"].tolist() == [5, 4, 1]
    assert table["criteria checked"].tolist() == [5, 5, 3]
    assert table["met (%)"].tolist() == [100.0, 80.0, 33.3]
    assert table["targets"].tolist() == ["2 of 2", "2 of 2", "1 of 2"]
    assert table["converged"].tolist() == [2, 2, 0]
    assert table["straightness"].tolist() == ["2/2", "1/2", "0/1"]
    assert table["shoulder_elbow_sync"].tolist() == ["2/2", "2/2", "0/1"]
    assert table["trunk_still"].tolist() == ["1/1", "1/1", "1/1"]
    assert table["no_reversals"].tolist() == ["0/0", "0/0", "0/0"]  # not in the summary: nothing checked
    assert list(table.columns[7:]) == [criterion.name for criterion in CRITERIA]


def test_failures_name_the_targets_where_each_criterion_fails() -> None:
    failures = failures_table(summary()).set_index("configuration")
    assert failures.at["motor_model=a", "straightness"] == "far"
    assert failures.at["motor_model=b", "straightness"] == ""
    assert failures.at["motor_model=c", "straightness"] == "near"
    assert failures.at["motor_model=c", "shoulder_elbow_sync"] == "near"
    assert failures.at["motor_model=c", "trunk_still"] == ""


def test_ranking_reads_the_same_from_summary_csv(tmp_path: Path) -> None:
    summary().to_csv(tmp_path / "summary.csv", index=False)
    read_back = pd.read_csv(tmp_path / "summary.csv")
    pd.testing.assert_frame_equal(ranking_table(read_back), ranking_table(summary()))


def test_equal_counts_share_a_rank_and_a_scene_is_part_of_the_configuration() -> None:
    rows = []
    for model, scene, met in (("a", "null", 2), ("b", "null", 2), ("a", "table", 1)):
        for reach in ("near", "far"):
            values = (met >= 1, met >= 2, None)
            rows.append(
                {
                    "label": f"motor_model={model} reach={reach} scene={scene}",
                    "status": "success",
                    **{f"criterion_{n}": v for n, v in zip(CHECKED, values)},
                    "criteria_met": met,
                    "criteria_checked": 2,
                }
            )
    table = ranking_table(pd.DataFrame(rows))
    assert table["configuration"].tolist() == [
        "motor_model=a scene=null",
        "motor_model=b scene=null",
        "motor_model=a scene=table",
    ]
    assert table["rank"].tolist() == [1, 1, 3]
    assert table["criteria met"].tolist() == [4, 4, 2]


def test_nothing_to_rank_without_two_configurations_and_two_targets() -> None:
    one_model = summary()[summary()["label"].str.startswith("motor_model=a")]
    assert configurations_and_targets(one_model) is None
    assert ranking_table(one_model) is None and ranking_html(one_model) == []
    one_target = summary()[summary()["label"].str.endswith("near")]
    assert ranking_table(one_target) is None
    assert "<h2>Ranking by literature criteria met</h2>" in ranking_html(summary())


def test_profiles_draw_the_hand_speed_of_the_joint_motion(tmp_path: Path) -> None:
    """The plotted hand speed against finite differences of the model's hand positions along the motion."""
    config = composed_config([])
    model_config, duration = config["model"], 2.0
    times = np.linspace(0.0, 1.0, 21)
    posture = np.full(21, 0.2)

    def q_of(t: np.ndarray) -> np.ndarray:  # the elbow flexes by t^2 rad, the shoulder flexion by 0.5 t rad
        q = np.tile(posture, (len(t), 1))
        q[:, 17] += t**2
        q[:, 15] += 0.5 * t
        return q

    dq = np.zeros((len(times), 21))
    dq[:, 17], dq[:, 15] = 2.0 * times, 0.5
    model = REGISTRY.create("model", model_config)
    names = [name.replace(" ", "_") for name in model.joint_names]
    rows = []
    for job, label in enumerate(("motor_model=a reach=near", "motor_model=b reach=near", "motor_model=a reach=far")):
        folder = tmp_path / str(job)
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "config.yaml").write_text(yaml.safe_dump({"model": model_config, "duration": duration}))
        table = {"t": times}
        table.update({f"{n}_deg": np.degrees(q_of(times)[:, i]) for i, n in enumerate(names)})
        table.update(dict(zip(("hand_x_cm", "hand_y_cm", "hand_z_cm"), model.fk(q_of(times)).T)))
        table.update({f"{n}_vel_deg_s": np.degrees(dq[:, i]) / duration for i, n in enumerate(names)})
        pd.DataFrame(table).to_csv(folder / "trajectory.csv", index=False)
        rows.append({"label": label, "status": "success", "folder": str(job), "criteria_met": 1, "criteria_checked": 1})
    fig, caption = profiles_figure(tmp_path, pd.DataFrame(rows))
    step = 1e-6
    expected = (
        np.linalg.norm(model.fk(q_of(times + step)) - model.fk(q_of(times - step)), axis=1) / (2 * step) / duration
    )
    speed = fig.axes[0].lines[0]
    np.testing.assert_allclose(speed.get_xdata(), times * duration)
    np.testing.assert_allclose(speed.get_ydata(), expected, rtol=1e-6, atol=1e-6)
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[2].lines) == 1  # a: both targets; b: the near one only
    joints = {line.get_label(): line.get_ydata() for line in fig.axes[1].lines}  # a's arm joints at 'near'
    np.testing.assert_allclose(joints["elbow flexion"], np.degrees(times))
    np.testing.assert_allclose(joints["shoulder flexion"], np.degrees(0.25) * np.ones_like(times))
    assert "near" in caption


@pytest.mark.slow
def test_motor_models_sweep_report_ranks_the_models(tmp_path: Path) -> None:
    """Two models at two targets, end to end: the report's ranking is the table of its summary.csv."""
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "motionpred.framework",
            "-m",
            "+experiment=motor_models",
            "motor_model=jerk,straight",
            "reach=ahead_070,down30_070",
            f"hydra.sweep.dir={tmp_path}",
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert completed.returncode == 0, completed.stderr[-3000:]
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert sorted(summary["label"]) == sorted(
        f"motor_model={model} reach={reach}" for model in ("jerk", "straight") for reach in ("ahead_070", "down30_070")
    )
    table = ranking_table(summary)
    assert sorted(table["configuration"]) == ["motor_model=jerk", "motor_model=straight"]
    assert table["criteria checked"].tolist() == [16, 16]  # 8 criteria at each of two targets within reach
    page = (tmp_path / "report.html").read_text()
    assert ranking_html(summary)[2] in page  # the ranking table, as computed from summary.csv
    assert 'src="report_ranking_profiles.png"' in page
    assert (tmp_path / "report_ranking_profiles.png").stat().st_size > 10_000
