"""Solver plugins: one per algorithm (constrained: interior_point, gauss_newton_sqp, ipopt, nlopt_slsqp,
scipy_slsqp; penalty: levenberg_marquardt, scipy_lbfgsb, nlopt_lbfgs), and the old names sqp and penalty, which
report their replacements."""

from motionpred.plugins.solvers import (  # noqa: F401
    gauss_newton,
    interior_point,
    ipopt,
    lbfgs,
    levenberg_marquardt,
    renamed,
    slsqp,
)
