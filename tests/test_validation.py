"""Every user mistake ends the run with one line naming the field, the value and what is accepted, exit 2.

Table-driven: each case is the command line of a bad run and the exact message (a regular
expression over the whole stderr line). The app runs in this process (``motionpred.framework.cli.main.main``
with ``sys.argv`` set), as ``motionpred ... hydra.run.dir=TMP`` would; two cases run as real
processes to check the exit status and that no traceback is printed (unless HYDRA_FULL_ERROR=1).

Model tables a user writes come in through Hydra's own ``--config-dir DIR``: ``DIR/model/NAME.yaml``
is then the option ``model=NAME``, beside the built-in ones.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from app_runner import run_app
from fast_sample import sampled
from motionpred.framework.cli.errors import config_dirs

REPO = Path(__file__).resolve().parents[1]
#: A two-link planar arm in the x-y plane (links 30 and 20 cm): it reaches 50 cm at most.
ARM = {
    "name": "dh",
    "label": "arm2",
    "tool": [0.0, 0.0, 0.0],
    "joints": [
        {"name": "shoulder", "type": "revolute", "a": 30.0, "lower": -90.0, "upper": 90.0},
        {"name": "elbow", "type": "revolute", "a": 20.0, "lower": -150.0, "upper": 150.0},
    ],
}
WAYPOINTS = {
    "missing_columns.csv": "a,b\n1,2\n",
    "nan.csv": "t,x,y,z\n0,1,2,3\n0.5,nan,3,4\n1,3,3,3\n",
    "one_row.csv": "t,x,y,z\n0,1,2,3\n",
    "not_increasing.csv": "t,x,y,z\n0,1,2,3\n1,2,3,4\n1,3,3,3\n",
}


def arm_with(joint: int | None = None, **changes) -> dict:
    """ARM with ``changes`` in joint ``joint`` (or at the top level when None)."""
    model = json.loads(json.dumps(ARM))
    target = model if joint is None else model["joints"][joint]
    for key, value in changes.items():
        if value is None:
            target.pop(key)
        else:
            target[key] = value
    return model


MODELS = {
    "arm2": ARM,
    "ragged": arm_with(1, upper=None),
    "ball_joint": arm_with(0, type="spherical"),
    "crossed_limits": arm_with(0, lower=30.0, upper=10.0),
    "bent_neutral": arm_with(1, neutral=170.0),
    "nan_length": arm_with(0, a=float("nan")),
    "infinite_limit": arm_with(1, upper=float("inf")),
    "typo_field": arm_with(0, uper=90.0),
    "text_length": arm_with(1, a="long"),
    "no_rows": arm_with(joints="shoulder"),
    "short_tool": arm_with(tool=[0.0, 0.0]),
    "negative_weight": arm_with(0, weight=-1.0),
}
KNOWN_SOLVERS = r"(?=.*\bpenalty\b)(?=.*\bsqp\b)"

CASES = [
    # unknown plugin names: the known ones are listed
    (["solver=foo"], rf"solver: unknown option 'foo'; known: {KNOWN_SOLVERS}.*"),
    (
        ["objective=[displacement,foo]"],
        r"objective: unknown option 'foo'; known: (?=.*\bdiscomfort\b)(?=.*\bdisplacement\b)(?=.*\bjerk\b).*",
    ),
    (["objective=[foo]"], r"objective: unknown option 'foo'; known: (?=.*\bdisplacement\b)(?=.*\bmy_displacement\b).*"),
    (["model=santos99"], r"model: unknown option 'santos99'; known: (?=.*\bsantos15\b)(?=.*\bsantos21\b).*"),
    (["solver.name=foo"], rf"solver: unknown plugin 'foo'; known: {KNOWN_SOLVERS}.*"),
    (
        ["+solver._target_=os.system"],
        r"solver: _target_ 'os\.system' is refused: motionpred builds only registered plugins, chosen by 'name:' "
        r"\(list them with motionpred-plugins\); set allow_targets=true to let a plugin node name its class by _target_",
    ),
    # fields that do not exist, overrides that do not parse
    (
        ["+solver.maxiter=5"],
        r"solver\.interior_point: unknown field\(s\) 'maxiter'; accepted: tol, max_iter, acceptable_tol, acceptable_iter, mu_init, bound_push, mu_linear_decrease_factor, barrier_tol_factor",
    ),
    (
        ["n_tme=3"],
        r"n_tme: no such config field; known here: model, path, .*\bn_time\b.* \(to add a new field, write \+n_tme=3\)",
    ),
    (
        ["n_time=["],
        r"cannot parse the override 'n_time=\[': no viable alternative at input '\['; see https://hydra\.cc/.*",
    ),
    # wrong types and out-of-range numbers
    (["n_time=1"], r"n_time must be an integer >= 2; got 1"),
    (["n_time=abc"], r"n_time must be an integer >= 2; got 'abc'"),
    (["eps=-1e-4"], r"eps must be a number > 0; got -0\.0001"),
    (["strategy.restarts=-1"], r"strategy\.restarts must be an integer >= 0; got -1"),
    (["strategy.restart_scale=0"], r"strategy\.restart_scale must be a number > 0; got 0"),
    (["restarts=2"], r"restarts was renamed strategy\.restarts: write strategy\.restarts=2; see docs/solvers\.md"),
    (["solver=sqp"], r"solver=sqp is now solver=interior_point \(one solver per algorithm: .*; see docs/solvers\.md"),
    (["target=abc"], r"target must be 3 numbers \(cm\); got 'abc'"),
    (["target=[1,2]"], r"target must be 3 finite numbers \(cm\); got \[1, 2\]"),
    (
        ["trajectory.n_coeffs=5"],
        r"trajectory\.n_coeffs must be an integer >= 6 for degree 3 with zero_end_velocity=true; got 5",
    ),
    (
        ["trajectory.n_coeffs=3", "trajectory.zero_end_velocity=false"],
        r"trajectory\.n_coeffs must be an integer >= 4 for degree 3 with fixed ends; got 3",
    ),
    (["trajectory.n_coeffs=8.5"], r"trajectory\.n_coeffs must be an integer; got 8\.5"),
    (["trajectory.zero_end_velocity=maybe"], r"trajectory\.zero_end_velocity must be true or false; got 'maybe'"),
    (["objective.displacement.weight=-1"], r"objective\.displacement\.weight must be a number >= 0; got -1"),
    (["solver.max_iter=0"], r"solver\.max_iter must be an integer >= 1; got 0"),
    (
        ["solver=sqp", "solver.library=snopt"],
        r"solver\.library 'snopt' is not known; accepted: interior_point, gauss_newton, ipopt, nlopt, scipy",
    ),
    (
        ["initial_posture=sitting"],
        r"initial_posture 'sitting' is not known for santos21; accepted: zeros, neutral, predict, rest, hanging "
        r"or a list of 21 joint values \(deg, cm\)",
    ),
    (["plots=maybe"], r"plots must be true or false; got 'maybe'"),
    (["resume=1"], r"resume must be true or false; got 1"),
    (["allow_targets=yes"], r"allow_targets must be true or false; got 'yes'"),
    # malformed model tables (in DIR/model/NAME.yaml, given by --config-dir DIR model=NAME)
    (["model=ragged"], r"model arm2: joint 'elbow': field 'upper' is missing"),
    (
        ["model=ball_joint"],
        r"model arm2: joint 'shoulder': type 'spherical' is not known; accepted: revolute, prismatic",
    ),
    (["model=crossed_limits"], r"model arm2: joint 'shoulder': lower \(30 deg\) must be below upper \(10 deg\)"),
    (["model=bent_neutral"], r"model arm2: joint 'elbow': neutral 170 deg lies outside the limits \[-150, 150\]"),
    (["model=nan_length"], r"model arm2: joint 'shoulder': a must be finite; got nan"),
    (["model=infinite_limit"], r"model arm2: joint 'elbow': upper must be finite; got inf"),
    (
        ["model=typo_field"],
        r"model arm2: joints\[0\]: unknown field\(s\) uper; accepted: a, alpha, d, lower, name, neutral, part, theta, "
        r"type, upper, weight",
    ),
    (["model=text_length"], r"model arm2: joint 'elbow': a must be a number; got 'long'"),
    (["model=no_rows"], r"model\.joints must be a list; got 'shoulder'"),
    (["model=short_tool"], r"model arm2: tool must be 3 finite numbers; got \[0\.0, 0\.0\]"),
    (["model=negative_weight"], r"model arm2: joint 'shoulder': weight must be >= 0; got -1"),
    (["model=arm2", "model.joints.0.lower=abc"], r"model arm2: joint 'shoulder': lower must be a number; got 'abc'"),
    # a target out of reach: the closest distance is reported (the arm reaches 50 cm; the target is 100 cm away)
    (
        ["model=arm2", "target=[100,0,0]"],
        r"target \[100\.0, 0\.0, 0\.0\] cm is out of reach of model arm2: the closest the hand gets within the joint "
        r"limits is 50 cm \(eps allows [0-9.e-]+ cm\)",
    ),
    # a path that moves at its ends, with a trajectory that holds the joints still there (|target - start| = 56.7 cm
    # for the linear path from the hand at the all-zero posture of santos21 to the default target)
    (
        ["path=linear", "n_time=11"],
        r"path=linear moves the hand at 56\.7 cm per unit time at its start, but trajectory=bspline holds every joint "
        r"still there \(zero end velocities\), so the hand cannot follow it within sqrt\(eps\) = 0\.1 mm; set "
        r"trajectory=bspline trajectory\.zero_end_velocity=false, or path=minimum_jerk \(which starts and ends at rest\)",
    ),
    (
        ["trajectory=poly6", "path=linear", "n_time=11"],
        r"path=linear moves the hand at 56\.7 cm per unit time at its "
        r"start, but trajectory=poly6 holds every joint still there .*",
    ),
    # waypoint files
    (
        ["path=waypoints"],
        r"path\.file is required but not set \(it is \?\?\? in its config\); give it on the command "
        r"line, e\.g\. path\.file=VALUE",
    ),
    (
        ["path=waypoints", "path.file=DATA/absent.csv"],
        r"path\.file '.*/absent\.csv' does not exist; give a CSV file with columns t,x,y,z \(cm\)",
    ),
    (
        ["path=waypoints", "path.file=DATA/missing_columns.csv"],
        r"path\.file '.*/missing_columns\.csv' lacks column\(s\) t, x, y, z; the header must name t,x,y,z",
    ),
    (
        ["path=waypoints", "path.file=DATA/nan.csv"],
        r"path\.file '.*/nan\.csv': line 3 has a missing, non-numeric or NaN value; every t,x,y,z must be a number",
    ),
    (
        ["path=waypoints", "path.file=DATA/one_row.csv"],
        r"path\.file '.*/one_row\.csv' has 1 waypoint\(s\); at least 2 are needed",
    ),
    (
        ["path=waypoints", "path.file=DATA/not_increasing.csv"],
        r"path\.file '.*/not_increasing\.csv': t must increase strictly from row to row; line 4 does not",
    ),
    (
        ["path=waypoints", "path.file=DATA/nan.csv", "path.interpolation=spline"],
        r"path\.interpolation 'spline' is not known; accepted: linear, pchip, cubic",
    ),
    # URDF files
    (
        ["model=urdf_example", "model.file=DATA/absent.urdf"],
        r"model urdf_example: file '.*/absent\.urdf' does not exist \(looked for .*absent\.urdf\)",
    ),
    (
        ["model=urdf_example", "model.tip_link=finger"],
        r"model urdf_example: tip_link 'finger' is not a link of three_link_arm\.urdf; links: torso, shoulder, upper_arm, "
        r"forearm, hand",
    ),
    (
        ["model=urdf_example", "model.length_unit=inch"],
        r"model urdf_example: length_unit 'inch' is not known; accepted: m, dm, cm, mm",
    ),
    (["--config-dir=DATA/absent"], r"Additional config directory '.*/absent' not found"),
]


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    """A folder with the model tables (model/NAME.yaml), waypoint files and an objective option of the cases."""
    folder = tmp_path_factory.mktemp("inputs")
    (folder / "model").mkdir()
    for name, table in MODELS.items():
        (folder / "model" / f"{name}.yaml").write_text(yaml.safe_dump(table, sort_keys=False), encoding="utf-8")
    for name, text in WAYPOINTS.items():
        (folder / name).write_text(text, encoding="utf-8")
    (folder / "objective").mkdir()  # an objective option of the user's folder: listed beside the built-in ones
    (folder / "objective" / "my_displacement.yaml").write_text("name: displacement\nweight: 2.0\n", encoding="utf-8")
    return folder


@pytest.mark.parametrize("args, message", sampled(CASES, [" ".join(args) for args, _ in CASES]))
def test_bad_input_is_one_line_and_exit_2(args: list[str], message: str, data: Path, tmp_path: Path, capsys) -> None:
    args = [arg.replace("DATA", str(data)) for arg in args]
    options = [arg for arg in args if arg.startswith("--")] or [f"--config-dir={data}"]
    overrides = [arg for arg in args if not arg.startswith("--")]
    status, _, stderr = run_app([*options, "plots=false", *overrides], tmp_path / "run", capsys)
    assert status == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert re.fullmatch(rf"motionpred: error: {message}", lines[0]), lines[0]


def test_config_dirs_of_a_command_line() -> None:
    # the folders whose options an unknown-option message lists beside the built-in ones
    assert config_dirs(["-cd", "A", "--config-dir", "B", "--config-dir=C", "model=x", "-cd"]) == ["A", "B", "C"]


def test_a_job_error_is_recorded_in_result_json(data: Path, tmp_path: Path, capsys) -> None:
    status, _, stderr = run_app([f"--config-dir={data}", "model=crossed_limits"], tmp_path, capsys)
    assert status == 2
    record = json.loads((tmp_path / "result.json").read_text())
    assert record["status"] == "error" and record["success"] is False
    assert record["message"] == "model arm2: joint 'shoulder': lower (30 deg) must be below upper (10 deg)"
    assert record["plugins"]["model"] == "arm2"


def test_a_solver_short_of_its_tolerance_is_a_warning_not_an_error(tmp_path: Path, capsys) -> None:
    status, stdout, stderr = run_app(
        [
            "solver.max_iter=1",
            "strategy.retries=0",
            "strategy.fallback=none",
            "strategy.path_fit=false",
            "n_time=11",
            "plots=false",
        ],
        tmp_path,
        capsys,
    )
    assert status == 0, stderr
    assert "motionpred: NOT CONVERGED: interior point stopped: 1 iterations without convergence" in stdout
    assert stderr.strip() == (
        "motionpred: warning: the solver stopped without meeting its tolerance: "
        "interior point stopped: 1 iterations without convergence"
    )
    record = json.loads((tmp_path / "result.json").read_text())
    assert record["status"] == "not_converged" and record["solver_status"] == "MAXITER_REACHED"
    assert record["message"] == "interior point stopped: 1 iterations without convergence"
    assert (tmp_path / "trajectory.csv").stat().st_size > 0


def run_process(args: list[str], tmp_path: Path, **env: str) -> subprocess.CompletedProcess:
    environment = {key: value for key, value in os.environ.items() if key not in ("HYDRA_FULL_ERROR",)}
    return subprocess.run(
        [sys.executable, "-m", "motionpred.framework", *args, f"hydra.run.dir={tmp_path}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        env={**environment, **env},
    )


@pytest.mark.slow
def test_a_real_process_exits_2_without_traceback(tmp_path: Path) -> None:
    for args, line in (
        (["solver=foo"], "solver: unknown option 'foo'"),
        (["eps=0"], "eps must be a number > 0; got 0"),
    ):
        completed = run_process(args, tmp_path)
        assert completed.returncode == 2
        assert completed.stderr.startswith(f"motionpred: error: {line}") and completed.stderr.count("\n") == 1
        assert "Traceback" not in completed.stderr


@pytest.mark.slow
def test_hydra_full_error_shows_the_traceback(tmp_path: Path) -> None:
    completed = run_process(["solver=foo"], tmp_path, HYDRA_FULL_ERROR="1")
    assert completed.returncode == 1
    assert "Traceback (most recent call last)" in completed.stderr
    assert "hydra.errors.MissingConfigException: In 'config': Could not find 'solver/foo'" in completed.stderr
    job = run_process(["eps=0"], tmp_path, HYDRA_FULL_ERROR="1")
    assert job.returncode == 2
    assert job.stderr.startswith("motionpred: error: eps must be a number > 0; got 0\nTraceback")
    assert "motionpred.framework.errors.UserError: eps must be a number > 0; got 0" in job.stderr
