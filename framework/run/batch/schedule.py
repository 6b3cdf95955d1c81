"""Which of a batch's targets are still to be solved, and what a lost worker costs.

The batch hands out tasks (a chunk of targets, solved in order by one worker)
and receives one row per solved target, whatever the executor. A worker that
dies (``kill -9``, the out-of-memory killer, a crash in native code) loses only
the target it was solving: the first target of its task without a row. That
target is retried once, alone, as a task of its own (in a fresh worker where the
executor can choose one); where the retry dies too, the target gets the status
``crashed``. The targets of the task that it had not reached are queued again.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, Callable

from motionpred.framework.run.batch.solve import Item


@dataclass
class Task:
    """A chunk of targets for one worker; ``retry``: a target whose worker died, solved again alone."""

    items: list[Item]
    retry: bool = False


class Schedule:
    """The tasks to hand out, the targets solved, and the handling of a worker lost in a task.

    Parameters
    ----------
    chunks : list of list of Item
        The batch's tasks, in the order to hand them out.
    on_row : callable
        ``on_row(row)`` for each target's summary row as it arrives (solved, or crashed).
    crashed_row : callable
        ``crashed_row(item, reason)``: the summary row of a target whose worker died twice.
    """

    def __init__(
        self,
        chunks: list[list[Item]],
        on_row: Callable[[dict[str, Any]], None],
        crashed_row: Callable[[Item, str], dict[str, Any]],
    ) -> None:
        self.pending: deque[Task] = deque(Task(list(chunk)) for chunk in chunks if chunk)
        self.done: set[int] = set()
        self.retried: set[int] = set()
        self._on_row = on_row
        self._crashed_row = crashed_row

    def next_task(self) -> Task | None:
        """The next task to hand out, or None when none is waiting."""
        return self.pending.popleft() if self.pending else None

    def solved(self, row: dict[str, Any]) -> None:
        """A target's row arrived (its ``job`` is the target's index); a retried target's row gets
        ``retried`` true."""
        index = int(row["job"])
        self.done.add(index)
        self._on_row({**row, "retried": True} if index in self.retried else row)

    def lost(self, task: Task, reason: str) -> Task | None:
        """The worker solving ``task`` died (``reason``: how); returns the retry task, if any.

        The first target of ``task`` without a row is the one the worker was solving: it is
        retried once (the returned task, to be run next, in a fresh worker where possible),
        or, where it was already being retried, reported ``crashed``. The targets after it are
        queued again at the front.
        """
        left = [item for item in task.items if item[0] not in self.done]
        if not left:
            return None
        suspect, rest = left[0], left[1:]
        if rest:
            self.pending.appendleft(Task(rest))
        if suspect[0] in self.retried:
            self.solved(self._crashed_row(suspect, reason))
            return None
        self.retried.add(suspect[0])
        return Task([suspect], retry=True)
