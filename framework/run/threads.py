"""One BLAS and OpenMP thread per process for solves, unless the config says otherwise."""

from __future__ import annotations

from contextlib import AbstractContextManager

from threadpoolctl import threadpool_limits


def limited_threads(threads: int) -> AbstractContextManager:
    """A context in which BLAS (OpenBLAS, MKL) and OpenMP use at most ``threads`` threads (the setting ``threads``,
    default 1: the solves are small, 84-273 design variables, so a second thread only contends for the cores with
    other runs of a sweep or a batch)."""
    return threadpool_limits(limits=threads)
