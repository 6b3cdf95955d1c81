"""Test session settings."""

import os

# One BLAS thread: the solves here are small, and BLAS threads on a shared 2-core machine only contend.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
# The Ray tests' local clusters without token authentication: Ray 2.60 and later otherwise write a token to
# ~/.ray/auth_token, and from 2.61 on read the mode once, so it is set before any test imports ray.
os.environ.setdefault("RAY_AUTH_MODE", "disabled")
