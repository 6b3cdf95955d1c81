"""Two pieces of work at once: one in a forked child process, one in this process.

A report's figures are independent, and each costs Python time in matplotlib (artists, ticks, text
layout) rather than pixels, so the one lever that halves a report's wall time on a machine with two
cores is to draw half of them in a second process. A forked child inherits the imported modules
and the data, so it starts in milliseconds (a spawned one would import matplotlib again, about 1 s).

Forking is used where the batch executor also forks (``fork`` available and not macOS, whose system
frameworks are not fork-safe), where this process may run on two or more cores, and only while it
runs no other thread (a fork copies no thread, and a lock one of them held would stay locked in the
child); elsewhere both pieces run here, one after the other.

A child's outcome comes back through a pipe as a pickle (:func:`send_outcome`, :func:`read_outcome`):
its result, or the exception it raised, which is raised again in the parent.
"""

from __future__ import annotations

import os
import pickle
import sys
import threading
from typing import Any, BinaryIO, Callable, TypeVar

First = TypeVar("First")
Second = TypeVar("Second")


def can_fork() -> bool:
    """Whether :func:`in_two_processes` forks here: ``fork`` exists, not macOS, two or more cores, one thread."""
    if not hasattr(os, "fork") or sys.platform == "darwin":
        return False
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    return cores >= 2 and threading.active_count() == 1


def in_two_processes(first: Callable[[], First], second: Callable[[], Second]) -> tuple[First, Second]:
    """``(first(), second())``, with ``first`` run in a forked child while ``second`` runs here.

    ``first``'s result must pickle; an exception it raises is raised here (after ``second`` has
    finished), as it was raised in the child. Where :func:`can_fork` is false both run here in turn.
    """
    if not can_fork():
        return first(), second()
    read_end, write_end = os.pipe()
    child = os.fork()
    if child == 0:  # the child: run ``first``, send its outcome, and leave without running any exit handler
        status = 1
        try:
            os.close(read_end)
            status = send_outcome(write_end, first)
        finally:
            os._exit(status)
    os.close(write_end)
    try:
        mine = second()
    finally:
        received = read_outcome(os.fdopen(read_end, "rb"), child)
    return received(), mine


class ChildGone(RuntimeError):
    """A forked child ended without sending its outcome (it was killed)."""


def send_outcome(write_end: int, work: Callable[[], Any]) -> int:
    """Run ``work`` and write its outcome (result or exception, pickled) to ``write_end``, then close it.

    For a forked child; returns its exit status: 0 where ``work`` returned, 1 where it raised.
    """
    status = 0
    try:
        outcome = pickle.dumps((True, work()))
    except BaseException as error:  # noqa: BLE001 - every failure goes back to the parent
        status = 1
        try:
            outcome = pickle.dumps((False, error))
        except Exception:  # noqa: BLE001 - an exception that does not pickle goes back as its text
            outcome = pickle.dumps((False, RuntimeError(f"{type(error).__name__}: {error}")))
    with os.fdopen(write_end, "wb") as stream:
        stream.write(outcome)
    return status


def read_outcome(stream: BinaryIO, child: int) -> Callable[[], Any]:
    """Read the outcome the forked ``child`` writes to the pipe ``stream`` (closed here), and wait for the child.

    Returns a function that gives the child's result or raises its exception (call it where the
    outcome is wanted: after this process's own piece of work has finished).
    """
    with stream:
        received = stream.read()
    os.waitpid(child, 0)
    if not received:
        raise ChildGone("a forked process drawing the report ended without a result")
    succeeded, value = pickle.loads(received)

    def outcome() -> Any:
        if not succeeded:
            raise value
        return value

    return outcome
