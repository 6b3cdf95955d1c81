"""A sweep's summary reads a malformed result.json as no result, saying so, instead of failing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from motionpred.framework.results.aggregate import MISSING, collect_summary, read_result

GOOD = {"status": "success", "success": True, "metrics": {"max_distance_cm": 0.01}, "target": [1.0, 2.0, 3.0]}


def job(folder: Path, number: int, text: str) -> None:
    hydra = folder / str(number) / ".hydra"
    hydra.mkdir(parents=True)
    (hydra / "overrides.yaml").write_text(yaml.safe_dump([f"n_time={11 + number}"]), encoding="utf-8")
    (hydra / "hydra.yaml").write_text(yaml.safe_dump({"hydra": {"job": {"num": number}}}), encoding="utf-8")
    (hydra / "config.yaml").write_text(yaml.safe_dump({"n_time": 11 + number}), encoding="utf-8")
    (folder / str(number) / "result.json").write_text(text, encoding="utf-8")


@pytest.mark.parametrize(
    "text",
    [
        json.dumps({**GOOD, "metrics": [1, 2]}),
        json.dumps({**GOOD, "plugins": "sqp"}),
        json.dumps({**GOOD, "target": "far"}),
        '{"status": "success", "metrics": ' + "[" * 100_000 + "]" * 100_000 + "}",
    ],
    ids=["metrics_list", "plugins_text", "target_text", "deep"],
)
def test_a_malformed_result_is_no_result(tmp_path: Path, text: str) -> None:
    job(tmp_path, 0, json.dumps(GOOD))
    job(tmp_path, 1, text)
    assert read_result(tmp_path / "0") == GOOD and read_result(tmp_path / "1") is None
    summary = collect_summary(tmp_path)
    assert summary["status"].tolist() == ["success", MISSING]
    assert summary["message"].tolist()[1] == (
        "result.json cannot be read as a result (not JSON, nested too deeply, or malformed fields)"
    )
    assert summary["max_distance_cm"].tolist()[0] == 0.01


def test_a_trajectory_without_hand_columns_is_one_line(tmp_path: Path) -> None:
    """The report reads a job's trajectory.csv; one without the hand's columns is named in one line."""
    from motionpred.framework.errors import UserError
    from motionpred.framework.report.report import read_trajectory

    (tmp_path / "trajectory.csv").write_text("t,elbow_flexion_deg\n0,1\n1,2\n", encoding="utf-8")
    with pytest.raises(UserError) as error:
        read_trajectory(tmp_path)
    assert str(error.value) == (
        f"{tmp_path / 'trajectory.csv'}: not a trajectory.csv of motionpred: it needs the columns t (first), the "
        "joints, then hand_x_cm, hand_y_cm, hand_z_cm; missing: hand_x_cm, hand_y_cm, hand_z_cm"
    )
    (tmp_path / "trajectory.csv").write_text(
        "t,elbow_flexion_deg,hand_x_cm,hand_y_cm,hand_z_cm,path_x_cm,path_y_cm,path_z_cm\n0,1,2,3,4,5,6,7\n",
        encoding="utf-8",
    )
    assert read_trajectory(tmp_path, ("path_x_cm",))["elbow_flexion_deg"].tolist() == [1]
