"""Clamped B-spline joint trajectories as linear maps of their free coefficients."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from motionpred.framework.trajectory import ORDERS, TrajectoryMaps

#: Basis arrays kept by :func:`bspline_basis` (distinct instants and spline sizes): a batch worker uses two,
#: the problem's instants and the dense grid of the metrics; at most 4 x 32 MB at the bounds of
#: :mod:`motionpred.framework.config.limits` (10 x 999 + 1 dense instants, 100 coefficients).
BASES_KEPT = 4


def clamped_knots(n_coeffs: int, degree: int) -> np.ndarray:
    """The clamped knot vector with evenly spaced distinct knots, shape (n_coeffs + degree + 1,).

    8 coefficients of degree 3 give {0, 0, 0, 0, .2, .4, .6, .8, 1, 1, 1, 1}.
    """
    inner = np.linspace(0.0, 1.0, n_coeffs - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def bspline_basis(n_coeffs: int, degree: int, times: np.ndarray) -> np.ndarray:
    """Every basis function on :func:`clamped_knots` and its derivatives of orders 0-3, shape (4, T, n_coeffs).

    The array is read-only: it is computed once per distinct ``(n_coeffs, degree, times)``
    among the last :data:`BASES_KEPT` (every target of a batch samples the same instants).
    """
    return _basis(n_coeffs, degree, np.asarray(times, dtype=float).tobytes())


@lru_cache(maxsize=BASES_KEPT)
def _basis(n_coeffs: int, degree: int, times_bytes: bytes) -> np.ndarray:
    """Cox-de Boor: the basis functions of degrees 0 to ``degree`` at the instants, then each derivative from
    those of one degree lower, ``d N_{i,p} = p (N_{i,p-1} / (u_{i+p} - u_i) - N_{i+1,p-1} / (u_{i+p+1} - u_{i+1}))``
    (0 where a denominator is). Times outside the knots extend the end pieces, as scipy's ``BSpline`` does."""
    times = np.frombuffer(times_bytes)
    knots = clamped_knots(n_coeffs, degree)
    span = np.clip(np.searchsorted(knots, times, side="right") - 1, degree, n_coeffs - 1)
    degrees = [(np.arange(knots.shape[0] - 1)[None, :] == span[:, None]).astype(float)]  # degree 0, (T, m - 1)
    for order in range(1, degree + 1):
        lower = degrees[-1]
        count = knots.shape[0] - order - 1
        left = _ratio(times[:, None] - knots[None, :count], knots[order : order + count] - knots[:count])
        right = _ratio(
            knots[None, order + 1 : order + 1 + count] - times[:, None],
            knots[order + 1 : order + 1 + count] - knots[1 : 1 + count],
        )
        degrees.append(left * lower[:, :count] + right * lower[:, 1 : count + 1])
    basis = np.zeros((ORDERS, times.shape[0], n_coeffs))
    for derivative in range(min(ORDERS, degree + 1)):
        values = degrees[degree - derivative]
        for order in range(degree - derivative + 1, degree + 1):
            count = knots.shape[0] - order - 1
            values = order * (
                _ratio(values[:, :count], knots[order : order + count] - knots[:count])
                - _ratio(values[:, 1 : count + 1], knots[order + 1 : order + 1 + count] - knots[1 : 1 + count])
            )
        basis[derivative] = values
    basis.flags.writeable = False
    return basis


def _ratio(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    """``numerator / denominator`` (broadcast over the last axis), 0 where the denominator is 0."""
    safe = np.where(denominator == 0.0, 1.0, denominator)
    return np.where(denominator == 0.0, 0.0, numerator / safe)


def bspline_maps(
    n_coeffs: int,
    degree: int,
    repeated: int,
    q_init: np.ndarray,
    q_final: np.ndarray,
    times: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> TrajectoryMaps:
    """The maps of ``q_i(t) = sum_k P_k^(i) N_{k,p}(t)`` with the first and last ``repeated`` coefficients fixed.

    Parameters
    ----------
    n_coeffs, degree : int
        Coefficients per joint and spline degree.
    repeated : int
        How many coefficients at each end equal the end posture (1: fixed ends; 2: also zero end velocities).
    q_init, q_final : ndarray, shape (n,)
        End postures (rad; cm for prismatic joints).
    times : ndarray, shape (T,)
        Instants in [0, 1].
    lower, upper : ndarray, shape (n,)
        Joint limits: the bounds of every free coefficient (the curve stays within them by the convex hull property).

    Returns
    -------
    TrajectoryMaps
        Design vector: the free coefficients joint by joint, ``n (n_coeffs - 2 repeated)`` of them; its
        start ``z0`` spaces them evenly from ``q_init`` to ``q_final``.
    """
    times = np.asarray(times, dtype=float)
    full = bspline_basis(n_coeffs, degree, times)
    free = np.arange(repeated, n_coeffs - repeated)
    start_weight = full[:, :, :repeated].sum(axis=2)
    end_weight = full[:, :, n_coeffs - repeated :].sum(axis=2)
    offset = start_weight[:, :, None] * q_init + end_weight[:, :, None] * q_final
    fraction = free / (n_coeffs - 1)
    z0 = (q_init[:, None] + (q_final - q_init)[:, None] * fraction[None, :]).ravel()
    return TrajectoryMaps(
        times=times,
        basis=full[:, :, free],
        offset=offset,
        z0=z0,
        lower=np.repeat(lower, free.shape[0]),
        upper=np.repeat(upper, free.shape[0]),
        sampled_limits=False,
    )
