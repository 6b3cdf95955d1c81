"""The run's files written without pandas: trajectory.csv as pandas writes it, the DH rows as pandas lists them."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
from motionpred.framework.model import KinematicModel
from motionpred.framework.results.files import trajectory_columns, trajectory_table, write_columns, write_csv
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.run_record import Run
from motionpred.framework.testing import composed_config


def test_columns_are_written_as_pandas_writes_them(tmp_path: Path) -> None:
    columns = {
        "t": np.linspace(0.0, 1.0, 7),
        "big": np.array([1e16, -1.5e300, 123456789012345.6, 0.1, 2.0, -0.0, 1e-5]),
        "small": np.array([1e-4, 3.3e-7, np.nan, 5e-324, 1.0 / 3.0, np.pi, -np.e]),
        "random, quoted": np.random.default_rng(3).normal(0.0, 100.0, 7),
    }
    write_columns(tmp_path / "ours.csv", columns)
    write_csv(tmp_path / "pandas.csv", pd.DataFrame(columns))
    ours = (tmp_path / "ours.csv").read_text(encoding="utf-8")
    assert ours == (tmp_path / "pandas.csv").read_text(encoding="utf-8")
    assert ours.splitlines()[0] == 't,big,small,"random, quoted"'
    assert ours.splitlines()[3].split(",")[2] == ""  # NaN as an empty field


def test_the_seed_trajectory_columns_match_the_table(tmp_path: Path) -> None:
    config = composed_config(["n_time=9"])
    plugins = build_plugins(config)
    problem, target, _ = build_problem(config, plugins)
    z = problem.maps.z0 + np.random.default_rng(5).normal(0.0, 0.2, problem.maps.z0.shape)
    run = Run(plugins=plugins, problem=problem, result=SimpleNamespace(z=z), target=target)
    columns = trajectory_columns(run, 2.0)
    table = trajectory_table(run, 2.0)
    assert list(columns) == list(table.columns) and len(table) == 9
    hand = problem.samples(z).hand
    np.testing.assert_array_equal(columns["hand_y_cm"], hand[:, 1])
    np.testing.assert_array_equal(columns["distance_cm"], np.linalg.norm(hand - problem.context.path, axis=1))
    write_columns(tmp_path / "ours.csv", columns)
    write_csv(tmp_path / "pandas.csv", table)
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()


def test_dh_rows_are_the_records_pandas_gives() -> None:
    model = build_plugins(composed_config()).model  # santos21, a DH chain with its own rows
    rows = model.dh_rows()
    assert rows == model.dh.to_dict(orient="records")
    assert [row["joint"] for row in rows] == list(model.joint_names) and len(rows) == 21
    assert all(type(row[key]) is float for row in rows for key in ("theta", "d", "a", "alpha"))
    assert rows[0]["type"] == "revolute" and np.isclose(rows[0]["theta"], model.table.theta[0])


def test_a_model_without_a_dh_table_gives_the_rows_of_its_dataframe() -> None:
    class Listed(KinematicModel):  # a model known only through its interface (as a URDF model is)
        joint_names = ["j0", "j1"]
        joint_types = ["revolute", "prismatic"]

        @property
        def dh(self) -> pd.DataFrame:
            return pd.DataFrame(
                {
                    "joint": self.joint_names,
                    "type": self.joint_types,
                    "theta": [0.5, np.nan],
                    "d": [1.0, 2.0],
                    "a": [0.0, 3.0],
                    "alpha": [0.25, 0.0],
                }
            )

        def _hand_positions(self, q):
            raise NotImplementedError

        def _hand_jacobians(self, q):
            raise NotImplementedError

        def _frame_origins(self, q):
            raise NotImplementedError

    rows = Listed().dh_rows()
    assert rows[0] == {"joint": "j0", "type": "revolute", "theta": 0.5, "d": 1.0, "a": 0.0, "alpha": 0.25}
    assert rows[1]["type"] == "prismatic" and np.isnan(rows[1]["theta"]) and rows[1]["a"] == 3.0
