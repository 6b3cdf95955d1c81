"""A first compilation shared with a helper process: it compiles, into the same cache, the kernels a run reaches later.

numba compiles a kernel in the process that first calls it, one at a time (under
its compiler lock), and most of a compilation is Python (typing and lowering), so
a first run's compilations use one core. When a run's first kernel compilation
starts (an empty or outdated cache) and a core is spare (the load average at least
half a core below the number of cores), :func:`start_helper` starts one helper process
(``python -m motionpred.framework.numerics.compile_helper``) that compiles
:func:`late_kernels`: the interior point's Newton direction first, the largest kernel,
which the run reaches after about as much compiling of its own as the helper needs to
start and compile it, then the other kernels of a seed solve in the reverse of the
order the solve first calls them (the safeguard and the line search's first), so that
the run, taking them in its order, meets the helper half way.

Each kernel is compiled once, by one of the two: before compiling a kernel, a process
claims it, by name and argument types (:func:`claim`: a file created exclusively in a
folder the two share, named in ``MOTIONPRED_COMPILE_CLAIMS``). The run's kernels look in numba's cache through
:class:`SharedCache`: where a kernel is not there and the helper has claimed it, the
run waits until the helper has cached it (a second file, ``KEY.done``) and loads it
(milliseconds); where nobody has, the run claims it and compiles it, and the helper
passes it by. Where the helper ends before it has cached a kernel, the run compiles
it. The helper is ended, and the folder removed, when the run's process exits. The
signatures are those of the dense factorization; a banded problem compiles its
Newton direction itself, without waiting (another signature, another claim).

On a loaded machine the helper would only take time from the run, so it is not
started there. Set ``MOTIONPRED_COMPILE_HELPER=0`` to compile in one process, ``1`` to
start the helper whatever the load.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

#: ``0``: no helper (so in the helper's own environment); ``1``: a helper whatever the load; unset: where a core
#: is spare.
HELPER_VARIABLE = "MOTIONPRED_COMPILE_HELPER"
#: The folder in which the run and its helper claim the kernels they compile (set in the helper's environment).
CLAIMS_VARIABLE = "MOTIONPRED_COMPILE_CLAIMS"
#: The kernel modules whose first compilation starts the helper.
KERNEL_MODULES = ("motionpred.framework.numerics.lifted_kernels", "motionpred.framework.numerics.dh_numba")
#: Seconds between two looks for the helper's ``KEY.done`` while the run waits for a kernel.
POLL_SECONDS = 0.002

#: The helper, the claims folder and the id of the process that started them, once started (a process forked from
#: that one, a batch worker, finds them here but does not share its compilations: the helper is not its child).
_STARTED: list[tuple[subprocess.Popen, Path, int]] = []


def late_kernels() -> list[tuple[object, tuple]]:
    """The kernels the helper compiles, in its order, each with arguments of the types a dense solve passes (any
    sizes: numba specializes on types only): ``(dispatcher, arguments)``. The Newton direction first, then the
    others a seed solve calls, latest first; not the first kernel, :func:`~.lifted_kernels.bound_gaps`, whose
    compilation starts the helper."""
    from motionpred.framework.numerics import dh_numba
    from motionpred.framework.numerics import lifted_kernels as kernels

    vector, flags, pairs, blocks = np.zeros(2), np.zeros(2, dtype=np.bool_), np.zeros((2, 3)), np.zeros((2, 3, 1))
    state = kernels.LiftedState(pairs, vector, pairs, vector, vector, vector, vector)
    gaps = kernels.BoundGaps(vector, vector, flags, flags, 1.0)
    linearization = kernels.Linearization(vector, blocks, np.zeros((2, 1)))
    system = kernels.ReducedSystem(np.zeros((2, 2), order="F"), None, 0.0, vector, vector, vector)
    table = (vector, vector, vector, vector, vector, flags, vector, np.zeros((4, 4)))
    return [
        (kernels.newton_direction, (system, state, gaps, linearization, vector, 0.1, pairs, vector)),
        (kernels.safeguard, (vector, vector, vector, vector, vector, vector, flags, flags, 0.1, 10.0)),
        (kernels.dual_fraction, (vector, vector, vector, vector, vector, vector, flags, flags, 0.99)),
        (kernels.primal_fraction, (vector, vector, vector, vector, vector, flags, flags, 0.99)),
        (kernels.barrier_slope, (vector, vector, vector, vector, vector, vector, flags, flags, 0.1)),
        (kernels.barrier_logs, (vector, vector, vector, flags, flags)),
        (kernels.joint_matrices, (None, flags, blocks, pairs, blocks, pairs, vector, vector)),
        (kernels.bound_barrier_diagonal, (vector, vector, vector, vector, flags, flags)),
        (kernels.optimality_parts, (linearization, vector, pairs, pairs, state, gaps)),
        (kernels.violation, (pairs, pairs, pairs, vector)),
        (dh_numba.hand_jacobians, (*table, pairs)),
        (kernels.postures, (pairs, pairs, vector)),
    ]


def kernel_name(dispatcher: Any) -> str:
    """A kernel's module and qualified name, ``motionpred.framework.numerics.lifted_kernels.newton_direction``."""
    return f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__qualname__}"


def claim_key(name: str, signature: Any) -> str:
    """What one compilation is claimed by: the kernel's name and a digest of its argument types (a tuple of numba
    types), so that a signature the helper does not compile (the banded Newton direction) is not waited for."""
    digest = hashlib.sha1(str(tuple(signature)).encode(), usedforsecurity=False).hexdigest()[:16]
    return f"{name}-{digest}"


def claim(folder: Path, key: str) -> bool:
    """Claim the compilation ``key`` (:func:`claim_key`) in ``folder`` for this process (a file holding its process
    id, created only where there is none): whether this process got it."""
    try:
        descriptor = os.open(folder / key, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    with os.fdopen(descriptor, "w") as claimed:
        claimed.write(str(os.getpid()))
    return True


def compile_late_kernels(folder: Path | None = None) -> None:
    """Compile (or load) :func:`late_kernels` for their arguments' types, into numba's cache; with a claims
    ``folder``, only those this process claims first, each marked ``KEY.done`` once cached."""
    from numba import typeof

    for dispatcher, arguments in late_kernels():
        signature = tuple(typeof(argument) for argument in arguments)
        key = claim_key(kernel_name(dispatcher), signature)
        if folder is not None and not claim(folder, key):
            continue
        dispatcher.compile(signature)  # type: ignore[attr-defined]
        if folder is not None:
            (folder / f"{key}.done").touch()


def wait_for_helper(key: str) -> bool:
    """Where this process has started a helper that has claimed the compilation ``key`` (:func:`claim_key`): wait
    until the helper has cached it (True) or has ended (False). Where nobody has claimed it, claim it for this
    process (False)."""
    if not _STARTED or _STARTED[0][2] != os.getpid():
        return False
    helper, folder, _ = _STARTED[0]
    if claim(folder, key):
        return False
    done = folder / f"{key}.done"
    while not done.exists():
        if helper.poll() is not None:
            return done.exists()
        time.sleep(POLL_SECONDS)
    return True


class SharedCache:
    """numba's cache of one kernel (its ``FunctionCache``), looked up with the helper: a kernel that is not in the
    cache and that the helper compiles is waited for and loaded (:func:`wait_for_helper`). Everything else is the
    wrapped cache's."""

    def __init__(self, cache: Any, name: str) -> None:
        self._cache = cache
        self._name = name

    def load_overload(self, signature: Any, target_context: Any) -> Any:
        """The compiled kernel for ``signature`` from the cache, after waiting for the helper where it compiles it;
        None where it is not there (numba then compiles it)."""
        loaded = self._cache.load_overload(signature, target_context)
        if loaded is None and wait_for_helper(claim_key(self._name, signature)):
            loaded = self._cache.load_overload(signature, target_context)
        return loaded

    def __getattr__(self, attribute: str) -> Any:
        return getattr(self._cache, attribute)


def share(dispatcher: Any) -> Any:
    """Look up ``dispatcher``'s compiled kernels with the helper (:class:`SharedCache`); returns the dispatcher."""
    dispatcher._cache = SharedCache(dispatcher._cache, kernel_name(dispatcher))
    return dispatcher


def spare_core() -> bool:
    """Whether there are two cores or more and the load average (1 minute) is at least half a core below their
    number."""
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # no load average (Windows): assume a spare core where there are two
        load = 1.0
    cores = os.cpu_count() or 1
    return cores >= 2 and cores - load >= 0.5


def start_helper(module: str, key: str = "") -> None:
    """Start the helper process, once per process, where a kernel of :data:`KERNEL_MODULES` compiles (``key``, its
    :func:`claim_key`, which this process then claims), as ``MOTIONPRED_COMPILE_HELPER`` says (unset: where
    :func:`spare_core`)."""
    chosen = os.environ.get(HELPER_VARIABLE)
    if _STARTED or module not in KERNEL_MODULES or chosen == "0" or (chosen != "1" and not spare_core()):
        return
    folder = Path(tempfile.mkdtemp(prefix="motionpred-compile-"))
    if key:
        claim(folder, key)
    helper = subprocess.Popen(
        [sys.executable, "-m", "motionpred.framework.numerics.compile_helper"],
        env={**os.environ, HELPER_VARIABLE: "0", CLAIMS_VARIABLE: str(folder)},
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _STARTED.append((helper, folder, os.getpid()))
    atexit.register(_end, helper, folder)


def listen() -> None:
    """Start the helper (:func:`start_helper`) when numba next compiles a kernel of ours (imports numba)."""
    from numba.core import event

    class FirstCompile(event.Listener):
        def on_start(self, event_) -> None:
            dispatcher = event_.data["dispatcher"]
            start_helper(dispatcher.py_func.__module__, claim_key(kernel_name(dispatcher), event_.data["args"]))

        def on_end(self, event_) -> None:
            pass

    event.register("numba:compile", FirstCompile())


def _end(helper: subprocess.Popen, folder: Path) -> None:
    """End the helper where it still runs (the run needs nothing more of it) and remove the claims folder."""
    if helper.poll() is None:
        helper.terminate()
        helper.wait()
    shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    claims = os.environ.get(CLAIMS_VARIABLE)
    compile_late_kernels(Path(claims) if claims else None)
