"""An interior iterate of the lifted interior point with random multipliers, for tests of its Newton step."""

from __future__ import annotations

import numpy as np
from motionpred.framework.numerics.interior_point import _Iterate, _Solver


def random_interior_iterate(solver: _Solver, z0: np.ndarray, seed: int = 11) -> _Iterate:
    """The start from ``z0 + 0.05`` with random hand multipliers y (T, 3), ball multipliers eta in [1, 2),
    offsets sigma of about 0.002 cm and slacks w at half of eps: indefinite curvature on the seed's problem,
    so that the inertia correction runs."""
    it = solver._start(z0 + 0.05)
    rng = np.random.default_rng(seed)
    state = it.state
    y = rng.normal(scale=0.3, size=state.y.shape)
    eta = 1.0 + rng.random(state.eta.shape)
    sigma = rng.normal(scale=0.002, size=state.sigma.shape)
    w = np.full(state.w.shape, 0.5 * solver.lifted.eps)
    return it._replace(state=state._replace(y=y, eta=eta, sigma=sigma, w=w))
