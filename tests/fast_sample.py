"""Parametrized cases of which only a sample runs in the fast subset (``python -m pytest -m "not slow"``).

Each case of a command-line table runs a whole command (its config composed by Hydra, about 1 s): the
fast subset keeps one case in :data:`FAST_EVERY`, the full suite runs them all.
"""

from __future__ import annotations

from typing import Any, Sequence

import pytest

#: One case in this many (the first, then every this-many-th) stays in the fast subset.
FAST_EVERY = 6


def sampled(cases: Sequence[tuple[Any, ...]], ids: Sequence[str]) -> list[Any]:
    """``cases`` as ``pytest.param`` with ``ids``, every :data:`FAST_EVERY`-th unmarked and the others marked slow."""
    return [
        pytest.param(*case, id=name, marks=() if index % FAST_EVERY == 0 else pytest.mark.slow)
        for index, (case, name) in enumerate(zip(cases, ids))
    ]
