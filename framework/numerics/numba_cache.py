"""Where numba keeps its compiled kernels: a user-writable cache folder, set before numba is imported.

numba's ``cache=True`` writes beside the source file by default, which fails
(and recompiles on every run) where the package is installed read-only, as
from a wheel into a system or shared environment. Unless the user has set
``NUMBA_CACHE_DIR``, the kernels go to ``$XDG_CACHE_HOME/motionpred/numba``
(``~/.cache/motionpred/numba`` without it). Import this module before defining kernels.

Compiling the kernels takes seconds (up to about a minute on a loaded machine) and happens once
after installing; a process that compiles one says so on stderr first
(:class:`CompileNotice`), so that the first run does not look stuck. Loading them from the cache
prints nothing.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TextIO


def cache_folder() -> Path:
    """The folder numba caches compiled kernels in: ``NUMBA_CACHE_DIR`` if set, else the user cache folder."""
    chosen = os.environ.get("NUMBA_CACHE_DIR")
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "motionpred" / "numba"


os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_folder()))
if "numba" in sys.modules:  # imported already (by another package): its config read the environment then
    from numba.core import config as _numba_config

    if not _numba_config.CACHE_DIR:
        _numba_config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]


from numba.core import event as _numba_event  # noqa: E402  (after the cache folder is set)

#: The line a process prints before it compiles its first kernel, with the cache folder filled in.
COMPILE_LINE = (
    "motionpred: compiling the solver's numba kernels (once after installing: seconds, up to a minute "
    "on a loaded machine); they are cached in {folder}"
)


class CompileNotice(_numba_event.Listener):
    """Prints :data:`COMPILE_LINE` once, when numba starts compiling a function (a cache miss).

    numba fires the ``numba:compile`` event only where it compiles; a kernel loaded from the
    cache does not, so a run with a warm cache prints nothing.

    Parameters
    ----------
    stream : text stream, optional
        Where the line goes; default ``sys.stderr`` at the time of printing.
    """

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = stream
        self.shown = False

    def on_start(self, event: _numba_event.Event) -> None:
        if self.shown:
            return
        self.shown = True
        stream = self.stream if self.stream is not None else sys.stderr
        print(COMPILE_LINE.format(folder=os.environ["NUMBA_CACHE_DIR"]), file=stream, flush=True)

    def on_end(self, event: _numba_event.Event) -> None:
        """Nothing: the line is printed at the start only."""


#: The process's notice, registered for every numba compilation.
NOTICE = CompileNotice()
_numba_event.register("numba:compile", NOTICE)
