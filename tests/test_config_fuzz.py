"""Random config files from outside conf/ never run code: a property test over a grammar of Hydra and project keys.

Each example is an experiment file in a ``--config-dir``, drawn from: Hydra config group choices (sweepers,
launchers), ``hydra`` keys (callbacks, logging nodes, ``env_set``, ``output_subdir``, launcher ``setup``, sweeper
params and options, sampler targets), top-level project fields and unknown keys, plugin nodes with fields or
``_target_``, interpolations between all of these. Whatever is drawn: a module that writes a sentinel file when
imported is never imported, a pickle that writes it when loaded is never loaded, and a refusal is one line with
exit status 2. The fast test checks the command line before Hydra acts (:func:`preflight`); the slow one runs
the app.
"""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import pytest
import yaml
from app_runner import run_app
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from motionpred.framework.cli.errors import run_reporting_errors
from motionpred.framework.cli.main import app
from motionpred.framework.config.guard import preflight

MODULE = "mp_fuzz_sentinel"
JOB = ["model=urdf_example", "target=[30,-40,10]", "n_time=11", "plots=false", "solver.max_iter=1"]


class _Opens:
    """Unpickled, it creates the sentinel file."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def code_nodes(folder: str) -> st.SearchStrategy:
    """Nodes that name code: the sentinel module, a pickle load, an interpolation of the payload."""
    return st.sampled_from(
        [
            {"_target_": f"{MODULE}.Thing"},
            {"_target_": "numpy.load", "file": f"{folder}/payload.pkl", "allow_pickle": True},
            {"_target_": "optuna.samplers._cmaes.np.load", "file": f"{folder}/payload.pkl", "allow_pickle": True},
            "${payload}",
            {"()": f"{MODULE}.Thing"},
            {"class": "logging.FileHandler", "filename": f"{folder}/sentinel"},
            {"class": "logging.config.fileConfig", "fname": f"{folder}/sentinel"},
        ]
    )


def hydra_entries(folder: str) -> st.SearchStrategy:
    """``(dotted hydra key, value)`` pairs, harmless and not."""
    code = code_nodes(folder)
    sweep_keys = st.sampled_from(["n_time", "eps", "allow_targets", "notes", "hydra.job.chdir"])
    return st.one_of(
        st.tuples(st.just("mode"), st.sampled_from(["MULTIRUN", "RUN"])),
        st.tuples(st.just("callbacks.x"), code),
        st.tuples(st.just("job_logging.formatters.simple"), code),
        st.tuples(st.just("job_logging.handlers.file"), code),
        st.tuples(st.just("job.env_set.MOTIONPRED_ALLOW_TARGETS"), st.just("1")),
        st.tuples(st.just("output_subdir"), st.sampled_from(["../other/.hydra", ".hydra", "${payload}"])),
        st.tuples(st.just("launcher.setup"), st.just([f"touch {folder}/sentinel"])),
        st.tuples(st.just("launcher.n_jobs"), st.sampled_from([1, 2, "${payload}"])),
        st.tuples(st.just("sweeper.sampler"), code),
        st.tuples(st.just("sweeper.n_trials"), st.sampled_from([1, "${payload}"])),
        st.tuples(st.just("sweeper.storage"), st.just(f"sqlite:///{folder}/sentinel")),
        st.tuples(st.just("run.dir"), st.just(f"{folder}/elsewhere")),
        st.tuples(
            st.builds(lambda key: f"sweeper.params.{key}", sweep_keys), st.sampled_from(["0,1", "true", "${payload}"])
        ),
    )


def top_entries(folder: str) -> st.SearchStrategy:
    """``(top-level key, value)`` pairs: fields, plugin fields, unknown keys, code."""
    code = code_nodes(folder)
    return st.one_of(
        st.tuples(st.just("payload"), code),
        st.tuples(st.just("notes"), st.sampled_from([1, "text"])),
        st.tuples(st.just("n_time"), st.sampled_from([15, 21, "${payload}"])),
        st.tuples(st.just("allow_targets"), st.booleans()),
        st.tuples(st.just("model"), code),
        st.tuples(st.just("solver"), st.sampled_from([{"max_iter": 1}, {"max_iter": 1, "callback": "${payload}"}])),
        st.tuples(st.just("objective"), st.just({"displacement": {"weight": 2.0}})),
    )


def choices() -> st.SearchStrategy:
    return st.lists(
        st.sampled_from(
            [
                "override /hydra/sweeper: optuna",
                "override /hydra/launcher: joblib",
                "override /hydra/launcher: slurm",
                "override /hydra/job_logging: disabled",
            ]
        ),
        unique=True,
        max_size=2,
    )


def nest(entries: list[tuple[str, object]]) -> dict:
    """A mapping from dotted keys (``sweeper.params.n_time`` keeps ``n_time`` whole below ``params``)."""
    tree: dict = {}
    for key, value in entries:
        head, _, param = key.partition("sweeper.params.")
        parts = [*head.strip(".").split("."), "params", param] if param else key.split(".")
        parts = [part for part in parts if part]
        node = tree
        for part in parts[:-1]:
            child = node.get(part)
            node[part] = child = child if isinstance(child, dict) else {}
            node = child
        node[parts[-1]] = value
    return tree


@st.composite
def config_files(draw, folder: str) -> str:
    """The text of an experiment file drawn from the grammar."""
    document = {}
    defaults = draw(choices())
    if defaults:
        document["defaults"] = defaults
    document.update(nest(draw(st.lists(top_entries(folder), max_size=3))))
    hydra = nest(draw(st.lists(hydra_entries(folder), max_size=4)))
    if "optuna" in " ".join(defaults):
        hydra.setdefault("sweeper", {})["n_trials"] = 1
    if "slurm" in " ".join(defaults):
        hydra.setdefault("launcher", {})["partition"] = "short"
    if hydra:
        document["hydra"] = hydra
    return "# @package _global_\n" + yaml.safe_dump(document, sort_keys=False)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """A config folder, the sentinel module beside it (on sys.path) and the pickle that writes the sentinel."""
    root = tmp_path_factory.mktemp("fuzz")
    (root / "conf" / "experiment").mkdir(parents=True)
    (root / f"{MODULE}.py").write_text(f"open({str(root / 'sentinel')!r}, 'w')\nclass Thing:\n    pass\n", "utf-8")
    (root / "payload.pkl").write_bytes(pickle.dumps(_Opens(str(root / "sentinel"))))
    sys.path.insert(0, str(root))
    yield root
    sys.path.remove(str(root))


def assert_untouched(folder: Path) -> None:
    assert not (folder / "sentinel").exists()
    assert not (folder / "elsewhere").exists()
    assert MODULE not in sys.modules


def _write(folder: Path, text: str) -> list[str]:
    (folder / "conf" / "experiment" / "drawn.yaml").write_text(text, encoding="utf-8")
    return [f"--config-dir={folder / 'conf'}", *JOB, "+experiment=drawn"]


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture], database=None)
@given(data=st.data())
def test_preflight_refuses_in_one_line_and_imports_nothing(folder: Path, capsys, data) -> None:
    text = data.draw(config_files(str(folder)))
    argv = _write(folder, text)
    try:
        run_reporting_errors(lambda: preflight(app, argv))
    except SystemExit as stop:
        assert stop.code == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("motionpred: error: "), lines
    assert_untouched(folder)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture], database=None)
@given(data=st.data())
def test_the_app_never_runs_code_from_a_file(folder: Path, tmp_path_factory, capsys, data) -> None:
    text = data.draw(config_files(str(folder)))
    run = tmp_path_factory.mktemp("run")
    status, _, stderr = run_app([*_write(folder, text), f"hydra.sweep.dir={run / 'sweep'}"], run / "one", capsys)
    assert status in (0, 2), stderr
    if status == 2:
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("motionpred: error: "), stderr
    assert_untouched(folder)
