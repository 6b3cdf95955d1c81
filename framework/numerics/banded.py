"""The block-banded layout of the lifted interior point's reduced matrix, and its compiled kernels.

A B-spline coefficient of degree p touches only p + 1 knot spans, so at an
instant a joint's position depends on at most p + 1 consecutive coefficients,
and an objective that sums over instants couples coefficients at most p apart.
With the design variables taken coefficient by coefficient (position
``k n + i`` for coefficient k of joint i, where z has it at ``i m + k``), the
reduced matrix of the interior point is then banded, with ``(b + 1) n - 1``
subdiagonals for a coefficient bandwidth b: its Cholesky factor costs
``O(N ((b + 1) n)^2)`` instead of ``O(N^3)``, linear in the number of
coefficients.

Storage is LAPACK's lower band form (``dpbtrf``): ``band[d, q]`` holds the
entry (q + d, q) of the permuted matrix, for ``d < width``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np  # noqa: E402
from motionpred.framework.numerics.numba_cache import kernel  # (sets the cache folder before numba compiles)

#: The banded factorization is used where the band holds at most this fraction of the matrix's columns
#: (``width <= BAND_FRACTION N``); at half (12 coefficients of a cubic B-spline) the dense Cholesky (LAPACK's
#: blocked dpotrf) and its pull-back are as fast, within the noise, so the tested dense path stays there.
#: Measured by ``benchmarks/bench_coefficients.py`` (see docs/performance.md).
BAND_FRACTION = 0.4


@dataclass(frozen=True)
class BandLayout:
    """The coefficient-major order of z and the band that holds the reduced matrix.

    Attributes
    ----------
    order : ndarray, shape (N,), int64
        ``order[p]`` is the index in z of the permuted position p (``p = k n + i`` for ``z[i m + k]``).
    width : int
        Rows of the band storage: the diagonal and ``width - 1`` subdiagonals.
    first, count : ndarray, shape (T,), int64
        The first nonzero basis column at each instant and how many follow it (0 where none).
    """

    order: np.ndarray
    width: int
    first: np.ndarray
    count: np.ndarray


def coefficient_bandwidth(matrix: np.ndarray, n_joints: int, n_free: int) -> int:
    """The largest ``|k - h|`` over the nonzero entries ((i, k), (l, h)) of an (N, N) matrix in z's order."""
    pattern = np.abs(matrix.reshape(n_joints, n_free, n_joints, n_free)).max(axis=(0, 2)) > 0.0
    rows, columns = np.nonzero(pattern)
    return int(np.abs(rows - columns).max(initial=0))


def basis_support(basis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first nonzero column of each row of ``basis`` (T, m) and the count up to its last one (0 where none)."""
    nonzero = basis != 0.0
    present = nonzero.any(axis=1)
    first = np.where(present, nonzero.argmax(axis=1), 0)
    last = np.where(present, basis.shape[1] - 1 - nonzero[:, ::-1].argmax(axis=1), -1)
    return first.astype(np.int64), np.where(present, last - first + 1, 0).astype(np.int64)


def band_layout(basis: np.ndarray, n_joints: int, coupling: int, force: bool | None = None) -> BandLayout | None:
    """The band layout for a position basis (T, m), or None where the dense factorization is the faster.

    Parameters
    ----------
    basis : ndarray, shape (T, m)
    n_joints : int
    coupling : int
        The coefficient bandwidth of the other terms of the matrix (objective Hessian, sampled limits).
    force : bool or None
        None: banded where ``width <= BAND_FRACTION N``; True: banded; False: dense (None returned).
    """
    n_free = basis.shape[1]
    first, count = basis_support(basis)
    bandwidth = max(int(count.max(initial=1)) - 1, coupling)
    width = min((bandwidth + 1) * n_joints, n_joints * n_free)
    if force is False or (force is None and width > BAND_FRACTION * n_joints * n_free):
        return None
    order = (np.arange(n_joints)[None, :] * n_free + np.arange(n_free)[:, None]).ravel().astype(np.int64)
    return BandLayout(order=order, width=width, first=first, count=count)


@kernel
def pull_back_band(matrices, basis, first, count, width):  # pragma: no cover - compiled
    """``sum_j Phi_j^T M_j Phi_j`` in band storage (width, N) (a Fortran-ordered array, as LAPACK takes it),
    for joint-space matrices M (T, n, n) (symmetric) and the basis (T, m) with its support ``first``,
    ``count`` (T,)."""
    samples, n, _ = matrices.shape
    m = basis.shape[1]
    columns = np.zeros((n * m, width))  # columns[q, d] is band[d, q]: a column's entries side by side
    for t in range(samples):
        for c in range(count[t]):
            h = first[t] + c
            for a in range(c, count[t]):
                k = first[t] + a
                weight = basis[t, k] * basis[t, h]
                for j in range(n):
                    q = h * n + j
                    start = j if k == h else 0
                    for i in range(start, n):
                        columns[q, k * n + i - q] += weight * matrices[t, j, i]  # M symmetric: row j, read in order
    return columns.T


@kernel
def gather_band(matrix, order, width):  # pragma: no cover - compiled
    """The band (width, N) (Fortran-ordered) of a symmetric (N, N) matrix in z's order, permuted by ``order``,
    and the largest ``|entry|`` outside the band (0 where the matrix is banded)."""
    size = order.shape[0]
    columns = np.zeros((size, width))
    outside = 0.0
    for q in range(size):
        row = order[q]
        for p in range(q, size):
            value = matrix[row, order[p]]
            if p - q < width:
                columns[q, p - q] = value
            elif abs(value) > outside:
                outside = abs(value)
    return columns.T, outside


@kernel
def band_cholesky_solve(factor, order, rhs):  # pragma: no cover - compiled
    """Solve ``A x = rhs`` (N,) in z's order, with ``factor`` (width, N) the lower band Cholesky factor
    (LAPACK dpbtrf's) of A permuted by ``order``."""
    width, size = factor.shape
    x = np.zeros(size)
    for p in range(size):
        x[p] = rhs[order[p]]
    for j in range(size):
        value = x[j]
        for d in range(1, min(width, j + 1)):
            value -= factor[d, j - d] * x[j - d]
        x[j] = value / factor[0, j]
    for j in range(size - 1, -1, -1):
        value = x[j]
        for d in range(1, min(width, size - j)):
            value -= factor[d, j] * x[j + d]
        x[j] = value / factor[0, j]
    out = np.zeros(size)
    for p in range(size):
        out[order[p]] = x[p]
    return out
