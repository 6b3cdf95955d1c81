"""Peers: the seed 21-DOF example solved by Drake (SNOPT and IPOPT) beside motionpred's default solver.

The problem (``+experiment=seed_21dof_sqp``: santos21, cubic B-splines with 8
coefficients and zero end velocities, 84 design variables z, 43 instants, the
hand within eps = 1e-4 cm^2 of the path at every instant, displacement
minimized) is posed in Drake the ways a Drake user would pose it, with
santos21 as a ``MultibodyPlant`` parsed from the URDF that
:func:`motionpred.framework.kinematics.dh_urdf.dh_urdf` writes:

``program``: a ``MathematicalProgram`` over the same 84 variables z:

* the objective: motionpred's displacement is quadratic in z, so it is the
  ``QuadraticCost`` ``0.5 z^T H z + b^T z + c`` built from motionpred's value,
  gradient and (constant) Hessian at z0 (the script checks that both give the
  same value at random points);
* the bounds on z (``BoundingBoxConstraint``) and the sampled limit rows
  ``A z <= b`` where the parameterization has any (``LinearConstraint``);
* per instant j a Python constraint ``||x_j(z) - p_j||^2 <= eps`` (cm^2) on the
  coefficients whose basis functions are nonzero at t_j: q_j = offset_j + B_j z,
  x_j from the plant, the gradient by Drake's ``AutoDiffXd`` through the plant.
  The first and last instants hold the fixed end postures (no variable acts
  there) and get no constraint, in every formulation.

``kto_ball`` and ``kto_box``: a ``KinematicTrajectoryOptimization`` with its own
B-spline of the same order and number of control points (the script checks
that it equals motionpred's at the instants), the end control points fixed to
the end postures, the same quadratic cost on the free ones, ``AddPositionBounds``
with the joint limits, and per instant Drake's own (C++) constraint through
``AddPathPositionConstraint``: a ``PointToPointDistanceConstraint`` between the
path point and the hand, distance <= sqrt(eps) (the same squared-distance
constraint: ``ball``), or a ``PositionConstraint`` box inscribed in that ball
(half side sqrt(eps / 3): ``box``, a smaller feasible set).

Every solve starts from motionpred's initial guess z0 with Drake's default
solver options. Reported per solver: the wall time of ``Solve`` (a warm-up solve
that writes the solver's log, for the iteration count (SNOPT: major
iterations), then the median of ``--repeats`` solves, one where the warm-up
took longer than ``--slow`` seconds), the status, motionpred's displacement at
Drake's solution, the largest hand distance from the path (mm) and whether eps
holds at every instant (1 % slack on eps). Beside them: motionpred's default
solver (``solver=interior_point``) on the same problem in the
same run, and each peer's time over motionpred's.

Needs pydrake (``pip install drake``; not a dependency of motionpred): without
it the script says so and exits with 0.

Run (one BLAS thread; about 10 minutes, most of it the ``program`` solves)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_drake.py [--repeats 3] [--formulations program kto_ball kto_box]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from importlib.metadata import version  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402
from bench_interior_point import METHODS, timed  # noqa: E402  (the script's folder is on sys.path)
from bench_performance import machine  # noqa: E402
from motionpred.framework.kinematics.dh_urdf import BASE_LINK, CM_PER_METRE, HAND_LINK, dh_urdf  # noqa: E402
from motionpred.framework.problem import MotionProblem  # noqa: E402
from motionpred.framework.run.pipeline import build_plugins, build_problem  # noqa: E402
from motionpred.framework.testing import composed_config  # noqa: E402

EXPERIMENT = ["+experiment=seed_21dof_sqp"]
#: The best displacement known for the seed 21-DOF example.
BEST_KNOWN = 109.903
#: The line of each solver's log that gives its iteration count (SNOPT: major iterations).
LOGS = {
    "SNOPT": re.compile(r"No\. of major iterations\s+(\d+)"),
    "IPOPT": re.compile(r"Number of Iterations\.+:\s*(\d+)"),
}


@dataclass
class Outcome:
    """One solver's figures on the seed problem."""

    label: str
    seconds: float
    iterations: str
    status: str
    displacement: float
    max_distance_mm: float
    eps_met: bool


class TubeConstraint:
    """``||x_j(z) - p_j||^2`` (cm^2) at one instant, x_j by a Drake ``MultibodyPlant`` (double or AutoDiffXd).

    Parameters
    ----------
    chain : DrakeChain
        The plant and its AutoDiffXd copy.
    offset : ndarray, shape (n,)
        Joint values at the instant fixed by the boundary conditions (rad or cm).
    basis : ndarray, shape (n, k)
        Maps the k active design variables to the joint values.
    point : ndarray, shape (3,)
        The path point, cm.
    """

    def __init__(self, chain: DrakeChain, offset: np.ndarray, basis: np.ndarray, point: np.ndarray) -> None:
        self.chain = chain
        self.offset = offset
        self.basis = basis
        self.point = point

    def __call__(self, z: np.ndarray) -> np.ndarray:
        from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

        if z.dtype == object:  # AutoDiffXd: q_j and its derivatives by the linear map, then the plant's AutoDiffXd
            q = InitializeAutoDiff(self.offset + self.basis @ ExtractValue(z).ravel(), self.basis @ ExtractGradient(z))
            q = q.ravel()
        else:
            q = self.offset + self.basis @ z
        gap = self.chain.hand(q) - self.point
        return np.array([gap.dot(gap)])


class DrakeChain:
    """A DH model as a Drake ``MultibodyPlant`` parsed from its exported URDF, with an AutoDiffXd copy.

    Parameters
    ----------
    problem : MotionProblem
        Its model (a DH model) gives the table, limits and joint names.
    """

    def __init__(self, problem: MotionProblem) -> None:
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        model = problem.model
        self.plant = MultibodyPlant(0.0)
        text = dh_urdf(model.table, model.label, model.lower, model.upper, model.joint_names)
        Parser(self.plant).AddModelsFromString(text, "urdf")
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName(BASE_LINK))
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        plant_ad = self.plant.ToAutoDiffXd()
        #: (plant, context, hand frame) in double and in AutoDiffXd.
        self.double = (self.plant, self.context, self.plant.GetFrameByName(HAND_LINK))
        self.autodiff = (plant_ad, plant_ad.CreateDefaultContext(), plant_ad.GetFrameByName(HAND_LINK))
        #: Drake's position index of each model joint, and the model's units (rad, cm) to Drake's (rad, m).
        self.index = np.array([self.plant.GetJointByName(name).position_start() for name in model.joint_names])
        self.to_drake = np.where(model.revolute, 1.0, 1.0 / CM_PER_METRE)

    def hand(self, q: np.ndarray) -> np.ndarray:
        """The hand point (3,), cm, at the model's joint values ``q`` (n,), float or AutoDiffXd."""
        plant, context, hand = self.autodiff if q.dtype == object else self.double
        positions = np.empty(q.shape[0], dtype=q.dtype)
        positions[self.index] = q * self.to_drake
        plant.SetPositions(context, positions)
        return CM_PER_METRE * plant.CalcPointsPositions(context, hand, np.zeros(3), plant.world_frame()).ravel()


def quadratic_objective(problem: MotionProblem) -> tuple[np.ndarray, np.ndarray, float]:
    """``H, b, c`` with ``objective(z) = 0.5 z^T H z + b^T z + c`` (exact for a quadratic objective), at z0."""
    z0 = problem.maps.z0
    value, gradient = problem.objective(z0)
    hessian = problem.objective_hessian(z0)
    return hessian, gradient - hessian @ z0, float(value - gradient @ z0 + 0.5 * z0 @ hessian @ z0)


def check_quadratic(problem: MotionProblem, hessian: np.ndarray, linear: np.ndarray, constant: float) -> float:
    """Largest relative difference between the quadratic and motionpred's objective at 20 points."""
    rng = np.random.default_rng(0)
    maps = problem.maps
    worst = 0.0
    for _ in range(20):
        z = rng.uniform(maps.lower, maps.upper)
        exact = problem.objective(z)[0]
        worst = max(worst, abs(0.5 * z @ hessian @ z + linear @ z + constant - exact) / abs(exact))
    return worst


def mathematical_program(problem: MotionProblem, chain: DrakeChain) -> tuple[Any, np.ndarray]:
    """The seed problem as a Drake ``MathematicalProgram`` over the design vector; returns (program, z)."""
    from pydrake.solvers import MathematicalProgram

    maps = problem.maps
    program = MathematicalProgram()
    z = program.NewContinuousVariables(problem.n_design, "z")
    hessian, linear, constant = quadratic_objective(problem)
    program.AddQuadraticCost(hessian, linear, constant, z, is_convex=True)
    program.AddBoundingBoxConstraint(maps.lower, maps.upper, z)
    rows, bounds = problem.limit_constraints()
    if rows.shape[0]:
        program.AddLinearConstraint(rows, np.full(bounds.shape, -np.inf), bounds, z)
    n, m = maps.n_joints, maps.n_free
    for j in range(problem.n_time):
        active = np.flatnonzero(maps.basis[0, j])
        if not active.size:
            continue  # the end postures: no variable acts here
        columns = (np.arange(n)[:, None] * m + active[None, :]).ravel()
        basis = np.zeros((n, columns.size))
        for joint in range(n):
            basis[joint, joint * active.size : (joint + 1) * active.size] = maps.basis[0, j, active]
        constraint = TubeConstraint(chain, maps.offset[0, j], basis, problem.context.path[j])
        program.AddConstraint(constraint, [-np.inf], [problem.eps], z[columns], f"tube {j}")
    return program, z


@dataclass
class Formulation:
    """A Drake program of the seed problem and how to read motionpred's design vector z from its solution."""

    label: str
    program: Any
    design: Callable[[Any], np.ndarray]
    start: np.ndarray


def program_formulation(problem: MotionProblem, chain: DrakeChain) -> Formulation:
    """:func:`mathematical_program`, started from z0."""
    program, z = mathematical_program(problem, chain)
    return Formulation("MathematicalProgram", program, lambda result: result.GetSolution(z), problem.maps.z0)


def trajectory_formulation(problem: MotionProblem, trajectory: Any, chain: DrakeChain, tube: str) -> Formulation:
    """The seed problem as a Drake ``KinematicTrajectoryOptimization`` with its own B-spline.

    The B-spline has the same order and number of control points (Drake's
    clamped uniform knots, the same as motionpred's); the end control points
    are fixed to the end postures, the free ones are z. Cost: the same
    quadratic in z. Bounds: ``AddPositionBounds`` with the joint limits (on every
    control point, as motionpred bounds z). At each instant with a free
    coefficient: the tube as Drake's ``PointToPointDistanceConstraint`` between
    the path point and the hand (``tube="ball"``: the same squared-distance
    constraint, in m^2) or as a ``PositionConstraint`` box inscribed in the
    ball (``tube="box"``, half side sqrt(eps / 3)). The duration is fixed to 1.
    """
    from pydrake.multibody.inverse_kinematics import PointToPointDistanceConstraint, PositionConstraint
    from pydrake.planning import KinematicTrajectoryOptimization

    maps, context, plant = problem.maps, problem.context, chain.plant
    order = trajectory.degree + 1
    optimization = KinematicTrajectoryOptimization(maps.n_joints, trajectory.n_coeffs, order, 1.0)
    program = optimization.get_mutable_prog()
    points = optimization.control_points()[chain.index]  # (n, n_coeffs), the model's joint order, Drake's units
    free = points[:, trajectory.free].ravel()  # = z * per-variable scale
    scale = np.repeat(chain.to_drake, maps.n_free)
    hessian, linear, constant = quadratic_objective(problem)
    program.AddQuadraticCost(hessian / np.outer(scale, scale), linear / scale, constant, free, is_convex=True)
    lower, upper = np.empty(maps.n_joints), np.empty(maps.n_joints)
    lower[chain.index], upper[chain.index] = context.lower * chain.to_drake, context.upper * chain.to_drake
    optimization.AddPositionBounds(lower, upper)
    rows, bounds = problem.limit_constraints()
    if rows.shape[0]:
        program.AddLinearConstraint(rows / scale, np.full(bounds.shape, -np.inf), bounds, free)
    for columns, posture in ((trajectory.fixed_start, context.q_init), (trajectory.fixed_end, context.q_final)):
        for column in columns:
            fixed = posture * chain.to_drake
            program.AddBoundingBoxConstraint(fixed, fixed, points[:, column])
    optimization.AddDurationConstraint(1.0, 1.0)
    radius = np.sqrt(problem.eps) / CM_PER_METRE
    hand, world = plant.GetFrameByName(HAND_LINK), plant.world_frame()
    for j, t in enumerate(maps.times):
        if not np.any(maps.basis[0, j]):
            continue  # the end postures: no variable acts here
        point = context.path[j] / CM_PER_METRE
        if tube == "ball":
            constraint = PointToPointDistanceConstraint(
                plant, world, point, hand, np.zeros(3), 0.0, radius, chain.context
            )
        else:
            half = radius / np.sqrt(3.0)
            constraint = PositionConstraint(plant, world, point - half, point + half, hand, np.zeros(3), chain.context)
        optimization.AddPathPositionConstraint(constraint, float(t))
    start = np.zeros(program.num_vars())
    coefficients = trajectory.coefficients(maps.z0, context.q_init, context.q_final) * chain.to_drake[:, None]
    start[program.FindDecisionVariableIndices(points.ravel())] = coefficients.ravel()
    start[program.FindDecisionVariableIndex(optimization.duration())] = 1.0

    def design(result: Any) -> np.ndarray:
        return result.GetSolution(free) / scale

    label = "KinematicTrajectoryOptimization, " + ("distance ball" if tube == "ball" else "inscribed boxes")
    return Formulation(label, program, design, start)


def parameterization_gap(problem: MotionProblem, trajectory: Any, chain: DrakeChain) -> float:
    """Largest |q| difference (rad or cm) between Drake's B-spline and motionpred's at the instants, at z0."""
    from pydrake.math import BsplineBasis
    from pydrake.trajectories import BsplineTrajectory

    context = problem.context
    coefficients = trajectory.coefficients(problem.maps.z0, context.q_init, context.q_final)
    basis = BsplineBasis(trajectory.degree + 1, trajectory.n_coeffs)
    spline = BsplineTrajectory(basis, [column[:, None] for column in coefficients.T])
    drake = np.array([spline.value(t).ravel() for t in problem.maps.times])
    return float(np.max(np.abs(drake - problem.maps.sample(problem.maps.z0))))


def drake_solve(
    formulation: Formulation, label: str, solver: Any, problem: MotionProblem, repeats: int, slow_s: float
) -> Outcome:
    """Wall time of ``solver.Solve``: a warm-up solve with the solver's log (for the iterations), then the
    median of ``repeats`` solves (1 when the warm-up took over ``slow_s`` seconds)."""
    from pydrake.solvers import CommonSolverOption, SolverOptions

    program, start = formulation.program, formulation.start
    pattern = LOGS[label]
    with tempfile.TemporaryDirectory() as folder:
        log = Path(folder) / "solver.log"
        options = SolverOptions()
        options.SetOption(CommonSolverOption.kPrintFileName, str(log))
        began = time.perf_counter()
        solver.Solve(program, start, options)
        warm_up = time.perf_counter() - began
        found = pattern.findall(log.read_text(errors="replace")) if log.exists() else []
    times = []
    for _ in range(repeats if warm_up <= slow_s else 1):
        began = time.perf_counter()
        result = solver.Solve(program, start, None)
        times.append(time.perf_counter() - began)
    solution = formulation.design(result)
    distance = problem.max_distance(solution)
    return Outcome(
        f"Drake {formulation.label} + {label}",
        statistics.median(times),
        found[-1] if found else "?",
        result.get_solution_result().name,
        problem.objective(solution)[0],
        10 * distance,
        distance**2 <= 1.01 * problem.eps,
    )


def motionpred_solve(problem: MotionProblem, repeats: int) -> Outcome:
    """motionpred's default solver on the same problem (bench_interior_point's timing)."""
    seconds, result = timed(METHODS["interior_point"], problem, problem.maps.z0, repeats)
    distance = problem.max_distance(result.z)
    return Outcome(
        "motionpred solver=interior_point",
        seconds,
        str(result.iterations),
        "success" if result.success else result.message,
        problem.objective(result.z)[0],
        10 * distance,
        distance**2 <= 1.01 * problem.eps,
    )


FORMULATIONS = ("program", "kto_ball", "kto_box")


def seed_problem() -> tuple[MotionProblem, Any]:
    """The seed 21-DOF problem and its trajectory plugin (the B-spline's order, count and fixed ends)."""
    config = composed_config(EXPERIMENT)
    plugins = build_plugins(config)
    return build_problem(config, plugins)[0], plugins.trajectory


def formulation(name: str, problem: MotionProblem, trajectory: Any, chain: DrakeChain) -> Formulation:
    if name == "program":
        return program_formulation(problem, chain)
    return trajectory_formulation(problem, trajectory, chain, name.removeprefix("kto_"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="timed solves per solver after a warm-up (default 3)")
    parser.add_argument(
        "--slow", type=float, default=10.0, help="one timed solve where the warm-up took longer (s, default 10)"
    )
    parser.add_argument(
        "--formulations", nargs="+", choices=FORMULATIONS, default=list(FORMULATIONS), help="Drake programs to solve"
    )
    args = parser.parse_args()
    try:
        import pydrake  # noqa: F401
        from pydrake.solvers import IpoptSolver, SnoptSolver
    except ImportError:
        print("bench_drake: skipped: pydrake is not installed (pip install drake; it is not a motionpred dependency)")
        return
    print(machine())
    print(f"Drake {version('drake')}")
    problem, trajectory = seed_problem()
    print(
        f"seed 21-DOF example ({' '.join(EXPERIMENT)}): {problem.n_design} design variables, {problem.n_time} "
        f"instants, eps {problem.eps:g} cm^2; best known displacement {BEST_KNOWN}"
    )
    chain = DrakeChain(problem)
    q = np.random.default_rng(1).uniform(problem.model.lower, problem.model.upper)
    print("checks (the same problem on both sides):")
    print(
        f"  quadratic cost - motionpred's objective, 20 random z: largest relative difference "
        f"{check_quadratic(problem, *quadratic_objective(problem)):.1e}"
    )
    print(
        f"  Drake's hand point - motionpred's, a random posture: "
        f"{np.max(np.abs(chain.hand(q) - problem.model.fk(q))):.1e} cm"
    )
    print(
        f"  Drake's B-spline - motionpred's at the instants, z0: {parameterization_gap(problem, trajectory, chain):.1e} rad"
    )
    outcomes = [motionpred_solve(problem, max(args.repeats, 5))]
    print(f"  {outcomes[0].label}: {1e3 * outcomes[0].seconds:.1f} ms", flush=True)
    for name in args.formulations:
        for label, solver in (("SNOPT", SnoptSolver()), ("IPOPT", IpoptSolver())):
            if not solver.available() or not solver.enabled():
                print(f"  {label}: not available in this Drake build; skipped")
                continue
            outcome = drake_solve(
                formulation(name, problem, trajectory, chain), label, solver, problem, args.repeats, args.slow
            )
            outcomes.append(outcome)
            print(f"  {outcome.label}: {1e3 * outcome.seconds:.1f} ms", flush=True)
    reference = outcomes[0].seconds
    width = max(len(outcome.label) for outcome in outcomes)
    print(
        f"\n{'solver':<{width}} {'ms':>9} {'x motionpred':>12} {'iters':>6} {'status':>16} {'displacement':>12} "
        f"{'max mm':>8} {'eps met':>7}"
    )
    for outcome in outcomes:
        print(
            f"{outcome.label:<{width}} {1e3 * outcome.seconds:>9.1f} {outcome.seconds / reference:>12.1f} "
            f"{outcome.iterations:>6} {outcome.status:>16} {outcome.displacement:>12.4f} "
            f"{outcome.max_distance_mm:>8.4f} {'yes' if outcome.eps_met else 'NO':>7}"
        )
    print(f"\nload average at the end {', '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    main()
