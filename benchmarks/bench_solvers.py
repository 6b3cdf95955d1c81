"""The solver comparison table of docs/performance.md: every solver plugin, constrained and penalty, on a few problems.

Each row is a problem (config overrides, as for ``motionpred``); each column an
algorithm family: its constrained solver on the constrained rows, its penalty solver on the penalty row. A cell gives the median solve time (``solve_seconds`` of
repeated solves of the already built problem), the iterations, the objective
and whether eps is met at every instant.

Run (one BLAS thread)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_solvers.py [--repeats 3]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402

from bench_performance import timed_solve  # noqa: E402  (the script's folder is on sys.path)

#: Rows: a label and the overrides of the problem (the constrained form, but for the ``seed_15dof_dot`` row).
PROBLEMS = [
    ("seed 21-DOF example (84 vars, all-zero start posture)", []),
    ("same, from the neutral posture", ["initial_posture=neutral"]),
    ("same, start predicted for (20, -40, 0) cm", ["initial_posture=predict", "start=[20,-40,0]"]),
    (
        "seed 15-DOF, SQP, 13 coefficients (165 vars)",
        [
            "model=santos15",
            "trajectory.n_coeffs=13",
            "trajectory.zero_end_velocity=false",
            "objective=[displacement,inconsistency,nonsmoothness]",
        ],
    ),
    ("seed 15-DOF, penalty (165 vars)", ["+experiment=seed_15dof_dot"]),
]
#: Columns: a label, the constrained solver and the penalty solver of the column (None: no such solver).
COLUMNS = (
    ("interior point | Levenberg-Marquardt", "interior_point", "levenberg_marquardt"),
    ("Gauss-Newton SQP", "gauss_newton_sqp", None),
    ("scipy SLSQP | L-BFGS-B", "scipy_slsqp", "scipy_lbfgsb"),
    ("nlopt SLSQP | LBFGS", "nlopt_slsqp", "nlopt_lbfgs"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="solves per cell (default 3; fewer past 10 s)")
    args = parser.parse_args()
    print(f"| problem | {' | '.join(column for column, _, _ in COLUMNS)} |")
    print(f"|---|{'---|' * len(COLUMNS)}")
    for label, overrides in PROBLEMS:
        cells = []
        penalty = "+experiment=seed_15dof_dot" in overrides
        for _, constrained, penalized in COLUMNS:
            solver = penalized if penalty else constrained
            if solver is None:
                cells.append("-")
                continue
            solve = timed_solve([*overrides, f"solver={solver}"], args.repeats)
            met = (
                "eps met"
                if solve.metrics["eps_met_at_instants"]
                else f"eps not met ({10 * solve.metrics['max_distance_cm']:.2f} mm)"
            )
            cells.append(f"{solve.seconds:.3g} s, {solve.iterations} it, {solve.metrics['objective']:.5g}, {met}")
        print(f"| {label} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    main()
