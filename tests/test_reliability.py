"""Reliability and safety of a run: bounded inputs, config files that cannot act, one run per folder,
and one line (exit 2, no traceback) for every failure a user or the machine can cause.

Table-driven like tests/test_validation.py: each case is a command line and the exact last line on
stderr (a regular expression over the whole line). The app runs in this process
(``motionpred.framework.cli.main.main``) with ``hydra.run.dir=TMP``; ``DATA`` stands for a folder of prepared inputs,
which is also the ``--config-dir`` unless a case gives its own.
"""

from __future__ import annotations

import errno
import json
import os
import re
import socket
import subprocess
import sys
from pathlib import Path

import motionpred.framework.results.files as results
import numpy as np
import pytest
import yaml
from app_runner import run_app
from fast_sample import sampled
from motionpred.framework.cli.report import main as report_main
from motionpred.framework.config.input_files import file_problem
from motionpred.framework.config.limits import MAX_JOINTS, MAX_YAML_NODES
from motionpred.framework.config.yaml_bounds import check_yaml_text, expanded_nodes
from motionpred.framework.errors import UserError
from motionpred.framework.registry import REGISTRY
from motionpred.framework.results.aggregate import collect_summary
from motionpred.framework.run.run_lock import LOCK_FILE, FolderRefused, acquire, is_stale, release

REPO = Path(__file__).resolve().parents[1]
ARM_URDF = REPO / "conf" / "model" / "urdf" / "three_link_arm.urdf"
#: A quick job: the URDF example arm (three joints), well under a second.
JOB = ["model=urdf_example", "target=[30,-40,10]", "n_time=11", "plots=false"]
#: Nine aliases nested nine deep: 9^9 (387 million) strings once expanded, from under 400 bytes.
ALIAS_BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + level)}: &{chr(98 + level)} [{', '.join([f'*{chr(97 + level)}'] * 9)}]\n" for level in range(8)
)


def chain_urdf(joints: int) -> str:
    """A URDF chain of ``joints`` revolute joints, 1 cm apart."""
    links = "".join(f'<link name="l{index}"/>' for index in range(joints + 1))
    rows = "".join(
        f'<joint name="j{index}" type="revolute"><parent link="l{index - 1}"/><child link="l{index}"/>'
        f'<origin xyz="0.01 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
        f'velocity="1"/></joint>'
        for index in range(1, joints + 1)
    )
    return f'<robot name="chain">{links}{rows}</robot>'


def dh_model(joints: int) -> dict:
    """A DH model table of ``joints`` revolute joints."""
    return {
        "name": "dh",
        "label": "long",
        "tool": [0.0, 0.0, 0.0],
        "joints": [{"name": f"q{index}", "a": 1.0, "lower": -90.0, "upper": 90.0} for index in range(joints)],
    }


EXPERIMENTS = {
    # the tester's chain (a): a callable Hydra does not block, put into hydra.callbacks by a config file
    "copy_file": {
        "hydra": {
            "callbacks": {"steal": {"_target_": "shutil.copyfile", "src": "DATA/secret.txt", "dst": "DATA/stolen.txt"}}
        }
    },
    "truncate_file": {
        "hydra": {"callbacks": {"wipe": {"_target_": "builtins.open", "file": "DATA/keep.txt", "mode": "w"}}}
    },
    # the tester's chain (b): a config file allows _target_ itself, then uses it
    "allow_targets": {
        "allow_targets": True,
        "solver": {"_target_": "motionpred.plugins.solvers.interior_point.InteriorPointSolver"},
    },
    "log_elsewhere": {"hydra": {"job_logging": {"handlers": {"file": {"filename": "DATA/elsewhere.log"}}}}},
    "log_factory": {"hydra": {"job_logging": {"formatters": {"simple": {"()": "builtins.print"}}}}},
    "environment": {"hydra": {"job": {"env_set": {"MOTIONPRED_ALLOW_TARGETS": "1"}}}},
    "sweeper_target": {"hydra": {"sweeper": {"_target_": "os.system"}}},
}

CASES = [
    # bounded inputs, checked before anything of that size is built
    (
        ["n_time=10000000"],
        r"n_time must be at most 1000 \(motionpred\.framework\.config\.limits\.MAX_N_TIME\); got 10000000",
    ),
    (
        ["trajectory.n_coeffs=100000"],
        r"trajectory\.n_coeffs must be at most 100 \(motionpred\.framework\.config\.limits\.MAX_N_COEFFS\); got 100000",
    ),
    (
        ["model=long_dh"],
        rf"model long: {MAX_JOINTS + 1} joints; at most {MAX_JOINTS} are accepted "
        r"\(motionpred\.framework\.config\.limits\.MAX_JOINTS\)",
    ),
    (
        ["model.file=DATA/chain3000.urdf"],
        r"model urdf_example: file .*/chain3000\.urdf has 3000 joints; at most 150 are accepted "
        r"\(motionpred\.framework\.config\.limits\.MAX_URDF_FILE_JOINTS: the chain builder recurses once per joint\)",
    ),
    (
        ["--config-dir=DATA_bomb", "model=alias_bomb"],
        r"config file .*/model/alias_bomb\.yaml expands to more than 100000 YAML nodes once its "
        r"aliases \(\*name\) are expanded; the limit \(motionpred\.framework\.config\.limits\.MAX_YAML_NODES\) guards "
        r"against alias bombs",
    ),
    (
        ["target=[1e308,0,0]"],
        r"target must lie within 10000 cm of the base in each coordinate "
        r"\(motionpred\.framework\.config\.limits\.MAX_POSITION_CM\); got \[1e\+308, 0\.0, 0\.0\]",
    ),
    # regular files only, each other kind named as what it is
    (
        ["path=waypoints", "path.file=/dev/zero"],
        r"path\.file '/dev/zero' is a character device, not a regular file; give a CSV file with columns t,x,y,z \(cm\)",
    ),
    (["path=waypoints", "path.file=DATA"], r"path\.file '.*' is a directory, not a regular file; give a CSV file .*"),
    (
        ["path=waypoints", "path.file=DATA/waypoints.fifo"],
        r"path\.file '.*/waypoints\.fifo' is a FIFO \(named pipe\), "
        r"not a regular file; give a CSV file .*",
    ),
    (
        ["path=waypoints", "path.file=DATA/huge.csv"],
        r"path\.file '.*/huge\.csv' is 41943040 bytes, more than the limit of 33554432 bytes; give a CSV file .*",
    ),
    (["model.file=/dev/zero"], r"model urdf_example: file '/dev/zero' is a character device, not a regular file"),
    # files that do not read: one line, no traceback
    (
        ["model=tagged"],
        r"config file .*/model/tagged\.yaml is not valid YAML: could not determine a constructor for "
        r"the tag 'tag:yaml\.org,2002:python/object/apply:os\.system' \(line 1, column 7\)",
    ),
    (["model=broken"], r"config file .*/model/broken\.yaml is not valid YAML: .* \(line 3, column 1\)"),
    (
        ["model.file=DATA/latin1.urdf"],
        r"model urdf_example: file .*/latin1\.urdf is not UTF-8 text \(byte 0xe9 at offset \d+\); save it as UTF-8 or "
        r"declare its encoding, e\.g\. <\?xml version=\"1\.0\" encoding=\"ISO-8859-1\"\?>",
    ),
    # command lines Hydra refuses with a traceback of its own
    (
        ["-m", "--cfg=job"],
        r"--multirun and --cfg cannot be given together; give one of --run, --multirun, --cfg, "
        r"--info and --shell-completion",
    ),
    # config files cannot act: outside conf/, a file may set under hydra only the allowlist's keys
    (
        ["+experiment=copy_file"],
        r"hydra\.callbacks\.steal\._target_: 'shutil\.copyfile' "
        r"comes from a config file outside motionpred's conf/, which may set under hydra only the keys listed in "
        r"docs/safety\.md \(sweeper params over project fields, numeric sweeper and launcher options\); set it on the "
        r"command line if you trust it",
    ),
    (["+experiment=truncate_file"], r"hydra\.callbacks\.wipe\._target_: 'builtins\.open' comes from .*"),
    (["-m", "+experiment=copy_file"], r"hydra\.callbacks\.steal\._target_: 'shutil\.copyfile' comes from .*"),
    (
        ["+experiment=allow_targets"],
        r"allow_targets: true comes from a config file and is refused: only the command "
        r"line \(allow_targets=true\) or the environment \(MOTIONPRED_ALLOW_TARGETS=1\) may "
        r"allow _target_",
    ),
    (["+experiment=log_elsewhere"], r"hydra\.job_logging\.handlers\.file\.filename: '.*/elsewhere\.log' comes from .*"),
    (["+experiment=log_factory"], r"hydra\.job_logging\.formatters\.simple\.\(\): 'builtins\.print' comes from .*"),
    (
        ["+experiment=environment"],
        r"hydra\.job\.env_set\.MOTIONPRED_ALLOW_TARGETS: '1' "
        r"comes from a config file outside motionpred's conf/, which may set under hydra only the keys listed in "
        r"docs/safety\.md \(sweeper params over project fields, numeric sweeper and launcher options\); set it on the "
        r"command line if you trust it",
    ),
    (["-m", "+experiment=environment,allow_targets"], r"hydra\.job\.env_set\.MOTIONPRED_ALLOW_TARGETS: '1' comes .*"),
    (["+experiment=sweeper_target"], r"hydra\.sweeper\._target_: 'os\.system' comes from .*"),
]


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    """A config folder (model/, experiment/) and the input files of the cases."""
    folder = tmp_path_factory.mktemp("reliability")
    (folder / "model").mkdir()
    (folder / "experiment").mkdir()
    (folder / "model" / "long_dh.yaml").write_text(yaml.safe_dump(dh_model(MAX_JOINTS + 1)), encoding="utf-8")
    bomb = folder.with_name(f"{folder.name}_bomb")  # a folder of its own: every file of a config folder is checked
    (bomb / "model").mkdir(parents=True)
    (bomb / "model" / "alias_bomb.yaml").write_text(ALIAS_BOMB, encoding="utf-8")
    (folder / "model" / "tagged.yaml").write_text("name: !!python/object/apply:os.system [echo]\n", encoding="utf-8")
    (folder / "model" / "broken.yaml").write_text("name: dh\nlabel: [arm\n", encoding="utf-8")
    for name, content in EXPERIMENTS.items():
        text = "# @package _global_\n" + yaml.safe_dump(content).replace("DATA", str(folder))
        (folder / "experiment" / f"{name}.yaml").write_text(text, encoding="utf-8")
    (folder / "chain3000.urdf").write_text(chain_urdf(3000), encoding="utf-8")
    arm = ARM_URDF.read_text(encoding="utf-8")
    (folder / "latin1.urdf").write_bytes(arm.replace("<!--", "<!-- café", 1).encode("latin-1"))
    os.mkfifo(folder / "waypoints.fifo")
    with open(folder / "huge.csv", "wb") as handle:
        handle.truncate(40 * 2**20)  # sparse: 40 MiB of NUL bytes that take no disk
    (folder / "secret.txt").write_text("secret", encoding="utf-8")
    (folder / "keep.txt").write_text("keep me", encoding="utf-8")
    return folder


@pytest.mark.parametrize("args, message", sampled(CASES, [" ".join(args) for args, _ in CASES]))
def test_each_failure_is_one_line_and_exit_2(args: list[str], message: str, data: Path, tmp_path: Path, capsys) -> None:
    args = [arg.replace("DATA", str(data)) for arg in args]
    options = [arg for arg in args if arg.startswith("-")]
    overrides = [arg for arg in args if not arg.startswith("-")]
    if not any(option.startswith("--config-dir") for option in options):
        options.append(f"--config-dir={data}")
    status, _, stderr = run_app([*options, *JOB, *overrides], tmp_path / "run", capsys)
    assert status == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert re.fullmatch(rf"motionpred: error: {message}", lines[0]), lines[0]


def test_the_testers_chains_write_nothing(data: Path, tmp_path: Path, capsys) -> None:
    for experiment in ("copy_file", "truncate_file"):
        status, _, _ = run_app(
            [f"--config-dir={data}", *JOB, f"+experiment={experiment}"], tmp_path / experiment, capsys
        )
        assert status == 2
    assert not (data / "stolen.txt").exists()
    assert (data / "keep.txt").read_text(encoding="utf-8") == "keep me"
    assert not (tmp_path / "copy_file").exists()  # refused before the run took its folder


@pytest.mark.slow
def test_the_command_line_may_still_allow_what_a_file_may_not(data: Path, tmp_path: Path, capsys, monkeypatch) -> None:
    args = [f"--config-dir={data}", *JOB, "+experiment=allow_targets"]
    status, stdout, stderr = run_app([*args, "allow_targets=true"], tmp_path / "command_line", capsys)
    assert status == 0, stderr
    assert json.loads((tmp_path / "command_line" / "result.json").read_text())["status"] in ("success", "not_converged")
    monkeypatch.setenv("MOTIONPRED_ALLOW_TARGETS", "1")
    status, _, stderr = run_app(args, tmp_path / "environment", capsys)
    assert status == 0, stderr


@pytest.mark.slow
def test_a_process_prints_no_traceback(data: Path, tmp_path: Path) -> None:
    environment = {key: value for key, value in os.environ.items() if key != "HYDRA_FULL_ERROR"}
    for args in (["-m", "--cfg", "job"], [f"--config-dir={data}", "model=tagged"]):
        completed = subprocess.run(
            [sys.executable, "-m", "motionpred.framework", *args, f"hydra.run.dir={tmp_path}"],
            capture_output=True,
            text=True,
            cwd=REPO,
            timeout=300,
            env=environment,
        )
        assert completed.returncode == 2
        assert completed.stderr.startswith("motionpred: error: ") and completed.stderr.count("\n") == 1
        assert "Traceback" not in completed.stderr


# --- output folders that cannot be written -----------------------------------------------------------------


def test_an_output_folder_that_cannot_be_made(tmp_path: Path, capsys) -> None:
    (tmp_path / "a_file").write_text("", encoding="utf-8")
    status, _, stderr = run_app(JOB, tmp_path / "a_file" / "run", capsys)
    assert status == 2
    assert stderr == f"motionpred: error: hydra.run.dir: cannot create {tmp_path / 'a_file' / 'run'}: Not a directory\n"


@pytest.mark.slow
def test_a_full_disk_is_one_line(tmp_path: Path, capsys, monkeypatch) -> None:
    def full(path, write, mode="w"):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(results, "write_atomic", full)
    status, _, stderr = run_app(JOB, tmp_path, capsys)
    assert status == 2
    assert stderr == f"motionpred: error: cannot write {tmp_path / 'trajectory.csv'}: No space left on device\n"


# --- one run, one folder -----------------------------------------------------------------------------------


def stamps(folder: Path) -> dict[str, tuple[int, bytes]]:
    """(mtime in ns, content) of every file below ``folder``."""
    return {
        str(path.relative_to(folder)): (path.stat().st_mtime_ns, path.read_bytes())
        for path in sorted(folder.rglob("*"))
        if path.is_file()
    }


@pytest.mark.slow
def test_a_folder_holding_another_run_is_refused(tmp_path: Path, capsys) -> None:
    status, _, stderr = run_app(JOB, tmp_path, capsys)
    assert status == 0, stderr
    record = json.loads((tmp_path / "result.json").read_text())
    assert np.allclose(record["target"], [30.0, -40.0, 10.0]) and len(record["config_digest"]) == 64
    kept = stamps(tmp_path)
    status, _, stderr = run_app([*JOB, "target=[41,-55,32]"], tmp_path, capsys)
    assert status == 2
    assert stderr == (
        f"motionpred: error: hydra.run.dir: {tmp_path} already holds another run (its .hydra/config.yaml "
        f"is another config); give another hydra.run.dir, or leave it out for a new folder\n"
    )
    assert stamps(tmp_path) == kept
    status, _, stderr = run_app(JOB, tmp_path, capsys)  # the same run again may use its folder
    assert status == 0, stderr


@pytest.mark.slow
def test_a_live_lock_is_refused_and_a_stale_one_taken_over(tmp_path: Path, capsys) -> None:
    host = socket.gethostname()
    with subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"]) as live:
        try:
            tmp_path.mkdir(exist_ok=True)
            (tmp_path / LOCK_FILE).write_text(json.dumps({"pid": live.pid, "host": host, "started_at": "then"}))
            status, _, stderr = run_app(JOB, tmp_path, capsys)
            assert status == 2
            assert stderr == (
                f"motionpred: error: hydra.run.dir: {tmp_path} is in use by the live run pid {live.pid} "
                f"on host {host} (since then; lock file {tmp_path / LOCK_FILE}); give another "
                f"hydra.run.dir, or leave it out for a new folder\n"
            )
            assert not (tmp_path / ".hydra").exists()
        finally:
            live.kill()
    live.wait()
    assert is_stale({"pid": live.pid, "host": host})
    assert not is_stale({"pid": live.pid, "host": f"not-{host}"})  # another host's pid cannot be checked
    status, _, stderr = run_app(JOB, tmp_path, capsys)
    assert status == 0, stderr
    assert not (tmp_path / LOCK_FILE).exists()  # given back at the end


@pytest.mark.slow
def test_a_lock_is_exclusive(tmp_path: Path) -> None:
    lock = acquire(tmp_path, "hydra.run.dir")
    holder = json.loads(lock.read_text())
    assert holder["pid"] == os.getpid() and holder["host"] == socket.gethostname()
    with subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"]) as other:
        try:
            lock.write_text(json.dumps({**holder, "pid": other.pid}))
            with pytest.raises(FolderRefused, match=rf"is in use by the live run pid {other.pid} "):
                acquire(tmp_path, "hydra.run.dir")
            release(lock)  # not this process's lock: kept
            assert lock.exists()
        finally:
            other.kill()


def test_default_folders_do_not_collide() -> None:
    from hydra import compose, initialize_config_dir
    from motionpred.framework.config.loading import CONF_DIR
    from motionpred.framework.run.run_lock import register_resolver

    register_resolver()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        configs = [compose(config_name="config", return_hydra_config=True) for _ in range(2)]
    first, second = (str(config.hydra.run.dir) for config in configs)
    # a new random suffix for each composition, so that two runs started in the same second differ too
    assert first.rsplit("-", 1)[1] != second.rsplit("-", 1)[1]
    assert re.fullmatch(r"outputs/\d{4}-\d\d-\d\d/\d\d-\d\d-\d\d-[0-9a-f]{6}", first)
    assert str(configs[0].hydra.run.dir) == first  # one config, one name
    assert re.fullmatch(r"multirun/\d{4}-\d\d-\d\d/\d\d-\d\d-\d\d-[0-9a-f]{6}", str(configs[0].hydra.sweep.dir))


@pytest.mark.slow
def test_a_second_sweep_into_one_folder_is_refused(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "sweep"
    status, stdout, stderr = run_app(["-m", *JOB, "n_time=11,12", f"hydra.sweep.dir={sweep}"], tmp_path, capsys)
    assert status == 0, stderr
    assert "[2/2]" in stdout
    kept = stamps(sweep)
    status, _, stderr = run_app(["-m", *JOB, "n_time=13,14,15", f"hydra.sweep.dir={sweep}"], tmp_path, capsys)
    assert status == 2
    assert re.fullmatch(
        rf"motionpred: error: hydra\.sweep\.dir: {re.escape(str(sweep))} already holds another sweep "
        r"\(begun [0-9T:+-]+, overrides .*n_time=11,12.*\); give another hydra\.sweep\.dir, or leave "
        r"it out for a new folder\n",
        stderr,
    ), stderr
    assert stamps(sweep) == kept
    status, stdout, stderr = run_app(
        ["-m", *JOB, "n_time=11,12", f"hydra.sweep.dir={sweep}", "resume=true"], tmp_path, capsys
    )
    assert status == 0, stderr
    assert stdout.count("motionpred: resume: skipped") == 2


def test_the_summary_takes_the_target_from_result_json(tmp_path: Path) -> None:
    job = tmp_path / "0"
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "overrides.yaml").write_text("- target=[30,-30,10]\n", encoding="utf-8")
    (job / ".hydra" / "config.yaml").write_text("target: [30, -30, 10]\n", encoding="utf-8")
    (job / "result.json").write_text(
        json.dumps({"status": "error", "success": False, "message": "m", "target": [41.0, -55.0, 32.0]}),
        encoding="utf-8",
    )
    row = collect_summary(tmp_path).iloc[0]
    assert (row["target_x"], row["target_y"], row["target_z"]) == (41.0, -55.0, 32.0)


# --- files, YAML, URDF -------------------------------------------------------------------------------------


def test_what_a_path_is(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe")
    (tmp_path / "five.txt").write_text("12345", encoding="utf-8")
    assert file_problem(tmp_path / "absent", 10) == "does not exist"
    assert file_problem(tmp_path, 10) == "is a directory, not a regular file"
    assert file_problem(tmp_path / "pipe", 10) == "is a FIFO (named pipe), not a regular file"
    assert file_problem(Path("/dev/null"), 10) == "is a character device, not a regular file"
    assert file_problem(tmp_path / "five.txt", 4) == "is 5 bytes, more than the limit of 4 bytes"
    assert file_problem(tmp_path / "five.txt", 5) is None


def test_yaml_nodes_are_counted_with_aliases_expanded() -> None:
    # root mapping, key a, list a, 1, 2, key b, mapping b, key c, 3: nine nodes
    assert expanded_nodes(yaml.compose("a: [1, 2]\nb: {c: 3}"), 100) == 9
    # x: the list and its 2 items (3 nodes) counted at its anchor and again at each of 2 aliases
    assert expanded_nodes(yaml.compose("x: &l [1, 2]\ny: [*l, *l]"), 100) == 1 + 1 + 3 + 1 + 1 + 2 * 3
    with pytest.raises(UserError, match=r"^bomb expands to more than 100000 YAML nodes"):
        check_yaml_text("bomb", ALIAS_BOMB)
    with pytest.raises(UserError, match=r"^loop is not valid YAML: an alias refers to a node that contains it$"):
        check_yaml_text("loop", "a: &a [*a]\n")
    check_yaml_text("fine", ALIAS_BOMB.split("\n")[0], max_nodes=MAX_YAML_NODES)


def test_a_standard_urdf_with_an_encoding_declaration_loads(tmp_path: Path) -> None:
    text = ARM_URDF.read_text(encoding="utf-8")
    assert text.startswith('<?xml version="1.0"?>')
    declared = tmp_path / "declared.urdf"
    declared.write_text(
        text.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="utf-8"?>', 1), encoding="utf-8"
    )
    latin = tmp_path / "latin.urdf"
    latin.write_bytes(
        text.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="ISO-8859-1"?>', 1)
        .replace("<!--", "<!-- café", 1)
        .encode("latin-1")
    )
    base = {"name": "urdf", "label": "arm", "base_link": "torso", "tip_link": "hand"}
    reference = REGISTRY.create("model", {**base, "file": str(ARM_URDF)})
    q = np.array([0.3, -0.2, 5.0])
    for path in (declared, latin):
        model = REGISTRY.create("model", {**base, "file": str(path)})
        assert np.array_equal(model.fk(q), reference.fk(q))


# --- messages with units, and the report ------------------------------------------------------------------


def test_a_violated_constraint_is_given_with_its_unit() -> None:
    from hydra import compose, initialize_config_dir
    from motionpred.framework.config.loading import CONF_DIR, plain
    from motionpred.framework.run.pipeline import build_plugins, build_problem
    from motionpred.framework.solver import SolverOutcome, SolveStatus, make_result

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = plain(compose(config_name="config", overrides=JOB))
    problem, _, _ = build_problem(config, build_plugins(config))
    z = np.zeros(problem.n_design)
    gap = float(np.max(problem.distance_constraints(z)[0]))
    assert gap > 0  # zero coefficients leave the hand far off the path
    result = make_result(problem, SolverOutcome(z, SolveStatus.CONVERGED, "converged", 1, 1), 0.0)
    assert not result.success
    assert result.message == f"converged; but a constraint is violated by {gap:.3g} cm^2 (||hand - path||^2 above eps)"


def test_the_report_of_an_empty_trajectory_is_one_line(tmp_path: Path, capsys) -> None:
    job = tmp_path / "0"
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "overrides.yaml").write_text("[]\n", encoding="utf-8")
    (job / "result.json").write_text('{"status": "success", "metrics": {}}', encoding="utf-8")
    (job / "trajectory.csv").write_text("", encoding="utf-8")
    assert report_main([str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"motionpred-report: error: SWEEP_DIR: {job / 'trajectory.csv'} cannot be read "
        f"as a trajectory table (No columns to parse from file); run that job again "
        f"(or remove its folder)\n"
    )
