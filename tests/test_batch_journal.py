"""The batch journal (batch_rows.jsonl): rows that are not batch rows are named, a cut row ends its line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.run.batch.resume import ROWS_FILE, RowJournal, finished_rows

ROW = {"job": 0, "status": "success", "target_x": 1.0, "target_y": 2.0, "target_z": 3.0}


@pytest.mark.parametrize("line", ["null", "{}", '{"job": "seven"}', "[1, 2]", '{"job": true}'])
def test_a_line_that_is_not_a_row_is_named(tmp_path: Path, line: str) -> None:
    (tmp_path / ROWS_FILE).write_text(json.dumps(ROW) + "\n" + line + "\n", encoding="utf-8")
    with pytest.raises(UserError) as error:
        finished_rows(tmp_path, np.array([[1.0, 2.0, 3.0]]))
    assert str(error.value) == (
        f"batch.resume: {tmp_path / ROWS_FILE} line 2 is not a batch row (a JSON object with an integer 'job'): "
        f"{line}; remove that line, or give another batch.dir"
    )


def test_a_row_after_a_cut_row_starts_a_new_line(tmp_path: Path) -> None:
    (tmp_path / ROWS_FILE).write_text(json.dumps(ROW) + '\n{"job": 1, "sta', encoding="utf-8")
    journal = RowJournal(tmp_path)
    journal.append({**ROW, "job": 1, "target_x": 4.0, "target_y": 5.0, "target_z": 6.0})
    journal.close()
    lines = (tmp_path / ROWS_FILE).read_text(encoding="utf-8").splitlines()
    assert lines[1] == '{"job": 1, "sta'
    assert json.loads(lines[2])["job"] == 1
    assert sorted(finished_rows(tmp_path, np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]))) == [0, 1]
