"""Trajectory parameterizations (plugins/trajectories): B-splines and the sixth-order polynomial."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.errors import UserError
from motionpred.framework.numerics.bspline import bspline_basis
from motionpred.framework.registry import REGISTRY
from motionpred.framework.testing import check_trajectory_maps
from motionpred.plugins.trajectories.bspline import BSplineTrajectory, clamped_knots
from motionpred.plugins.trajectories.poly6 import Poly6Trajectory
from scipy.interpolate import BSpline

TIMES = np.linspace(0.0, 1.0, 43)


def postures(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Random end postures (rad) inside limits of -2..2.5 rad for n joints."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), np.full(n, -2.0), np.full(n, 2.5)


# --- knots -------------------------------------------------------------------------------------------------


def test_knots_8_coefficients_degree_3() -> None:
    expected = [0, 0, 0, 0, 0.2, 0.4, 0.6, 0.8, 1, 1, 1, 1]
    np.testing.assert_allclose(clamped_knots(8, 3), expected, atol=1e-15)
    np.testing.assert_allclose(BSplineTrajectory(n_coeffs=8, degree=3).knots, expected, atol=1e-15)


def test_knots_13_coefficients_degree_3() -> None:
    knots = BSplineTrajectory(n_coeffs=13, degree=3, zero_end_velocity=False).knots
    assert knots.shape == (17,)
    np.testing.assert_allclose(knots[:4], 0.0)
    np.testing.assert_allclose(knots[-4:], 1.0)
    np.testing.assert_allclose(np.diff(knots[3:14]), 0.1, atol=1e-15)
    np.testing.assert_allclose(knots[3:14], np.arange(11) / 10, atol=1e-15)


# --- design-variable counts --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "trajectory, n_joints, expected",
    [
        (BSplineTrajectory(n_coeffs=13, degree=3, zero_end_velocity=False), 15, 165),
        (BSplineTrajectory(n_coeffs=8, degree=3, zero_end_velocity=True), 21, 84),
        (Poly6Trajectory(), 21, 21),
    ],
    ids=["bspline13-15dof", "bspline8-zero-velocity-21dof", "poly6-21dof"],
)
def test_design_variable_counts(trajectory, n_joints: int, expected: int) -> None:
    q_init, q_final, lower, upper = postures(n_joints)
    maps = trajectory.maps(q_init, q_final, TIMES, lower, upper)
    assert maps.n_design == expected
    assert maps.z0.shape == maps.lower.shape == maps.upper.shape == (expected,)
    assert maps.basis.shape == (4, TIMES.shape[0], expected // n_joints)
    assert maps.offset.shape == (4, TIMES.shape[0], n_joints)


# --- B-splines against scipy's BSpline built from the full coefficients ---------------------------------

BSPLINES = [
    {"n_coeffs": 8, "degree": 3, "zero_end_velocity": True},
    {"n_coeffs": 13, "degree": 3, "zero_end_velocity": False},
    {"n_coeffs": 6, "degree": 2, "zero_end_velocity": False},
    {"n_coeffs": 9, "degree": 4, "zero_end_velocity": True},
    {"n_coeffs": 5, "degree": 1, "zero_end_velocity": False},
    {"n_coeffs": 10, "degree": 3, "zero_end_velocity": True, "zero_end_acceleration": True},
    {"n_coeffs": 12, "degree": 5, "zero_end_velocity": True, "zero_end_acceleration": True},
]


@pytest.mark.parametrize("options", BSPLINES, ids=lambda o: "-".join(f"{v}" for v in o.values()))
def test_bspline_maps_equal_direct_evaluation(options: dict) -> None:
    trajectory = BSplineTrajectory(**options)
    q_init, q_final, lower, upper = postures(4, seed=1)
    maps = trajectory.maps(q_init, q_final, TIMES, lower, upper)
    z = np.random.default_rng(2).uniform(-1.5, 1.5, maps.n_design)
    coeffs = trajectory.coefficients(z, q_init, q_final)
    assert coeffs.shape == (4, options["n_coeffs"])
    p, n_coeffs = options["degree"], options["n_coeffs"]
    knots = np.r_[np.zeros(p), np.linspace(0, 1, n_coeffs - p + 1), np.ones(p)]
    curve = BSpline(knots, coeffs.T, p)
    for order in range(4):
        direct = curve.derivative(order)(TIMES) if order <= p else np.zeros((TIMES.shape[0], 4))
        np.testing.assert_allclose(maps.sample(z, order), direct, rtol=1e-10, atol=1e-9, err_msg=f"order {order}")


def test_bspline_basis_is_kept_per_instants_and_read_only() -> None:
    """Each distinct (size, degree, instants) gets its own basis, the same array again for the same ones."""
    dense = np.linspace(0.0, 1.0, 421)
    bases = [bspline_basis(8, 3, times) for times in (TIMES, dense, TIMES[::-1], TIMES)]
    assert bases[3] is bases[0] and not bases[0].flags.writeable
    knots = clamped_knots(8, 3)
    for basis, times in zip(bases, (TIMES, dense, TIMES[::-1])):
        assert basis.shape == (4, times.shape[0], 8)
        for order in range(4):
            reference = BSpline(knots, np.eye(8), 3).derivative(order)(times)
            np.testing.assert_allclose(basis[order], reference, rtol=0, atol=1e-13 * np.abs(reference).max())
    reference = BSpline(clamped_knots(9, 3), np.eye(9), 3)(TIMES)
    np.testing.assert_allclose(bspline_basis(9, 3, TIMES)[0], reference, rtol=0, atol=1e-15)
    with pytest.raises(ValueError):
        bases[0][0, 0, 0] = 1.0


@pytest.mark.parametrize("n_coeffs, degree", [(5, 1), (6, 2), (4, 3), (13, 3), (10, 5)])
def test_bspline_basis_and_derivatives_equal_scipys(n_coeffs: int, degree: int) -> None:
    """Cox-de Boor against scipy's BSpline, derivatives of orders 0-3, at the ends, on the knots and beyond them."""
    knots = clamped_knots(n_coeffs, degree)
    times = np.concatenate([np.linspace(0.0, 1.0, 43), knots, [-0.1, 1.05]])
    basis = bspline_basis(n_coeffs, degree, times)
    spline = BSpline(knots, np.eye(n_coeffs), degree)
    for order in range(4):
        reference = (spline.derivative(order) if order else spline)(times) if order <= degree else 0.0 * basis[order]
        np.testing.assert_allclose(
            basis[order], reference, rtol=0, atol=1e-13 * max(1.0, float(np.abs(reference).max()))
        )


def test_bspline_coefficients_fix_the_ends() -> None:
    q_init, q_final, lower, upper = postures(3)
    for zero_velocity, repeated in ((True, 2), (False, 1)):
        trajectory = BSplineTrajectory(n_coeffs=9, zero_end_velocity=zero_velocity)
        maps = trajectory.maps(q_init, q_final, TIMES, lower, upper)
        coeffs = trajectory.coefficients(np.arange(maps.n_design, dtype=float), q_init, q_final)
        for k in range(repeated):
            np.testing.assert_array_equal(coeffs[:, k], q_init)
            np.testing.assert_array_equal(coeffs[:, -1 - k], q_final)
        np.testing.assert_array_equal(coeffs[:, repeated : 9 - repeated].ravel(), np.arange(maps.n_design))


def test_zero_end_velocity() -> None:
    q_init, q_final, lower, upper = postures(5)
    z_rng = np.random.default_rng(3)
    on = BSplineTrajectory(n_coeffs=8, zero_end_velocity=True).maps(q_init, q_final, TIMES, lower, upper)
    velocity = on.sample(z_rng.uniform(-1, 1, on.n_design), 1)
    np.testing.assert_allclose(velocity[[0, -1]], 0.0, atol=1e-12)
    assert np.max(np.abs(velocity[1:-1])) > 0.1
    off = BSplineTrajectory(n_coeffs=8, zero_end_velocity=False).maps(q_init, q_final, TIMES, lower, upper)
    velocity = off.sample(z_rng.uniform(-1, 1, off.n_design), 1)
    assert np.all(np.abs(velocity[[0, -1]]) > 1e-3)


@pytest.mark.parametrize("degree", [3, 4, 5])
def test_zero_end_acceleration_against_scipy(degree: int) -> None:
    """Three equal end coefficients: scipy's BSpline of the full coefficients has zero end velocity AND acceleration,
    while the same spline with two (zero_end_velocity only) accelerates at both ends."""
    q_init, q_final, lower, upper = postures(4, seed=7)
    n_coeffs = degree + 7
    knots = clamped_knots(n_coeffs, degree)
    z_rng = np.random.default_rng(8)
    for acceleration, at_rest in ((True, (1, 2)), (False, (1,))):
        trajectory = BSplineTrajectory(
            n_coeffs=n_coeffs, degree=degree, zero_end_velocity=True, zero_end_acceleration=acceleration
        )
        maps = trajectory.maps(q_init, q_final, TIMES, lower, upper)
        assert maps.n_free == n_coeffs - (6 if acceleration else 4)
        z = z_rng.uniform(-1, 1, maps.n_design)
        curve = BSpline(knots, trajectory.coefficients(z, q_init, q_final).T, degree)
        ends = np.array([0.0, 1.0])
        np.testing.assert_allclose(curve(ends), [q_init, q_final], atol=1e-12)
        for order in at_rest:
            np.testing.assert_allclose(curve.derivative(order)(ends), 0.0, atol=1e-9)
            np.testing.assert_allclose(maps.sample(z, order)[[0, -1]], 0.0, atol=1e-9)
        acceleration_at_ends = np.abs(curve.derivative(2)(ends))
        assert acceleration or np.all(acceleration_at_ends > 1e-3)
        # the sampled maps against scipy's derivatives at every instant
        for order in range(4):
            np.testing.assert_allclose(maps.sample(z, order), curve.derivative(order)(TIMES), rtol=1e-10, atol=1e-8)


def test_zero_end_acceleration_by_finite_differences() -> None:
    """The sampled velocity's forward difference at each end: the acceleration there, 0 with three equal end
    coefficients (the velocity grows like jerk t^2 / 2) and the sampled acceleration itself with two."""
    q_init, q_final, lower, upper = postures(3, seed=9)
    h = 1e-7
    times = np.array([0.0, h, 1.0 - h, 1.0])
    z_rng = np.random.default_rng(10)
    for acceleration in (True, False):
        trajectory = BSplineTrajectory(n_coeffs=10, zero_end_velocity=True, zero_end_acceleration=acceleration)
        maps = trajectory.maps(q_init, q_final, times, lower, upper)
        z = z_rng.uniform(-1, 1, maps.n_design)
        velocity = maps.sample(z, 1)
        slopes = np.array([(velocity[1] - velocity[0]) / h, (velocity[3] - velocity[2]) / h])
        sampled = maps.sample(z, 2)[[0, -1]]
        np.testing.assert_allclose(slopes, sampled, atol=1e-3 * max(1.0, float(np.max(np.abs(sampled)))))
        if acceleration:
            np.testing.assert_allclose(slopes, 0.0, atol=1e-3)
        else:
            assert np.all(np.abs(slopes) > 0.1)
        np.testing.assert_allclose(maps.sample(z, 0)[[0, -1]], [q_init, q_final], atol=1e-14)


@pytest.mark.parametrize("zero_velocity", [True, False])
def test_initial_guess_is_evenly_spaced(zero_velocity: bool) -> None:
    n_coeffs = 10
    q_init, q_final, lower, upper = postures(4)
    trajectory = BSplineTrajectory(n_coeffs=n_coeffs, zero_end_velocity=zero_velocity)
    maps = trajectory.maps(q_init, q_final, TIMES, lower, upper)
    free = maps.z0.reshape(4, -1)
    first = 2 if zero_velocity else 1
    expected = q_init[:, None] + (q_final - q_init)[:, None] * np.arange(first, n_coeffs - first)[None, :] / (
        n_coeffs - 1
    )
    np.testing.assert_allclose(free, expected, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(
        np.diff(free, axis=1),
        np.repeat(((q_final - q_init) / (n_coeffs - 1))[:, None], free.shape[1] - 1, axis=1),
        atol=1e-14,
    )
    # coefficients on the straight joint-space line: every joint follows one monotone profile s(t)
    s = (maps.sample(maps.z0, 0) - q_init) / (q_final - q_init)
    np.testing.assert_allclose(s, np.repeat(s[:, :1], 4, axis=1), atol=1e-12)
    np.testing.assert_allclose(s[[0, -1], 0], [0.0, 1.0], atol=1e-14)
    assert np.all(np.diff(s[:, 0]) > 0)


def test_bounds_equal_the_limits() -> None:
    n = 4
    q_init, q_final = np.zeros(n), np.ones(n) * 0.5
    lower, upper = np.array([-1.0, -2.0, -0.5, 0.0]), np.array([1.0, 0.5, 2.0, 3.0])
    maps = BSplineTrajectory(n_coeffs=8).maps(q_init, q_final, TIMES, lower, upper)
    np.testing.assert_array_equal(maps.lower.reshape(n, -1), np.repeat(lower[:, None], 4, axis=1))
    np.testing.assert_array_equal(maps.upper.reshape(n, -1), np.repeat(upper[:, None], 4, axis=1))
    assert maps.sampled_limits is False


@pytest.mark.parametrize(
    "options", BSPLINES + [None], ids=lambda o: "poly6" if o is None else "-".join(f"{v}" for v in o.values())
)
def test_maps_pass_the_contract_check(options: dict | None) -> None:
    trajectory = Poly6Trajectory() if options is None else BSplineTrajectory(**options)
    check_trajectory_maps(trajectory)
    check_trajectory_maps(trajectory, n_joints=7, seed=5)


# --- poly6 -------------------------------------------------------------------------------------------------


def poly6_direct(q_init: np.ndarray, q_final: np.ndarray, a: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Qi + (Qf - Qi)(10 t^3 - 15 t^4 + 6 t^5) + a (t^6 - 3 t^5 + 3 t^4 - t^3) and derivatives 1-3, (4, T, n)."""
    t = t[:, None]
    blend = [
        10 * t**3 - 15 * t**4 + 6 * t**5,
        30 * t**2 - 60 * t**3 + 30 * t**4,
        60 * t - 180 * t**2 + 120 * t**3,
        60 - 360 * t + 360 * t**2,
    ]
    free = [
        t**6 - 3 * t**5 + 3 * t**4 - t**3,
        6 * t**5 - 15 * t**4 + 12 * t**3 - 3 * t**2,
        30 * t**4 - 60 * t**3 + 36 * t**2 - 6 * t,
        120 * t**3 - 180 * t**2 + 72 * t - 6,
    ]
    out = np.stack([blend[k] * (q_final - q_init) + free[k] * a for k in range(4)])
    out[0] += q_init
    return out


def test_poly6_equals_its_formula() -> None:
    q_init, q_final, lower, upper = postures(6)
    maps = Poly6Trajectory().maps(q_init, q_final, TIMES, lower, upper)
    a = np.random.default_rng(4).uniform(-5, 5, 6)
    expected = poly6_direct(q_init, q_final, a, TIMES)
    for order in range(4):
        np.testing.assert_allclose(
            maps.sample(a, order), expected[order], rtol=1e-12, atol=1e-10, err_msg=f"order {order}"
        )


def test_poly6_zero_end_velocity_and_acceleration() -> None:
    q_init, q_final, lower, upper = postures(3)
    maps = Poly6Trajectory().maps(q_init, q_final, TIMES, lower, upper)
    a = np.array([4.0, -7.0, 0.3])
    q = maps.sample(a, 0)
    np.testing.assert_allclose(q[0], q_init, atol=1e-14)
    np.testing.assert_allclose(q[-1], q_final, atol=1e-14)
    for order in (1, 2):
        np.testing.assert_allclose(maps.sample(a, order)[[0, -1]], 0.0, atol=1e-12)


def test_poly6_initial_guess_and_limits() -> None:
    q_init, q_final, lower, upper = postures(3)
    maps = Poly6Trajectory().maps(q_init, q_final, TIMES, lower, upper)
    np.testing.assert_array_equal(maps.z0, 0.0)
    assert np.all(np.isneginf(maps.lower)) and np.all(np.isposinf(maps.upper))
    assert maps.sampled_limits is True
    # a = 0 is the quintic
    s = 10 * TIMES**3 - 15 * TIMES**4 + 6 * TIMES**5
    np.testing.assert_allclose(maps.sample(maps.z0), q_init + s[:, None] * (q_final - q_init), atol=1e-14)


# --- config errors -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "options, field",
    [
        ({"n_coeffs": 5, "degree": 3, "zero_end_velocity": True}, "trajectory.n_coeffs"),
        ({"n_coeffs": 3, "degree": 3, "zero_end_velocity": False}, "trajectory.n_coeffs"),
        ({"n_coeffs": 8.0}, "trajectory.n_coeffs"),
        ({"n_coeffs": "8"}, "trajectory.n_coeffs"),
        ({"degree": 0}, "trajectory.degree"),
        ({"degree": -1}, "trajectory.degree"),
        ({"degree": 2.5}, "trajectory.degree"),
        ({"degree": True}, "trajectory.degree"),
        ({"n_coeffs": 7, "degree": 3, "zero_end_acceleration": True}, "trajectory.n_coeffs"),
        ({"zero_end_velocity": False, "zero_end_acceleration": True}, "trajectory.zero_end_acceleration"),
        ({"zero_end_acceleration": "yes"}, "trajectory.zero_end_acceleration"),
    ],
)
def test_bad_options_raise_user_error(options: dict, field: str) -> None:
    with pytest.raises(UserError, match=field.replace(".", r"\.")) as error:
        REGISTRY.create("trajectory", {"name": "bspline", **options})
    assert "\n" not in str(error.value)


def test_minimum_n_coeffs_are_accepted() -> None:
    assert BSplineTrajectory(n_coeffs=6, degree=3, zero_end_velocity=True).free.shape == (2,)
    assert BSplineTrajectory(n_coeffs=4, degree=3, zero_end_velocity=False).free.shape == (2,)
    with pytest.raises(UserError, match=r">= 6"):
        BSplineTrajectory(n_coeffs=5, degree=3, zero_end_velocity=True)
    assert BSplineTrajectory(n_coeffs=8, degree=3, zero_end_acceleration=True).free.shape == (2,)
    with pytest.raises(
        UserError, match=r">= 8 for degree 3 with zero_end_velocity=true and zero_end_acceleration=true"
    ):
        BSplineTrajectory(n_coeffs=7, degree=3, zero_end_acceleration=True)


# --- the contract check catches mistakes -------------------------------------------------------------------


class _SlowVelocity(BSplineTrajectory):
    """A B-spline whose velocity map is off by 1 %."""

    def maps(self, q_init, q_final, times, lower, upper):
        maps = super().maps(q_init, q_final, times, lower, upper)
        basis, offset = maps.basis.copy(), maps.offset.copy()
        basis[1] *= 0.99
        offset[1] *= 0.99
        return type(maps)(
            times=maps.times,
            basis=basis,
            offset=offset,
            z0=maps.z0,
            lower=maps.lower,
            upper=maps.upper,
            sampled_limits=maps.sampled_limits,
        )


class _LooseEnd(Poly6Trajectory):
    """A polynomial whose free shape does not vanish at t = 1."""

    def maps(self, q_init, q_final, times, lower, upper):
        maps = super().maps(q_init, q_final, times, lower, upper)
        basis = maps.basis.copy()
        basis[0] += np.asarray(times)[:, None] ** 7
        basis[1] += 7 * np.asarray(times)[:, None] ** 6
        basis[2] += 42 * np.asarray(times)[:, None] ** 5
        basis[3] += 210 * np.asarray(times)[:, None] ** 4
        return type(maps)(
            times=maps.times,
            basis=basis,
            offset=maps.offset,
            z0=maps.z0,
            lower=maps.lower,
            upper=maps.upper,
            sampled_limits=maps.sampled_limits,
        )


def test_maps_check_catches_a_wrong_derivative() -> None:
    with pytest.raises(AssertionError, match=r"derivative order 1 vs d/dt of order 0"):
        check_trajectory_maps(_SlowVelocity())


def test_maps_check_catches_a_wrong_end_posture() -> None:
    with pytest.raises(AssertionError, match=r"position at t = 1 for a random z vs the end posture"):
        check_trajectory_maps(_LooseEnd())
