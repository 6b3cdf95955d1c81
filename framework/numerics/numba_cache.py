"""Where numba keeps its compiled kernels: a user-writable cache folder, set before numba is imported.

numba's ``cache=True`` writes beside the source file by default, which fails
(and recompiles on every run) where the package is installed read-only, as
from a wheel into a system or shared environment. Unless the user has set
``NUMBA_CACHE_DIR``, the kernels go to ``$XDG_CACHE_HOME/motionpred/numba``
(``~/.cache/motionpred/numba`` without it); they are optimized at LLVM level
:data:`KERNEL_OPT_LEVEL` unless ``NUMBA_OPT`` says otherwise, set on numba's config rather than
in the environment, so that the processes a run starts keep their own defaults. Import this module before defining kernels (with :func:`kernel`
and :func:`inner_kernel`); it also
starts the clock of kernel loading (:mod:`motionpred.framework.numerics.kernel_timing`), which also
announces a first compilation (seconds, up to a minute on a loaded machine) so that a first run does not
look stuck.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, TypeVar

Function = TypeVar("Function", bound=Callable)


def cache_folder() -> Path:
    """The folder numba caches compiled kernels in: ``NUMBA_CACHE_DIR`` if set, else the user cache folder."""
    chosen = os.environ.get("NUMBA_CACHE_DIR")
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "motionpred" / "numba"


#: LLVM's optimization level for the kernels where the user has not set ``NUMBA_OPT`` (numba's default
#: is 3). At 1 a first ``motionpred`` run compiles its kernels in 10-15 % less time (8.1-8.7 s against
#: 9.7-9.8 s; most of a compile is numba's typing and lowering, which no level changes) and the seed solve
#: takes as long (29-33 ms CPU at either level); the results are the same to the last bit, since without
#: fast-math LLVM may not reorder floating-point operations at any level.
KERNEL_OPT_LEVEL = "1"

_CHOOSE_LEVEL = "NUMBA_OPT" not in os.environ
os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_folder()))

from motionpred.framework.numerics.kernel_timing import start_clock  # noqa: E402

start_clock()  # imports numba, which reads its environment
from numba.core import config as _numba_config  # noqa: E402

# Where numba was imported before this module, read NUMBA_CACHE_DIR now (a no-op otherwise): numba reads its
# environment again only when a NUMBA_ variable has changed, which would then reset the level to its default.
_numba_config.reload_config()
if _CHOOSE_LEVEL:  # on numba's config, before a compilation builds its LLVM passes at this level
    _numba_config.OPT = type(_numba_config.OPT)(KERNEL_OPT_LEVEL)  # type: ignore[attr-defined]

from motionpred.framework.numerics.compile_helper import listen, share  # noqa: E402

listen()  # a first compilation shares its work with a helper process


def kernel(function: Function) -> Function:
    """Compile ``function`` as one of the project's kernels: with numba's ``njit``, cached on disk, without the
    C-callable wrapper (``no_cfunc_wrapper``) that numba otherwise compiles beside the Python one for
    ``cfunc`` callers (there are none), which costs compile time and nothing else; its cache looked up with the
    compile helper (:func:`~motionpred.framework.numerics.compile_helper.share`), so that a kernel the helper
    compiles is loaded, not compiled twice."""
    from numba import njit

    options: dict[str, Any] = {"cache": True, "no_cfunc_wrapper": True}  # options numba's stubs do not list
    return share(njit(**options)(function))


def inner_kernel(function: Function) -> Function:
    """As :func:`kernel` for a kernel that only other kernels call: without the Python wrapper either
    (``no_cpython_wrapper``), whose unboxing of every argument costs compile time; calling it from Python
    raises numba's ``TypeError``."""
    from numba import njit

    options: dict[str, Any] = {"cache": True, "no_cfunc_wrapper": True, "no_cpython_wrapper": True}
    return share(njit(**options)(function))
