"""A report process forked in advance: it imports the report's modules while the caller works (a batch solves).

A batch's report began with its imports, matplotlib most of them: 0.5 s of CPU in the batch's
process (numpy and pandas loaded already), 1.2-3.3 s of wall time at a load of 4-7 on a shared
2-core machine. :func:`report_in_advance` forks a child before the batch's workers start; the child
imports the report's modules and loads the plugins (the posture snapshots rebuild a model), then
waits. :meth:`ReportProcess.write` sends it the folder and the summary; the child writes the report
(:func:`motionpred.framework.report.report.write_report`, which forks once more to draw half of the
figures) and sends back the page's path, or the exception it raised, which is raised here. The
child writes one report and ends, so it runs without garbage collection (its objects are freed at
its end): the collector's scans of the objects it inherited and imported were a fifth of a report's
CPU, and each scan copied pages that the fork had left shared.

Where :func:`~motionpred.framework.report.forked.can_fork` is false, where no report is wanted, or
where the child was killed before it sent the report, the report is written in this process. The child
ignores SIGINT (the batch decides what an interrupt stops, and still writes the report of what
finished) and is killed when the context ends without a report asked of it.
"""

from __future__ import annotations

import gc
import os
import pickle
import signal
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator

import pandas as pd
from motionpred.framework.report.forked import ChildGone, can_fork, read_outcome, send_outcome

#: Bytes of the request's length, sent before the pickled request.
LENGTH_BYTES = 8


@contextmanager
def report_in_advance(wanted: bool = True) -> Iterator[ReportProcess]:
    """A :class:`ReportProcess`, forked now where ``wanted`` and :func:`can_fork`; ended with the context."""
    process = ReportProcess.fork() if wanted and can_fork() else ReportProcess(None)
    try:
        yield process
    finally:
        process.close()


class ReportProcess:
    """Writes one report, in a child forked in advance (``child``: its pid, request and result pipes) or here."""

    def __init__(self, child: tuple[int, BinaryIO, BinaryIO] | None) -> None:
        self.child = child

    @classmethod
    def fork(cls) -> ReportProcess:
        """Fork the child, which prepares the report's modules and then waits for :meth:`write`."""
        request_read, request_write = os.pipe()
        result_read, result_write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: never returns into the caller's code, and runs no exit handler
            status = 1
            try:
                os.close(request_write)
                os.close(result_read)
                status = serve(request_read, result_write)
            finally:
                os._exit(status)
        os.close(request_read)
        os.close(result_write)
        return cls((pid, os.fdopen(request_write, "wb"), os.fdopen(result_read, "rb")))

    def write(self, sweep_dir: Path, summary: pd.DataFrame) -> Path:
        """Write ``<sweep_dir>/report.html`` and its figures from ``summary`` (as ``write_report``); returns its path."""
        if self.child is not None:
            pid, request, result = self.child
            payload = pickle.dumps((Path(sweep_dir), summary))
            try:
                with request:
                    request.write(len(payload).to_bytes(LENGTH_BYTES, "little") + payload)
            except BrokenPipeError:  # the child is gone: its outcome is empty
                pass
            try:
                outcome = read_outcome(result, pid)
            except ChildGone:  # killed before or while it wrote the report: the report is written here
                outcome = None
            self.child = None
            if outcome is not None:
                return outcome()
        from motionpred.framework.report.report import write_report

        return write_report(sweep_dir, summary)

    def close(self) -> None:
        """End a child that was not asked for a report, or was interrupted while it wrote one."""
        if self.child is None:
            return
        pid, request, result = self.child
        self.child = None
        try:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):  # interrupted just after it was waited for
            pass
        request.close()
        result.close()


def serve(request: int, result: int) -> int:
    """The child's work: prepare, read one request from ``request``, write the report, send the outcome to ``result``.

    Returns the child's exit status (0: the report was written, 1: the outcome is an exception).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def work() -> Path:
        from motionpred.framework.registry import load_plugins
        from motionpred.framework.report.report import write_report

        load_plugins()
        # One report and this process ends: no garbage collection (see the module's docstring).
        gc.freeze()
        gc.disable()
        with os.fdopen(request, "rb") as stream:
            length = int.from_bytes(stream.read(LENGTH_BYTES), "little")
            payload = stream.read(length)
        if len(payload) != length or not length:
            raise RuntimeError("the report process got no complete request")
        sweep_dir, summary = pickle.loads(payload)
        return write_report(sweep_dir, summary)

    return send_outcome(result, work)
