"""Contract checks a plugin author runs in their own tests.

A new model, path, trajectory, objective or solver plugin passes the same
checks as the built-in ones::

    from motionpred.framework.testing import (small_problem, check_model, check_path, check_objective_gradient,
                                   check_trajectory_maps, check_solver_result)

    def test_my_model():
        check_model(MyModel(label="arm", links=[30, 25]))

    def test_my_path():
        check_path(MyPath())

    def test_my_objective():
        problem = small_problem(objectives=[MyObjective(weight=2.0)])
        check_objective_gradient(problem.objectives[0], problem)

    def test_my_trajectory():
        check_trajectory_maps(MyTrajectory())

    def test_my_solver():
        problem = small_problem(n_time=21)
        check_solver_result(MySolver().solve(problem), problem)

Every check raises :class:`AssertionError` with a message that says what
differs, where and by how much (:func:`check_trajectory_maps` also returns the
maps it checked, for further checks).

The module imports no plugin and asks for none by name: the small problem's
model (:class:`PlanarArm`), trajectory (:class:`SmallSpline`) and objective
(:class:`NeutralDistance`) are built here from the framework's own pieces.
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping, Sequence

import numpy as np
from motionpred.framework.config.loading import CONF_DIR, plain
from motionpred.framework.kinematics.dh import JOINT_TYPES, DHTable, NumpyKinematics
from motionpred.framework.kinematics.dh_chain_model import DHChainModel
from motionpred.framework.measures import displacement, displacement_curvature
from motionpred.framework.model import BODY_PARTS, KinematicModel
from motionpred.framework.numerics.bspline import bspline_maps
from motionpred.framework.objective import MotionContext, Objective, SampleGradient, SampleHessian, Samples
from motionpred.framework.path import Path
from motionpred.framework.problem import MotionProblem
from motionpred.framework.registry import REGISTRY
from motionpred.framework.run.posture import predict_posture
from motionpred.framework.scene.clearance import ClearanceGeometry
from motionpred.framework.solver import FEASIBILITY_SLACK, SolveResult, SolveStatus
from motionpred.framework.trajectory import ORDERS, Trajectory, TrajectoryMaps

#: What a plugin author imports: the contract checks, the small problem they run on and its pieces.
__all__ = [
    "NeutralDistance",
    "PlanarArm",
    "SmallSpline",
    "check_constraint_jacobian",
    "check_model",
    "check_objective_gradient",
    "check_path",
    "check_solver_result",
    "check_trajectory_maps",
    "composed_config",
    "finite_difference",
    "random_design",
    "small_model",
    "small_problem",
]

#: Link lengths of the small planar arm, cm.
ARM_LINKS = (30.0, 25.0, 10.0)
#: Joint limits of the small arm, deg.
ARM_LIMIT_DEG = 170.0
#: Initial posture of the small problem, deg.
ARM_Q_INIT_DEG = (0.0, 30.0, 30.0)
#: Body parts of the small arm's joints, base to hand (see ``parts`` of :func:`small_problem`).
ARM_PARTS = ("shoulder", "elbow", "wrist")
#: Target of the small problem, cm (the hand starts at about (56.7, 21.2, 0)).
ARM_TARGET = (30.0, 30.0, 0.0)
#: The obstacles of the small problem where a term needs a scene: one of each kind, near the arm's way (cm).
SMALL_SCENE = {
    "spheres": [{"center": [45.0, 30.0, 0.0], "radius": 4.0}],
    "capsules": [{"a": [40.0, 40.0, -10.0], "b": [40.0, 40.0, 10.0], "radius": 2.0}],
    "boxes": [{"center": [20.0, 35.0, 0.0], "size": [6.0, 6.0, 6.0]}],
    "half_spaces": [{"normal": [0.0, 0.0, 1.0], "offset": -4.0}],
}
#: Interior instants for finite differences in t, away from the knots of evenly spaced splines (k/d, d <= 20).
FD_TIMES = np.array([0.0371, 0.1917, 0.3529, 0.5183, 0.6947, 0.8261, 0.9613])


def composed_config(overrides: Iterable[str] = ()) -> dict[str, Any]:
    """The project's ``config`` composed by Hydra with ``overrides``, as plain data (as ``motionpred`` composes it)."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return plain(compose(config_name="config", overrides=list(overrides)))


class PlanarArm(DHChainModel):
    """The small problem's arm: links in the base x-y plane, each turned about z by one revolute joint.

    Parameters
    ----------
    neutral, weights : ndarray, shape (3,)
        The neutral posture (rad) and the discomfort weights.
    parts : sequence of 3 str, optional
        The body part of each joint, base to hand, each one of
        :data:`motionpred.framework.model.BODY_PARTS`; default :data:`ARM_PARTS`.
    """

    def __init__(self, neutral: np.ndarray, weights: np.ndarray, parts: Sequence[str] = ARM_PARTS) -> None:
        n = len(ARM_LINKS)
        parts = list(parts)
        if len(parts) != n or any(part not in BODY_PARTS for part in parts):
            raise ValueError(f"parts must be {n} of {', '.join(BODY_PARTS)}; got {parts!r}")
        self.label = "planar3"
        self.joint_names = [f"q{i + 1}" for i in range(n)]
        self.joint_types = ["revolute"] * n
        self.parts = parts
        self.lower = np.full(n, -np.radians(ARM_LIMIT_DEG))
        self.upper = np.full(n, np.radians(ARM_LIMIT_DEG))
        self.neutral = np.asarray(neutral, dtype=float)
        self.weights = np.asarray(weights, dtype=float)
        self.tool = np.zeros(3)
        self.table = DHTable(
            theta=np.zeros(n),
            d=np.zeros(n),
            a=np.array(ARM_LINKS),
            alpha=np.zeros(n),
            prismatic=np.zeros(n, dtype=bool),
            tool=self.tool,
            base=np.eye(4),
        )
        self.kinematics = NumpyKinematics(self.table)


class SmallSpline(Trajectory):
    """The small problem's trajectory: 10 cubic B-spline coefficients per joint, zero end velocities (6 free)."""

    def maps(
        self, q_init: np.ndarray, q_final: np.ndarray, times: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> TrajectoryMaps:
        return bspline_maps(10, 3, 2, q_init, q_final, times, lower, upper)


class NeutralDistance(Objective):
    """The small problem's objective: :func:`motionpred.framework.measures.displacement` (rad^2)."""

    plugin_name = "displacement"
    constant_hessian = True

    def evaluate(self, samples: Samples) -> tuple[float, SampleGradient]:
        return displacement(samples)

    def hessian(self, samples: Samples) -> SampleHessian:
        return displacement_curvature(samples)


def small_model(seed: int | None = 0, parts: Sequence[str] = ARM_PARTS) -> KinematicModel:
    """A redundant 3-link planar arm (:class:`PlanarArm`): links 30, 25, 10 cm, revolute about z, limits +-170 deg.

    Parameters
    ----------
    seed : int or None
        Draws the neutral posture (uniform in +-20 deg) and the discomfort
        weights (uniform in [0.5, 2]) so that objective terms are exercised
        away from trivial values; ``None`` keeps neutral 0 and weights 1.
    parts : sequence of 3 str
        The body part of each joint, base to hand (default shoulder, elbow, wrist).

    Returns
    -------
    KinematicModel
        Three joints, hand at the end of the last link.
    """
    if seed is None:
        return PlanarArm(np.zeros(3), np.ones(3), parts)
    rng = np.random.default_rng(seed)
    neutral, weights = rng.uniform(-20.0, 20.0, 3), rng.uniform(0.5, 2.0, 3)
    return PlanarArm(np.radians(neutral), weights, parts)


def minimum_jerk_points(start: np.ndarray, target: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The straight path ``start + (target - start)(10 t^3 - 15 t^4 + 6 t^5)``, shape (T, 3), cm."""
    s = 10.0 * times**3 - 15.0 * times**4 + 6.0 * times**5
    return np.asarray(start, dtype=float) + s[:, None] * (np.asarray(target, dtype=float) - start)


def small_problem(
    trajectory: Trajectory | str | Mapping[str, Any] | None = None,
    objectives: Iterable[Objective | str | Mapping[str, Any]] | None = None,
    n_time: int = 11,
    eps: float = 1e-2,
    seed: int | None = 0,
    parts: Sequence[str] = ARM_PARTS,
) -> MotionProblem:
    """A small motion problem that SQP solves in well under a second (with ``seed=None``, ``n_time=21``).

    With the default ``seed=0`` the Gauss-Newton SQP does not converge on it, nor
    from its retries' perturbed starts (its merit penalty reaches the cap after 40
    iterations, the hand about 0.4 cm off the path) where scipy's and nlopt's SLSQP
    reach 32.55 in 0.02 s: the solve strategy's fallback then solves it (a
    reproducer of that weakness).

    The context carries the default subject's body dynamics on the arm (where Pinocchio is installed),
    for the terms of the joint torques, and (where the parts include shoulder, elbow and wrist) the arm's
    clearance geometry with the obstacles of :data:`SMALL_SCENE`, for the terms of the scene. The 3-link planar arm of :func:`small_model` moves from q = (0, 30, 30) deg
    along a minimum-jerk straight path to the target (30, 30, 0) cm; the final
    posture comes from :func:`motionpred.framework.run.posture.predict_posture`. With 3 joints
    for 2 task coordinates the arm is redundant, so the objectives matter.

    The joints belong to the parts shoulder, elbow and wrist. A term that acts on other parts
    only (a torso term, a clavicle term) sees nothing there and passes a gradient check without
    being tested: give ``parts`` the parts it uses, e.g. ``parts=("torso", "torso", "shoulder")``.

    Parameters
    ----------
    trajectory : Trajectory, str or mapping, optional
        A trajectory plugin, a registered name or a config mapping with a
        ``name`` field; default :class:`SmallSpline` (cubic B-splines,
        10 coefficients, zero end velocities: 18 design variables).
    objectives : iterable of Objective, str or mapping, optional
        The objective terms (instances, names or configs); default :class:`NeutralDistance`.
    n_time : int
        Number of evenly spaced instants.
    eps : float
        Tolerance on the squared hand-to-path distance, cm^2.
    seed : int or None
        Passed to :func:`small_model`.
    parts : sequence of 3 str
        The body part of each joint, base to hand, each one of
        :data:`motionpred.framework.model.BODY_PARTS`; default shoulder, elbow, wrist.

    Returns
    -------
    MotionProblem
    """
    model = small_model(seed, parts)
    trajectory = SmallSpline() if trajectory is None else _plugin("trajectory", trajectory)
    terms = [NeutralDistance()] if objectives is None else [_plugin("objective", term) for term in objectives]
    times = np.linspace(0.0, 1.0, n_time)
    q_init = np.radians(np.array(ARM_Q_INIT_DEG))
    points = minimum_jerk_points(model.fk(q_init), np.array(ARM_TARGET), times)
    q_final = predict_posture(model, points[-1], eps).q
    maps = trajectory.maps(q_init, q_final, times, model.lower, model.upper)
    has_arm = {"shoulder", "elbow", "wrist"} <= set(parts)  # the collision shapes need the three segments
    clearance = ClearanceGeometry.of_model(model, SMALL_SCENE) if has_arm else None
    context = MotionContext.of_model(
        model, times, points, q_init, q_final, dynamics=_default_dynamics(model), clearance=clearance
    )
    return MotionProblem(model=model, maps=maps, context=context, objectives=terms, eps=eps)


def _default_dynamics(model: KinematicModel) -> Any:
    """The default subject's segments on the small problem's arm where Pinocchio is installed (the torque
    terms need them), else None."""
    from importlib.util import find_spec

    if find_spec("pinocchio") is None:
        return None
    from motionpred.framework.dynamics.build import body_dynamics

    return body_dynamics(model)


def random_design(problem: MotionProblem, seed: int = 0, scale: float = 0.2) -> np.ndarray:
    """A reproducible design vector near ``problem.maps.z0``: uniform noise of +-``scale``, clipped to the bounds."""
    rng = np.random.default_rng(seed)
    z = problem.maps.z0 + rng.uniform(-scale, scale, problem.n_design)
    return np.clip(z, problem.maps.lower, problem.maps.upper)


def finite_difference(fun, z: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of ``fun`` (z (N,) -> array of shape S) at z, shape S + (N,).

    The step is ``step * max(1, |z_i|)`` for each variable.
    """
    z = np.asarray(z, dtype=float)
    columns = []
    for i in range(z.shape[0]):
        h = step * max(1.0, abs(z[i]))
        up, down = z.copy(), z.copy()
        up[i] += h
        down[i] -= h
        columns.append((np.asarray(fun(up), dtype=float) - np.asarray(fun(down), dtype=float)) / (2.0 * h))
    return np.stack(columns, axis=-1)


def check_objective_gradient(
    objective: Objective, problem: MotionProblem, z: np.ndarray | None = None, rtol: float = 1e-5, atol: float = 1e-8
) -> None:
    """Check the gradient of one term, through the chain rule to z, against central finite differences.

    Parameters
    ----------
    objective : Objective
        The term; evaluated as ``problem.objective(z, [objective])`` (so with its weight).
    problem : MotionProblem
    z : ndarray, shape (N,), optional
        Where to check; default :func:`random_design` (seed 0).
    rtol, atol : float
        The largest entry error must be ``<= rtol * max(|gradient|) + atol``.

    Raises
    ------
    AssertionError
        When the value is not a finite float, the gradient has the wrong shape
        or is not finite, or it differs from the finite differences.
    """
    z = random_design(problem) if z is None else np.asarray(z, dtype=float)
    name = getattr(objective, "plugin_name", type(objective).__name__)
    value, grad = problem.objective(z, [objective])
    assert isinstance(value, float) and np.isfinite(value), (
        f"objective {name}: value must be a finite float; got {value!r}"
    )
    grad = np.asarray(grad)
    assert grad.shape == (problem.n_design,), (
        f"objective {name}: gradient shape {grad.shape}, expected ({problem.n_design},)"
    )
    assert np.all(np.isfinite(grad)), f"objective {name}: gradient has non-finite entries"
    numeric = finite_difference(lambda x: problem.objective(x, [objective])[0], z)
    _assert_close(f"objective {name}: gradient d f / d z", grad, numeric, rtol, atol)


def check_constraint_jacobian(
    problem: MotionProblem, z: np.ndarray | None = None, rtol: float = 1e-5, atol: float = 1e-8
) -> None:
    """Check the path constraints' Jacobian against finite differences and the sampled limit rows against q.

    Checks ``problem.distance_constraints(z)``: values ``||x_j - p_j||^2 - eps``
    (recomputed from the model's forward kinematics), shapes (C,) and (C, N) for the C
    constrained instants (``context.constrained``; C = T unless the path is free),
    and the Jacobian against central differences. Then, when
    ``problem.limit_constraints()`` is not empty, that ``A z - b`` equals
    ``q(t_j) - upper`` followed by ``lower - q(t_j)`` (instant-major).

    Parameters
    ----------
    problem : MotionProblem
    z : ndarray, shape (N,), optional
        Where to check; default :func:`random_design` (seed 0).
    rtol, atol : float
        The largest entry error must be ``<= rtol * max(|jacobian|) + atol``.

    Raises
    ------
    AssertionError
    """
    z = random_design(problem) if z is None else np.asarray(z, dtype=float)
    values, jac = problem.distance_constraints(z)
    rows = problem.context.path_rows
    t, n_design = len(problem.context.times[rows]), problem.n_design
    assert values.shape == (t,), f"distance constraints: values shape {values.shape}, expected ({t},)"
    assert jac.shape == (t, n_design), f"distance constraints: Jacobian shape {jac.shape}, expected ({t}, {n_design})"
    hand = problem.model.fk(problem.maps.sample(z, 0))[rows]
    direct = np.sum((hand - problem.context.path[rows]) ** 2, axis=1) - problem.eps
    _assert_close("distance constraints: values vs ||fk(q) - path||^2 - eps", values, direct, 1e-10, 1e-10)
    numeric = finite_difference(lambda x: problem.distance_constraints(x)[0], z)
    _assert_close("distance constraints: Jacobian", jac, numeric, rtol, atol)
    a, b = problem.limit_constraints()
    assert a.ndim == 2 and a.shape[1] == n_design and b.shape == (a.shape[0],), (
        f"limit constraints: A shape {a.shape} and b shape {b.shape} do not fit {n_design} design variables"
    )
    if a.shape[0]:
        q = problem.maps.sample(z, 0)
        expected = np.concatenate([(q - problem.context.upper).ravel(), (problem.context.lower - q).ravel()])
        assert a.shape[0] == expected.shape[0], f"limit constraints: {a.shape[0]} rows, expected {expected.shape[0]}"
        _assert_close("limit constraints: A z - b vs [q - upper, lower - q]", a @ z - b, expected, 1e-10, 1e-10)


def check_trajectory_maps(
    trajectory: Trajectory, n_joints: int = 3, times: np.ndarray | None = None, rtol: float = 1e-5, seed: int = 0
) -> TrajectoryMaps:
    """Check a parameterization's maps: shapes, bounds, end postures and derivatives.

    With random end postures inside limits of +-2 rad, checks that every
    :class:`~motionpred.framework.trajectory.TrajectoryMaps` field has the documented
    shape; that ``lower <= z0 <= upper``; that at t = 0 and t = 1 the
    positions equal the end postures for ``z0`` and for a random z; and that
    each derivative map of order k = 1..3 matches central differences in t of
    the map of order k - 1, at the interior instants :data:`FD_TIMES` (chosen
    away from the knots of evenly spaced splines).

    Parameters
    ----------
    trajectory : Trajectory
    n_joints : int
    times : ndarray, shape (T,), optional
        Instants for the shape and end checks; default 0, :data:`FD_TIMES`, 1.
        The derivative check uses those strictly inside (0, 1).
    rtol : float
        Derivative error bound, relative to the largest magnitude of that order (at least 1).
    seed : int
        Seed of the random end postures and design vector.

    Returns
    -------
    TrajectoryMaps
        The maps at ``times``, for further checks.

    Raises
    ------
    AssertionError
    """
    rng = np.random.default_rng(seed)
    lower, upper = np.full(n_joints, -2.0), np.full(n_joints, 2.0)
    q_init, q_final = rng.uniform(-1.0, 1.0, n_joints), rng.uniform(-1.0, 1.0, n_joints)
    times = np.concatenate([[0.0], FD_TIMES, [1.0]]) if times is None else np.asarray(times, dtype=float)
    name = getattr(trajectory, "plugin_name", type(trajectory).__name__)
    maps = trajectory.maps(q_init, q_final, times, lower, upper)
    t, m = times.shape[0], maps.basis.shape[-1] if maps.basis.ndim == 3 else -1
    assert maps.basis.ndim == 3 and maps.basis.shape[:2] == (ORDERS, t), (
        f"trajectory {name}: basis shape {maps.basis.shape}, expected ({ORDERS}, {t}, m)"
    )
    expected = {
        "times": (t,),
        "offset": (ORDERS, t, n_joints),
        "z0": (n_joints * m,),
        "lower": (n_joints * m,),
        "upper": (n_joints * m,),
    }
    for field, shape in expected.items():
        got = np.shape(getattr(maps, field))
        assert got == shape, f"trajectory {name}: {field} shape {got}, expected {shape}"
    assert isinstance(maps.sampled_limits, (bool, np.bool_)), f"trajectory {name}: sampled_limits must be a bool"
    _assert_close(f"trajectory {name}: maps.times", maps.times, times, 0.0, 0.0)
    assert np.all(maps.lower <= maps.z0) and np.all(maps.z0 <= maps.upper), (
        f"trajectory {name}: the initial guess z0 lies outside the bounds [lower, upper]"
    )
    assert np.all(maps.lower <= maps.upper), f"trajectory {name}: some lower bound exceeds its upper bound"
    z = maps.z0 + rng.uniform(-0.5, 0.5, maps.n_design)
    for label, design in (("z0", maps.z0), ("a random z", z)):
        q = maps.sample(design, 0)
        for index, end, posture in ((0, "t = 0", q_init), (-1, "t = 1", q_final)):
            if times[index] == (0.0 if index == 0 else 1.0):
                _assert_close(
                    f"trajectory {name}: position at {end} for {label} vs the end posture",
                    q[index],
                    posture,
                    1e-10,
                    1e-10,
                )
    interior = times[(times > 1e-3) & (times < 1.0 - 1e-3)]
    if interior.size:
        h = 1e-5
        ahead = trajectory.maps(q_init, q_final, interior + h, lower, upper)
        behind = trajectory.maps(q_init, q_final, interior - h, lower, upper)
        here = trajectory.maps(q_init, q_final, interior, lower, upper)
        for order in range(1, ORDERS):
            analytic = here.sample(z, order)
            numeric = (ahead.sample(z, order - 1) - behind.sample(z, order - 1)) / (2.0 * h)
            scale = max(1.0, float(np.max(np.abs(analytic))), float(np.max(np.abs(numeric))))
            _assert_close(
                f"trajectory {name}: derivative order {order} vs d/dt of order {order - 1}",
                analytic,
                numeric,
                rtol,
                rtol * scale,
            )
    return maps


def check_model(model: KinematicModel, n_postures: int = 5, rtol: float = 1e-6, seed: int = 0) -> None:
    """Check a kinematic model: its attributes, the shapes of its outputs and its Jacobian.

    Checks that every attribute of :class:`~motionpred.framework.model.KinematicModel`
    has its documented type and shape, the limits are ordered with the neutral
    posture between them and the weights are >= 0; that ``dh`` has one row per
    joint; that at random postures within the limits ``fk``,
    ``fk_jacobian`` and ``joint_positions`` give the documented shapes for one
    posture and for a batch, agree with each other, and that the Jacobian
    matches central finite differences of ``fk``.

    Parameters
    ----------
    model : KinematicModel
    n_postures : int
        Random postures to check at (limits wider than +-pi are sampled within +-pi).
    rtol : float
        Jacobian error bound, relative to its largest entry (at least 1 cm per unit).
    seed : int

    Raises
    ------
    AssertionError
    """
    name = getattr(model, "label", type(model).__name__)
    assert isinstance(name, str) and name, f"model: label must be a non-empty str; got {name!r}"
    n = len(model.joint_names)
    assert n >= 1 and all(isinstance(joint, str) for joint in model.joint_names), (
        f"model {name}: joint_names must be a non-empty list of str; got {model.joint_names!r}"
    )
    for field, accepted in (("joint_types", JOINT_TYPES), ("parts", BODY_PARTS + ("other",))):
        values = list(getattr(model, field))
        assert len(values) == n and all(value in accepted for value in values), (
            f"model {name}: {field} must list {n} of {', '.join(accepted)}; got {values!r}"
        )
    for field in ("lower", "upper", "neutral", "weights"):
        value = np.asarray(getattr(model, field))
        assert value.shape == (n,) and np.all(np.isfinite(value)), (
            f"model {name}: {field} must be {n} finite numbers; got shape {value.shape}"
        )
    assert np.all(model.lower < model.upper), f"model {name}: some lower limit is not below its upper limit"
    assert np.all((model.lower <= model.neutral) & (model.neutral <= model.upper)), (
        f"model {name}: the neutral posture lies outside the limits"
    )
    assert np.all(model.weights >= 0), f"model {name}: weights must be >= 0"
    assert np.shape(model.tool) == (3,), f"model {name}: tool shape {np.shape(model.tool)}, expected (3,)"
    table = model.dh
    assert list(table.columns[:6]) == ["joint", "type", "theta", "d", "a", "alpha"] and len(table) == n, (
        f"model {name}: dh must have columns joint, type, theta, d, a, alpha and {n} rows"
    )
    rng = np.random.default_rng(seed)
    q = rng.uniform(np.maximum(model.lower, -np.pi), np.minimum(model.upper, np.pi), (n_postures, n))
    hand = model.fk(q)
    assert hand.shape == (n_postures, 3) and np.all(np.isfinite(hand)), (
        f"model {name}: fk of {n_postures} postures has shape {hand.shape}, expected ({n_postures}, 3)"
    )
    _assert_close(f"model {name}: fk of one posture vs of the batch", model.fk(q[0]), hand[0], 1e-12, 1e-12)
    x, jac = model.fk_jacobian(q)
    assert jac.shape == (n_postures, 3, n), f"model {name}: Jacobian shape {jac.shape}, expected ({n_postures}, 3, {n})"
    _assert_close(f"model {name}: fk_jacobian positions vs fk", x, hand, 1e-12, 1e-12)
    one_x, one_jac = model.fk_jacobian(q[0])
    assert one_x.shape == (3,) and one_jac.shape == (3, n), (
        f"model {name}: fk_jacobian of one posture has shapes {one_x.shape}, {one_jac.shape}; expected (3,), (3, {n})"
    )
    for index in range(n_postures):
        numeric = finite_difference(model.fk, q[index])
        scale = max(1.0, float(np.max(np.abs(numeric))))
        _assert_close(
            f"model {name}: Jacobian at posture {index} vs finite differences of fk",
            jac[index],
            numeric,
            0.0,
            rtol * scale,
        )
    points = model.joint_positions(q)
    assert points.shape == (n_postures, n + 1, 3) and np.all(np.isfinite(points)), (
        f"model {name}: joint_positions shape {points.shape}, expected ({n_postures}, {n + 1}, 3)"
    )
    assert model.joint_positions(q[0]).shape == (n + 1, 3), f"model {name}: joint_positions of one posture"


def check_path(
    path: Path, start: np.ndarray | None = None, target: np.ndarray | None = None, times: np.ndarray | None = None
) -> np.ndarray:
    """Check a path: shape, finiteness, its ends and that each point depends on its own instant only.

    Checks that ``points(start, target, times)`` has shape (T, 3) and finite
    values; that, when the path uses its end points (``uses_endpoints``), it
    starts at ``start`` and ends at ``target``; that ``end_points`` agrees
    with ``points`` at t = 0 and 1; and that asking for the instants one at a
    time gives the same points (a path is a function of t, not of the grid).

    Parameters
    ----------
    path : Path
    start, target : ndarray, shape (3,), optional
        Default (56.7, 21.2, 0) and (30, 30, 0) cm, the small problem's.
    times : ndarray, shape (T,), optional
        Default 0, :data:`FD_TIMES`, 1.

    Returns
    -------
    ndarray, shape (T, 3)
        The points, for further checks.

    Raises
    ------
    AssertionError
    """
    start = np.array([56.7, 21.2, 0.0]) if start is None else np.asarray(start, dtype=float)
    target = np.array(ARM_TARGET) if target is None else np.asarray(target, dtype=float)
    times = np.concatenate([[0.0], FD_TIMES, [1.0]]) if times is None else np.asarray(times, dtype=float)
    name = getattr(path, "plugin_name", type(path).__name__)
    points = path.points(start, target, times)
    assert np.shape(points) == (times.shape[0], 3), (
        f"path {name}: points shape {np.shape(points)}, expected ({times.shape[0]}, 3)"
    )
    assert np.all(np.isfinite(points)), f"path {name}: points have non-finite entries"
    first, last = path.end_points(start, target)
    ends = path.points(start, target, np.array([0.0, 1.0]))
    _assert_close(f"path {name}: end_points vs points at t = 0 and 1", np.stack([first, last]), ends, 1e-12, 1e-12)
    if path.uses_endpoints:
        _assert_close(f"path {name}: point at t = 0 vs start", ends[0], start, 1e-12, 1e-9)
        _assert_close(f"path {name}: point at t = 1 vs target", ends[1], target, 1e-12, 1e-9)
    single = np.concatenate([path.points(start, target, times[index : index + 1]) for index in range(times.shape[0])])
    _assert_close(f"path {name}: points asked one instant at a time vs all at once", single, points, 1e-12, 1e-12)
    return points


def check_solver_result(result: SolveResult, problem: MotionProblem) -> None:
    """Check that a solver's result is complete and consistent with the problem.

    Every :class:`~motionpred.framework.solver.SolveResult` field has its type and shape;
    ``q`` equals ``problem.maps.sample(z)``; ``objective`` equals the problem's
    objective at z; ``max_violation`` equals ``problem.max_violation(z)``; the
    counts and times are non-negative; a successful result is feasible within
    the framework's slack (:data:`motionpred.framework.solver.FEASIBILITY_SLACK`).

    Parameters
    ----------
    result : SolveResult
    problem : MotionProblem

    Raises
    ------
    AssertionError
    """
    assert isinstance(result, SolveResult), f"the solver returned {type(result).__name__}, not a SolveResult"
    z, q = result.z, result.q
    assert isinstance(z, np.ndarray) and z.shape == (problem.n_design,), (
        f"result.z must be an ndarray of shape ({problem.n_design},); got {type(z).__name__} {np.shape(z)}"
    )
    assert np.all(np.isfinite(z)), "result.z has non-finite entries"
    shape = (problem.n_time, problem.maps.n_joints)
    assert isinstance(q, np.ndarray) and q.shape == shape, (
        f"result.q must be an ndarray of shape {shape}; got {type(q).__name__} {np.shape(q)}"
    )
    _assert_close("result.q vs problem.maps.sample(result.z)", q, problem.maps.sample(z, 0), 1e-12, 1e-12)
    for field, kind in (("status", SolveStatus), ("message", str), ("success", (bool, np.bool_))):
        value = getattr(result, field)
        assert isinstance(value, kind), f"result.{field} must be {kind}; got {type(value).__name__} {value!r}"
    for field in ("iterations", "evaluations"):
        value = getattr(result, field)
        assert isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 0, (
            f"result.{field} must be an int >= 0; got {value!r}"
        )
    for field in ("objective", "max_violation", "solve_seconds", "posture_seconds", "total_seconds"):
        value = getattr(result, field)
        assert isinstance(value, (float, np.floating)) and np.isfinite(value), (
            f"result.{field} must be a finite float; got {type(value).__name__} {value!r}"
        )
    for field in ("max_violation", "solve_seconds", "posture_seconds", "total_seconds"):
        assert getattr(result, field) >= 0.0, f"result.{field} must be >= 0; got {getattr(result, field)!r}"
    objective = problem.objective(z)[0]
    assert np.isclose(result.objective, objective, rtol=1e-9, atol=1e-12), (
        f"result.objective {result.objective!r} differs from problem.objective(z) {objective!r}"
    )
    violation = problem.max_violation(z)
    assert np.isclose(result.max_violation, violation, rtol=1e-9, atol=1e-12), (
        f"result.max_violation {result.max_violation!r} differs from problem.max_violation(z) {violation!r}"
    )
    if result.success:
        assert violation <= FEASIBILITY_SLACK * problem.eps, (
            f"result.success is True but a constraint is violated by {violation:.3g} "
            f"(allowed {FEASIBILITY_SLACK * problem.eps:.3g})"
        )


def _plugin(kind: str, spec: Any) -> Any:
    """An instance from an instance, a registered name or a config mapping."""
    if isinstance(spec, str):
        return REGISTRY.create(kind, {"name": spec})
    if isinstance(spec, Mapping):
        return REGISTRY.create(kind, spec)
    return spec


def _assert_close(what: str, actual: np.ndarray, expected: np.ndarray, rtol: float, atol: float) -> None:
    """Assert ``max |actual - expected| <= rtol * max |expected| + atol``, naming the worst entry."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape}, expected {expected.shape}"
    if actual.size == 0:
        return
    error = np.abs(actual - expected)
    bound = rtol * float(np.max(np.abs(expected))) + atol
    worst = np.unravel_index(int(np.argmax(error)), error.shape)
    assert np.all(np.isfinite(actual)) and float(error[worst]) <= bound, (
        f"{what}: largest difference {float(error[worst]):.3g} at index {tuple(int(i) for i in worst)} "
        f"(got {float(actual[worst]):.6g}, expected {float(expected[worst]):.6g}); allowed {bound:.3g}"
    )
