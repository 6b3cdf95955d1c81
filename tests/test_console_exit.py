"""The ``motionpred`` console script leaves its heap to the process's exit, after a run and after an error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

#: Runs the console script's entry in-process with the arguments given; prints the frozen-object counts
#: before and after, and the exit status.
CODE = """
import gc, sys
from motionpred.framework.cli.launch import main
before = gc.get_freeze_count()
sys.argv = ["motionpred", *sys.argv[1:]]
status = 0
try:
    main()
except SystemExit as stop:
    status = stop.code
print(before, gc.get_freeze_count(), status)
"""


def frozen(tmp_path: Path, *arguments: str) -> tuple[int, int, int]:
    completed = subprocess.run(
        [sys.executable, "-c", CODE, *arguments], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert completed.returncode == 0, completed.stderr
    before, after, status = completed.stdout.strip().split("\n")[-1].split()
    return int(before), int(after), int(status)


@pytest.mark.slow
def test_a_run_freezes_the_heap_once_its_files_are_written(tmp_path: Path) -> None:
    folder = tmp_path / "run"
    before, after, status = frozen(tmp_path, "plots=false", "n_time=9", f"hydra.run.dir={folder}")
    assert (before, status) == (0, 0)
    assert after > 10_000  # numba's contexts and the kernels alone are far more objects
    assert json.loads((folder / "result.json").read_text(encoding="utf-8"))["status"] == "success"


@pytest.mark.slow
def test_a_config_error_still_exits_with_its_status_after_the_freeze(tmp_path: Path) -> None:
    before, after, status = frozen(tmp_path, "n_time=abc", f"hydra.run.dir={tmp_path / 'bad'}")
    assert (before, status) == (0, 2) and after > 0
