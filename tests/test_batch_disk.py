"""motionpred-batch on a full disk: one line naming the file, exit 2, and no lock left behind."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import motionpred.framework.cli.batch as batch_cli
import pytest
from motionpred.framework.run.run_lock import LOCK_FILE


def test_a_full_disk_names_the_file_and_leaves_no_lock(tmp_path: Path, monkeypatch, capsys) -> None:
    def full(path, record):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(batch_cli, "write_json", full)
    folder = tmp_path / "batch"
    targets = tmp_path / "targets.csv"
    targets.write_text("x,y,z\n30,-40,10\n", encoding="utf-8")
    with pytest.raises(SystemExit) as stop:
        batch_cli.main(["model=urdf_example", "n_time=11", f"batch.targets={targets}", f"batch.dir={folder}"])
    assert stop.value.code == 2
    assert capsys.readouterr().err == (
        f"motionpred-batch: error: cannot write {folder / 'batch_info.json'}: No space left on device\n"
    )
    assert not (folder / LOCK_FILE).exists()


def test_a_search_path_alias_bomb_is_refused(tmp_path: Path, capsys) -> None:
    bomb = tmp_path / "extra" / "deep" / "er" / "and" / "deeper" / "model"
    bomb.mkdir(parents=True)
    (bomb / "bomb.yaml").write_text(
        "a: &a [x, x, x, x, x, x, x, x, x]\n"
        + "".join(f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8)),
        encoding="utf-8",
    )
    with pytest.raises(SystemExit) as stop:
        batch_cli.main(["model=urdf_example", f"hydra.searchpath=[file://{tmp_path / 'extra'}]"])
    assert stop.value.code == 2
    assert capsys.readouterr().err == (
        f"motionpred-batch: error: config file {bomb / 'bomb.yaml'} expands to more than 100000 YAML nodes once its "
        "aliases (*name) are expanded; the limit (motionpred.framework.config.limits.MAX_YAML_NODES) guards against "
        "alias bombs\n"
    )
