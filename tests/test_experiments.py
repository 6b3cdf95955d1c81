"""Every experiment overlay composes, its plugins instantiate, and each study sweeps what it says."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from motionpred.framework.config.loading import CONF_DIR, plain
from motionpred.framework.run.pipeline import build_plugins, build_problem
from motionpred.framework.run.sweep_callback import planned_jobs
from omegaconf import OmegaConf, open_dict

EXPERIMENTS = sorted(path.stem for path in (CONF_DIR / "experiment").glob("*.yaml"))


def composed(overrides: list[str]) -> tuple[dict, dict]:
    """The app's config and the Hydra config for ``overrides``, as plain containers."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    hydra = OmegaConf.to_container(config.hydra, resolve=False)
    with open_dict(config):
        del config["hydra"]
    return plain(config), hydra


def hydra_config(overrides: list[str]):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=overrides, return_hydra_config=True)


def test_the_experiments_are_the_studies_of_the_issue() -> None:
    assert EXPERIMENTS == [
        "compare_natural",
        "compare_seed",
        "load_effect",
        "motor_models",
        "natural",
        "predictive",
        "reach_distance",
        "reach_envelope",
        "seed_15dof_dot",
        "seed_21dof_sqp",
        "seed_poly6",
        "subject_effect",
        "sweep_coeffs",
        "sweep_targets",
        "tune_weights",
    ]
    for name in EXPERIMENTS:
        assert (CONF_DIR / "experiment" / f"{name}.yaml").read_text().startswith("# @package _global_")


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_and_instantiates(name: str) -> None:
    config, _ = composed([f"+experiment={name}"])
    plugins = build_plugins(config)
    assert plugins.model.dof in (15, 21)
    assert len(plugins.objectives) == len(config["objective"])


@pytest.mark.parametrize(
    "name, model, design_vars, objectives, solver",
    [
        (
            "seed_15dof_dot",
            "santos15",
            165,
            ["displacement", "inconsistency", "nonsmoothness", "path_penalty"],
            "levenberg_marquardt",
        ),
        ("seed_21dof_sqp", "santos21", 84, ["displacement"], "interior_point"),
        ("seed_poly6", "santos21", 21, ["displacement"], "interior_point"),
    ],
)
def test_seed_cases_build_the_seed_problems(
    name: str, model: str, design_vars: int, objectives: list[str], solver: str
) -> None:
    config, _ = composed([f"+experiment={name}"])
    problem, target, _ = build_problem(config, build_plugins(config))
    assert config["model"]["label"] == model
    assert list(config["objective"]) == objectives
    assert config["solver"]["name"] == solver
    assert problem.n_design == design_vars
    assert problem.n_time == 43
    assert target.tolist() == pytest.approx([41.0, -55.0, 32.0], abs=1e-9)
    if name == "seed_15dof_dot":
        assert config["objective"]["path_penalty"]["weight"] == 1000.0


def test_compare_seed_sweeps_the_three_seed_cases() -> None:
    _, hydra = composed(["+experiment=compare_seed"])
    cases = hydra["sweeper"]["params"]["experiment"].split(",")
    assert cases == ["seed_15dof_dot", "seed_21dof_sqp", "seed_poly6"]
    assert planned_jobs(hydra_config(["+experiment=compare_seed"])) == 3
    # What a job of the sweep composes: its `experiment=` override replaces compare_seed.
    config, _ = composed(["experiment=seed_15dof_dot", "+experiment=compare_seed"])
    assert config["model"]["label"] == "santos15" and config["solver"]["name"] == "levenberg_marquardt"


def test_sweep_coeffs_crosses_5_to_15_coefficients_with_both_solvers() -> None:
    config, hydra = composed(["+experiment=sweep_coeffs"])
    params = hydra["sweeper"]["params"]
    assert params == {"trajectory.n_coeffs": "range(5,16)", "solver": "levenberg_marquardt,interior_point"}
    assert planned_jobs(hydra_config(["+experiment=sweep_coeffs"])) == 22
    # The smallest case is valid: fixed ends need degree + 1 = 4 coefficients.
    smallest, _ = composed(["+experiment=sweep_coeffs", "trajectory.n_coeffs=5"])
    assert build_problem(smallest, build_plugins(smallest))[0].n_design == 21 * 3
    assert config["trajectory"]["zero_end_velocity"] is False


def test_sweep_targets_is_a_grid_of_27_targets_in_front_and_beside() -> None:
    _, hydra = composed(["+experiment=sweep_targets"])
    params = hydra["sweeper"]["params"]
    axes = [[float(v) for v in params[f"grid.{axis}"].split(",")] for axis in "xyz"]
    assert planned_jobs(hydra_config(["+experiment=sweep_targets"])) == 27
    assert min(axes[0]) > 0 and max(axes[1]) < 0  # in front of the body (x > 0), on the right arm's side
    config, _ = composed(["+experiment=sweep_targets", "grid.x=50", "grid.y=-65", "grid.z=0"])
    assert config["target"] == [50.0, -65.0, 0.0]
    assert config["plots"] is False


def test_tune_weights_is_a_seeded_optuna_study_of_the_two_weights() -> None:
    config, hydra = composed(["+experiment=tune_weights"])
    sweeper = hydra["sweeper"]
    assert sweeper["_target_"].endswith("OptunaSweeper")
    assert sweeper["direction"] == "minimize"
    assert sweeper["sampler"]["seed"] == 2004
    assert sorted(sweeper["params"]) == ["objective.inconsistency.weight", "objective.nonsmoothness.weight"]
    assert config["score"] == "integrated_sq_jerk"
    assert planned_jobs(hydra_config(["+experiment=tune_weights"])) == 30


def test_slurm_launcher_config_is_ready() -> None:
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    _, hydra = composed(["hydra/launcher=slurm", "hydra.launcher.partition=short"])
    launcher = hydra["launcher"]
    assert launcher["_target_"].endswith("SlurmLauncher")
    assert (launcher["partition"], launcher["cpus_per_task"], launcher["timeout_min"]) == ("short", 1, 30)
    assert launcher["array_parallelism"] == 64


def test_experiments_folder_is_the_experiment_group() -> None:
    assert (CONF_DIR / "experiment").resolve() == (Path(CONF_DIR).parent / "experiments").resolve()


def test_natural_formulation_settings() -> None:
    config, _ = composed(["+experiment=natural"])
    assert config["model"]["label"] == "santos21" and config["target"] == [41.0, -55.0, 32.0]
    assert config["initial_posture"] == "zeros"
    assert list(config["objective"]) == ["jerk", "inconsistency"]
    assert config["objective"]["inconsistency"]["weight"] == 1000.0
    assert config["posture_weights"] == config["objective"]["jerk"]["part_weights"] == {"torso": 200, "clavicle": 5}
    assert config["trajectory"]["n_coeffs"] == 12
    problem, _, _ = build_problem(config, build_plugins(config))
    assert problem.n_design == 21 * 8


def test_predictive_reaches_on_a_free_path_from_rest_by_joint_jerk() -> None:
    config, _ = composed(["+experiment=predictive"])
    assert config["path"]["name"] == "free" and config["initial_posture"] == "rest"
    assert config["trajectory"]["name"] == "poly6" and config["solver"]["name"] == "levenberg_marquardt"
    assert list(config["objective"]) == ["jerk", "clearance"]
    problem, _, _ = build_problem(config, build_plugins(config))
    assert problem.n_design == 21
    assert problem.context.constrained.tolist() == [True] + [False] * 41 + [True]


MOTOR_MODELS = {  # model: path, trajectory, solver, objective terms and weights
    "hand_jerk": ("free", "poly6", "levenberg_marquardt", {"hand_jerk": 1.0}),
    "jerk": ("free", "poly6", "levenberg_marquardt", {"jerk": 1.0}),
    "torque_change": ("free", "poly6", "levenberg_marquardt", {"torque_change": 1.0}),
    "effort": ("free", "poly6", "levenberg_marquardt", {"effort": 1.0}),
    "composite": ("free", "poly6", "levenberg_marquardt", {"jerk": 1.0, "effort": 5000.0}),
    "straight": ("minimum_jerk", "bspline", "interior_point", {"jerk": 1.0e-3, "inconsistency": 1000.0}),
}


@pytest.mark.slow  # 2-9 s: left out of the fast subset, run by .ci/run
def test_motor_models_crosses_six_models_with_eight_targets_from_rest() -> None:
    _, hydra = composed(["+experiment=motor_models"])
    assert hydra["sweeper"]["params"]["motor_model"].split(",") == list(MOTOR_MODELS)
    assert planned_jobs(hydra_config(["+experiment=motor_models"])) == 48
    for model, (path, trajectory, solver, weights) in MOTOR_MODELS.items():
        config, _ = composed(["+experiment=motor_models", f"motor_model={model}", "reach=up30_070"])
        assert (config["path"]["name"], config["trajectory"]["name"], config["solver"]["name"]) == (
            path,
            trajectory,
            solver,
        )
        assert {term: node["weight"] for term, node in config["objective"].items()} == weights
        assert config["initial_posture"] == "rest" and config["target"] == [44.9, -17.2, 58.3]
        assert config["posture_weights"] == {"torso": 200, "clavicle": 5}
        assert len(build_plugins(config).objectives) == len(weights)
    straight, _ = composed(["+experiment=motor_models", "motor_model=straight"])
    natural, _ = composed(["+experiment=natural"])
    assert straight["objective"] == natural["objective"] and straight["trajectory"] == natural["trajectory"]


def test_compare_natural_adds_natural_to_the_seed_cases() -> None:
    _, hydra = composed(["+experiment=compare_natural"])
    assert hydra["sweeper"]["params"]["experiment"] == "seed_15dof_dot,seed_21dof_sqp,seed_poly6,natural"
    assert planned_jobs(hydra_config(["+experiment=compare_natural"])) == 4


def test_reach_distance_sweeps_named_targets_with_the_natural_formulation() -> None:
    assert planned_jobs(hydra_config(["+experiment=reach_distance"])) == 20
    config, _ = composed(["+experiment=reach_distance", "reach=right45_110"])
    natural, _ = composed(["+experiment=natural"])
    assert config["target"] == [58.2, -77.2, 31.3]
    assert config["objective"] == natural["objective"] and config["trajectory"] == natural["trajectory"]
    assert config["initial_posture"] == "predict" and config["start"] == [30.0, -22.0, 0.0]
    assert config["plots"] is False
