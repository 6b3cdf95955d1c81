"""B-spline joint trajectories of degree p with a variable number of coefficients (seed 4.2.4, 4.4.2)."""

from __future__ import annotations

import numpy as np
from motionpred.framework.checks import positive_integer
from motionpred.framework.config.limits import MAX_N_COEFFS
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.bspline import bspline_basis, bspline_maps, clamped_knots
from motionpred.framework.registry import register
from motionpred.framework.trajectory import Trajectory, TrajectoryMaps


@register("trajectory", "bspline")
class BSplineTrajectory(Trajectory):
    """q_i(t) = sum_k P_k^(i) N_{k,p}(t) on a clamped knot vector.

    The first and last coefficients equal the end postures; with
    ``zero_end_velocity`` the first two and the last two are equal, so the end
    velocities vanish; with ``zero_end_acceleration`` too the first three and the
    last three, so the end accelerations vanish as well (the joints start and stop
    at rest as a minimum-jerk movement does). The free coefficients of joint i are the design
    variables; bounding them by the joint limits keeps the whole curve within
    the limits (convex hull property).

    Parameters
    ----------
    n_coeffs : int
        Coefficients per joint: at least degree + 1, degree + 3 with zero end velocities,
        degree + 5 with zero end accelerations too (each leaves degree - 1 free).
    degree : int
        Spline degree p (at least 1; 3 or more for a continuous acceleration, 4 or more for
        a continuous jerk).
    zero_end_velocity : bool
        Repeat the end coefficients so the velocity is zero at t = 0 and t = 1.
    zero_end_acceleration : bool
        Repeat them once more so the acceleration is zero there as well (needs
        ``zero_end_velocity``).
    """

    def __init__(
        self,
        n_coeffs: int = 8,
        degree: int = 3,
        zero_end_velocity: bool = True,
        zero_end_acceleration: bool = False,
    ) -> None:
        positive_integer("trajectory.degree", degree)
        if zero_end_acceleration and not zero_end_velocity:
            raise UserError(
                "trajectory.zero_end_acceleration=true needs trajectory.zero_end_velocity=true "
                "(a joint at rest in acceleration but moving is not a rest); set both or neither"
            )
        repeated = 1 + int(bool(zero_end_velocity)) + int(bool(zero_end_acceleration))
        minimum = degree + 2 * repeated - 1
        if isinstance(n_coeffs, int) and not isinstance(n_coeffs, bool) and n_coeffs > MAX_N_COEFFS:
            raise UserError(
                f"trajectory.n_coeffs must be at most {MAX_N_COEFFS} (motionpred.framework.config.limits.MAX_N_COEFFS); "
                f"got {n_coeffs}"
            )
        if not isinstance(n_coeffs, int) or isinstance(n_coeffs, bool) or n_coeffs < minimum:
            condition = {
                1: "with fixed ends",
                2: "with zero_end_velocity=true",
                3: "with zero_end_velocity=true and zero_end_acceleration=true",
            }[repeated]
            raise UserError(
                f"trajectory.n_coeffs must be an integer >= {minimum} for degree {degree} {condition}; got {n_coeffs!r}"
            )
        self.n_coeffs = n_coeffs
        self.degree = degree
        self.zero_end_velocity = bool(zero_end_velocity)
        self.zero_end_acceleration = bool(zero_end_acceleration)
        self.knots = clamped_knots(n_coeffs, degree)
        self.fixed_start = np.arange(repeated)
        self.fixed_end = np.arange(n_coeffs - repeated, n_coeffs)
        self.free = np.arange(repeated, n_coeffs - repeated)

    def full_basis(self, times: np.ndarray) -> np.ndarray:
        """Every basis function and its derivatives of orders 0-3 at the instants, shape (4, T, n_coeffs)."""
        return bspline_basis(self.n_coeffs, self.degree, np.asarray(times, dtype=float))

    def maps(
        self, q_init: np.ndarray, q_final: np.ndarray, times: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> TrajectoryMaps:
        return bspline_maps(self.n_coeffs, self.degree, self.fixed_start.shape[0], q_init, q_final, times, lower, upper)

    def coefficients(self, z: np.ndarray, q_init: np.ndarray, q_final: np.ndarray) -> np.ndarray:
        """All coefficients, shape (n, n_coeffs), from the design vector and the end postures."""
        n = q_init.shape[0]
        coeffs = np.empty((n, self.n_coeffs))
        coeffs[:, self.fixed_start] = q_init[:, None]
        coeffs[:, self.fixed_end] = q_final[:, None]
        coeffs[:, self.free] = z.reshape(n, -1)
        return coeffs
