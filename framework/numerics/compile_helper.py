"""A first compilation shared with a helper process: it compiles, into the same cache, the kernels a run reaches last.

numba compiles a kernel in the process that first calls it, one at a time (under
its compiler lock), and most of a compilation is Python (typing and lowering), so
a first run's compilations use one core. When a run's first kernel compilation
starts (an empty or outdated cache) and a core is spare (the load average at least
half a core below the number of cores), :func:`start_helper` starts one helper process
(``python -m motionpred.framework.numerics.compile_helper``) that compiles :func:`late_kernels`: the interior point's Newton direction first, the largest
kernel, then the kernels of the line search and the safeguard, in the reverse of
the order a solve first calls them. Each one the helper has cached when the run
reaches it, the run loads (milliseconds) instead of compiling; one the run reaches
first, both compile, the same code, and either write is whole (numba writes its
cache files by renaming). The helper is ended when the run's process exits. The
signatures are those of the dense factorization; a banded problem compiles its
Newton direction itself.

On a loaded machine the helper would only take time from the run, so it is not
started there. Set ``MOTIONPRED_COMPILE_HELPER=0`` to compile in one process, ``1`` to
start the helper whatever the load.
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys

import numpy as np

#: ``0``: no helper (so in the helper's own environment); ``1``: a helper whatever the load; unset: where a core
#: is spare.
HELPER_VARIABLE = "MOTIONPRED_COMPILE_HELPER"
#: The kernel modules whose first compilation starts the helper.
KERNEL_MODULES = ("motionpred.framework.numerics.lifted_kernels", "motionpred.framework.numerics.dh_numba")

_STARTED: list[subprocess.Popen] = []


def late_kernels() -> list[tuple[object, tuple]]:
    """The kernels the helper compiles, in its order, each with arguments of the types a dense solve passes (any
    sizes: numba specializes on types only): ``(dispatcher, arguments)``."""
    from motionpred.framework.numerics import lifted_kernels as kernels

    vector, flags, pairs = np.zeros(2), np.zeros(2, dtype=np.bool_), np.zeros((2, 3))
    state = kernels.LiftedState(pairs, vector, pairs, vector, vector, vector, vector)
    gaps = kernels.BoundGaps(vector, vector, flags, flags, 1.0)
    linearization = kernels.Linearization(vector, np.zeros((2, 3, 1)), np.zeros((2, 1)))
    system = kernels.ReducedSystem(np.zeros((2, 2), order="F"), None, 0.0, vector, vector, vector)
    return [
        (kernels.newton_direction, (system, state, gaps, linearization, vector, 0.1, pairs, vector)),
        (kernels.safeguard, (vector, vector, vector, vector, vector, vector, flags, flags, 0.1, 10.0)),
        (kernels.dual_fraction, (vector, vector, vector, vector, vector, vector, flags, flags, 0.99)),
        (kernels.primal_fraction, (vector, vector, vector, vector, vector, flags, flags, 0.99)),
        (kernels.barrier_slope, (vector, vector, vector, vector, vector, vector, flags, flags, 0.1)),
        (kernels.barrier_logs, (vector, vector, vector, flags, flags)),
    ]


def compile_late_kernels() -> None:
    """Compile (or load) :func:`late_kernels` for their arguments' types, into numba's cache."""
    from numba import typeof

    for dispatcher, arguments in late_kernels():
        dispatcher.compile(tuple(typeof(argument) for argument in arguments))  # type: ignore[attr-defined]


def spare_core() -> bool:
    """Whether there are two cores or more and the load average (1 minute) is at least half a core below their
    number."""
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # no load average (Windows): assume a spare core where there are two
        load = 1.0
    cores = os.cpu_count() or 1
    return cores >= 2 and cores - load >= 0.5


def start_helper(module: str) -> None:
    """Start the helper process, once per process, where a kernel of :data:`KERNEL_MODULES` compiles, as
    ``MOTIONPRED_COMPILE_HELPER`` says (unset: where :func:`spare_core`)."""
    chosen = os.environ.get(HELPER_VARIABLE)
    if _STARTED or module not in KERNEL_MODULES or chosen == "0" or (chosen != "1" and not spare_core()):
        return
    helper = subprocess.Popen(
        [sys.executable, "-m", "motionpred.framework.numerics.compile_helper"],
        env={**os.environ, HELPER_VARIABLE: "0"},
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _STARTED.append(helper)
    atexit.register(_end, helper)


def listen() -> None:
    """Start the helper (:func:`start_helper`) when numba next compiles a kernel of ours (imports numba)."""
    from numba.core import event

    class FirstCompile(event.Listener):
        def on_start(self, event_) -> None:
            start_helper(event_.data["dispatcher"].py_func.__module__)

        def on_end(self, event_) -> None:
            pass

    event.register("numba:compile", FirstCompile())


def _end(helper: subprocess.Popen) -> None:
    """End the helper where it still runs (the run needs nothing more of it)."""
    if helper.poll() is None:
        helper.terminate()
        helper.wait()


if __name__ == "__main__":
    compile_late_kernels()
