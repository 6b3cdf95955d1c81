"""A config file from outside conf/ may set only the allowlist's keys: each known route to code is closed.

Each route is reproduced with a sentinel: a module that writes a file when it is imported, or a pickle that
writes a file when it is loaded, or a file that must keep its content. The run must end with one line and
exit status 2, the sentinel file must not exist (or keep its content) and the module must not be imported.
"""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import pytest
from app_runner import run_app
from motionpred.framework.cli.main import app
from motionpred.framework.config.allowlist import HYDRA_KEYS, declared_top_level, flatten
from motionpred.framework.config.guard import preflight
from motionpred.framework.config.settings import FIELDS
from motionpred.framework.errors import UserError

JOB = ["model=urdf_example", "target=[30,-40,10]", "n_time=11", "plots=false"]
SENTINEL_MODULE = "mp_sentinel_module"


class _Opens:
    """Unpickled, it opens (creates or truncates) ``path`` for writing."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


@pytest.fixture
def sentinel(tmp_path: Path, monkeypatch) -> Path:
    """A module ``mp_sentinel_module`` on sys.path that writes ``tmp_path/sentinel`` when imported; returns that
    file's path. A pickle that writes it too lies at ``tmp_path/notes.pkl``."""
    path = tmp_path / "sentinel"
    (tmp_path / f"{SENTINEL_MODULE}.py").write_text(
        f"open({str(path)!r}, 'w').write('imported')\nclass Arm:\n    pass\nclass Callback:\n    pass\n",
        encoding="utf-8",
    )
    (tmp_path / "notes.pkl").write_bytes(pickle.dumps(_Opens(path)))
    monkeypatch.syspath_prepend(str(tmp_path))
    return path


def experiment(tmp_path: Path, text: str, name: str = "outside") -> Path:
    """A config folder holding ``experiment/NAME.yaml`` (a global package) with ``text``; returns the folder."""
    folder = tmp_path / "conf"
    (folder / "experiment").mkdir(parents=True, exist_ok=True)
    (folder / "experiment" / f"{name}.yaml").write_text("# @package _global_\n" + text, encoding="utf-8")
    return folder


def refused(args: list[str], tmp_path: Path, capsys) -> str:
    """The one line a refused run prints (exit 2 asserted); the run folder must not have been made."""
    status, _, stderr = run_app(args, tmp_path / "run", capsys)
    lines = stderr.strip().splitlines()
    assert status == 2 and len(lines) == 1, stderr
    assert not (tmp_path / "run").exists()
    return lines[0]


def assert_untouched(sentinel: Path) -> None:
    assert not sentinel.exists()
    assert SENTINEL_MODULE not in sys.modules


def test_route_1_an_interpolation_into_the_callbacks(sentinel: Path, tmp_path: Path, capsys) -> None:
    folder = experiment(
        tmp_path,
        f"notes:\n  _target_: numpy.load\n  file: {tmp_path / 'notes.pkl'}\n  allow_pickle: true\n"
        "hydra:\n  callbacks:\n    notes: ${notes}\n",
    )
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith("motionpred: error: hydra.callbacks.notes: '${notes}' comes from a config file outside")
    assert_untouched(sentinel)


def test_route_2_the_optuna_sampler_prefix(sentinel: Path, tmp_path: Path, capsys) -> None:
    folder = experiment(
        tmp_path,
        "defaults:\n  - override /hydra/sweeper: optuna\n  - override /hydra/sweeper/sampler: cmaes\n"
        "hydra:\n  mode: MULTIRUN\n  sweeper:\n    sampler:\n      independent_sampler:\n"
        f"        _target_: optuna.samplers._cmaes.np.load\n        file: {tmp_path / 'notes.pkl'}\n"
        "        allow_pickle: true\n    params:\n      eps: 1.0e-4,2.0e-4\n",
    )
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith(
        "motionpred: error: hydra.sweeper.sampler.independent_sampler._target_: 'optuna.samplers._cmaes.np.load' "
        "comes from a config file outside"
    )
    assert_untouched(sentinel)


def test_route_3_allow_targets_through_the_sweepers_params(sentinel: Path, tmp_path: Path, capsys) -> None:
    folder = experiment(
        tmp_path,
        f"model:\n  _target_: {SENTINEL_MODULE}.Arm\nhydra:\n  mode: MULTIRUN\n  sweeper:\n    params:\n"
        "      allow_targets: 'true'\n",
    )
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line == (
        "motionpred: error: hydra.sweeper.params.allow_targets: a sweep from a config file may sweep only the "
        "project's fields and config groups; 'allow_targets' is not one (allow_targets is taken only from the "
        "command line or the environment)"
    )
    assert_untouched(sentinel)


def test_a_plugin_target_from_a_file_is_refused_before_it_is_imported(sentinel: Path, tmp_path: Path, capsys) -> None:
    folder = experiment(tmp_path, f"model:\n  _target_: {SENTINEL_MODULE}.Arm\n")
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith(f"motionpred: error: model: _target_ '{SENTINEL_MODULE}.Arm' is refused")
    assert_untouched(sentinel)


def test_route_4_a_primary_config_from_elsewhere(sentinel: Path, tmp_path: Path, capsys) -> None:
    evil = tmp_path / "somewhere"
    evil.mkdir()
    (evil / "evilmain.yaml").write_text(
        f"hydra:\n  job:\n    env_set:\n      MOTIONPRED_ALLOW_TARGETS: '1'\n  callbacks:\n    x:\n"
        f"      _target_: {SENTINEL_MODULE}.Callback\n",
        encoding="utf-8",
    )
    line = refused(["--config-name", "../../somewhere/evilmain", *JOB], tmp_path, capsys)
    assert line == (
        "motionpred: error: --config-name: '../../somewhere/evilmain' is refused: it may name only a primary "
        "config of motionpred's conf/ (config); add your own files with --config-dir DIR and choose them as "
        "+experiment=NAME"
    )
    assert_untouched(sentinel)


def test_a_primary_config_through_config_path_is_checked_too(sentinel: Path, tmp_path: Path, capsys) -> None:
    evil = tmp_path / "somewhere"
    evil.mkdir()
    (evil / "config.yaml").write_text(
        f"hydra:\n  callbacks:\n    x:\n      _target_: {SENTINEL_MODULE}.Callback\n", encoding="utf-8"
    )
    line = refused([f"--config-path={evil}"], tmp_path, capsys)
    assert "comes from a config file outside motionpred's conf/" in line
    assert_untouched(sentinel)


def test_route_5_slurm_setup_lines(tmp_path: Path, capsys) -> None:
    sentinel = tmp_path / "sentinel"
    folder = experiment(
        tmp_path,
        "defaults:\n  - override /hydra/launcher: slurm\n"
        f"hydra:\n  launcher:\n    partition: short\n    setup:\n      - touch {sentinel}\n",
    )
    line = refused(["-m", f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith(f"motionpred: error: hydra.launcher.setup: ['touch {sentinel}'] comes from a config file")
    assert not sentinel.exists()


@pytest.mark.parametrize(
    "node",
    [
        "formatters:\n      simple:\n        class: logging.FileHandler\n        format: KEEP\n        datefmt: w\n",
        "handlers:\n      file:\n        class: logging.config.fileConfig\n        fname: KEEP\n",
    ],
    ids=["file_handler_as_formatter", "file_config"],
)
def test_route_6_a_logging_node(node: str, tmp_path: Path, capsys) -> None:
    keep = tmp_path / "keep.txt"
    keep.write_text("keep me", encoding="utf-8")
    folder = experiment(tmp_path, "hydra:\n  job_logging:\n    " + node.replace("KEEP", str(keep)))
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith("motionpred: error: hydra.job_logging.")
    assert "comes from a config file outside motionpred's conf/" in line
    assert keep.read_text(encoding="utf-8") == "keep me"


def test_route_7_experimental_rerun(sentinel: Path, tmp_path: Path, capsys) -> None:
    line = refused(["--experimental-rerun", str(tmp_path / "notes.pkl")], tmp_path, capsys)
    assert line == (
        "motionpred: error: --experimental-rerun is refused: it unpickles the file it is given, which can run any "
        "code; run the job again with its overrides (its .hydra/overrides.yaml) instead"
    )
    assert_untouched(sentinel)


def test_output_subdir_and_env_set_from_a_file_are_refused(tmp_path: Path, capsys) -> None:
    folder = experiment(tmp_path, "hydra:\n  output_subdir: ../other_run/.hydra\n", "subdir")
    experiment(tmp_path, "hydra:\n  job:\n    env_set:\n      MOTIONPRED_ALLOW_TARGETS: '1'\n", "environment")
    for name, key in (
        ("subdir", "hydra.output_subdir: '../other_run/.hydra'"),
        ("environment", "hydra.job.env_set.MOTIONPRED_ALLOW_TARGETS: '1'"),
    ):
        line = refused([f"--config-dir={folder}", *JOB, f"+experiment={name}"], tmp_path, capsys)
        assert line.startswith(f"motionpred: error: {key} comes from a config file outside"), line


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_an_undeclared_top_level_field_is_refused(tmp_path: Path, capsys) -> None:
    folder = experiment(tmp_path, "notes: {a: 1}\n")
    line = refused([f"--config-dir={folder}", *JOB, "+experiment=outside"], tmp_path, capsys)
    assert line.startswith(
        "motionpred: error: notes: not a field of motionpred, which a config file from outside its conf/ may not add"
    )
    status, _, stderr = run_app([*JOB, "+notes=1", "solver.max_iter=1"], tmp_path / "own", capsys)
    assert status == 0, stderr  # the command line is the user's


def test_what_a_file_may_set_passes(tmp_path: Path) -> None:
    folder = experiment(
        tmp_path,
        "defaults:\n  - override /hydra/sweeper: optuna\n  - override /hydra/launcher: joblib\n"
        "n_time: 21\nobjective:\n  displacement:\n    weight: 2.0\n"
        "hydra:\n  mode: MULTIRUN\n  launcher:\n    n_jobs: 2\n  sweeper:\n    n_trials: 4\n    direction: minimize\n"
        "    sampler:\n      seed: 7\n    params:\n      eps: interval(1e-5, 1e-3)\n"
        "      objective.displacement.weight: 1,2\n",
    )
    preflight(app, [f"--config-dir={folder}", *JOB, "+experiment=outside"])  # no refusal


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_a_sweep_from_a_file_may_choose_experiments(tmp_path: Path) -> None:
    folder = experiment(tmp_path, "n_time: 21\n", "first")
    experiment(
        tmp_path, "hydra:\n  mode: MULTIRUN\n  sweeper:\n    params:\n      experiment: first,seed_poly6\n", "both"
    )
    preflight(app, [f"--config-dir={folder}", *JOB, "+experiment=both"])  # no refusal
    experiment(tmp_path, "notes: 1\n", "first")
    with pytest.raises(UserError, match=r"^notes: not a field of motionpred"):
        preflight(app, [f"--config-dir={folder}", *JOB, "+experiment=both"])  # each job's choice is checked


def test_a_sweep_value_must_resolve_to_plain_data(tmp_path: Path) -> None:
    folder = experiment(
        tmp_path,
        "hydra:\n  mode: MULTIRUN\n  sweeper:\n    params:\n      n_time: ${payload}\n",
    )
    with pytest.raises(UserError, match=r"^hydra\.sweeper\.params\.n_time: its value from a config file does not"):
        preflight(app, [f"--config-dir={folder}", *JOB, "+experiment=outside"])


def test_the_allowlist_names_declared_keys() -> None:
    assert set(FIELDS) | {"model", "path", "trajectory", "objective", "solver", "reach", "reach_targets"} <= set(
        declared_top_level()
    )
    assert not any(pattern.startswith(r"hydra\.callbacks") for pattern, _, _ in HYDRA_KEYS)
    assert flatten({"a": {"b": 1, "c": [1, {"d": 2}], "e": {}}}, "hydra") == {
        "hydra.a.b": 1,
        "hydra.a.c": [1, {"d": 2}],
        "hydra.a.e": {},
    }
