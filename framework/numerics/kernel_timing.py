"""The time numba spends loading (from its cache) and compiling the compiled kernels, apart from their work.

numba loads or compiles a kernel on its first call with new argument types,
holding its global compiler lock; a listener on the lock's events
(``numba:compiler_lock``) adds up the time it is held, outermost holds only.
The solve and posture times a run reports leave it out
(:class:`motionpred.framework.solve_strategy.SolveStrategy`,
:func:`motionpred.framework.run.pipeline.run`), which report it apart, so that a
first solve in a fresh process reports the solve's own time.
:func:`announce_compiles` prints one line when numba compiles (a first run, or
one after the cache was cleared), which takes seconds.

The clock starts when the first kernel module is imported
(:mod:`motionpred.framework.numerics.numba_cache` calls :func:`start_clock`), so
that importing this module does not import numba, nor does a run that needs no kernel.
"""

from __future__ import annotations

import os
import time
from typing import TextIO


class _Clock:
    """Seconds between the outermost start and end events, summed."""

    def __init__(self) -> None:
        self.depth = 0
        self.began = 0.0
        self.seconds = 0.0

    def on_start(self, event) -> None:
        if self.depth == 0:
            self.began = time.perf_counter()
        self.depth += 1

    def on_end(self, event) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.seconds += time.perf_counter() - self.began


_CLOCK = _Clock()
_STARTED: list[bool] = []
_STREAMS: list[TextIO] = []  # where a first compilation is announced


def start_clock() -> None:
    """Time numba's compiler lock from now on, and announce compilations where asked (once per process;
    imports numba)."""
    if _STARTED:
        return
    from numba.core import event

    class LockListener(event.Listener):
        def on_start(self, event_) -> None:
            _CLOCK.on_start(event_)

        def on_end(self, event_) -> None:
            _CLOCK.on_end(event_)

    class CompileNotice(event.Listener):  # numba_cache has set NUMBA_CACHE_DIR before it starts the clock
        def on_start(self, event_) -> None:
            while _STREAMS:
                stream = _STREAMS.pop()
                if stream.closed:  # asked for by a run that has ended (its captured stderr, in tests)
                    continue
                print(
                    "motionpred: compiling the numerical kernels (first run only, several seconds; cached in "
                    f"{os.environ['NUMBA_CACHE_DIR']})",
                    file=stream,
                    flush=True,
                )

        def on_end(self, event_) -> None:
            pass

    event.register("numba:compiler_lock", LockListener())
    event.register("numba:compile", CompileNotice())
    _STARTED.append(True)


def kernel_seconds() -> float:
    """Seconds spent loading and compiling kernels in this process so far (wall time; 0 before the clock
    starts)."""
    return _CLOCK.seconds


def announce_compiles(stream: TextIO) -> None:
    """Print one line to ``stream`` when numba next compiles a kernel in this process (not when it loads one
    from its cache); does not import numba. Asking again for the same stream (a sweep's jobs in one process)
    still prints one line."""
    if stream not in _STREAMS:
        _STREAMS.append(stream)
