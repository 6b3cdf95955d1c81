"""Where a batch's tasks run: in the batch's own process, in local worker processes, or as Ray tasks.

Every executor takes tasks from a :class:`~motionpred.framework.run.batch.schedule.Schedule`
and hands it each target's row as soon as it is solved; a worker that dies is
reported to the schedule (:meth:`Schedule.lost`), which decides what is retried.

* ``local`` with one worker: the batch's own process (no isolation: a crash ends the batch).
* ``local`` with several: worker processes, each with a pipe to the batch. A worker sends one
  message per solved target, so the batch always knows which target a dead worker was
  solving; a dead worker is replaced by a fresh one, which takes the retry first. Workers
  ignore SIGINT (the batch decides), stop at SIGTERM, and exit by themselves when the
  batch's process is gone.
* ``ray``: each task is a Ray generator task (:func:`_ray_task`), yielding one row per target,
  so rows stream into the summary as they come and a lost Ray worker costs only its target.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import sys
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from typing import Any, Iterator, Mapping, cast

from motionpred.framework.errors import UserError
from motionpred.framework.results.provenance import config_digest
from motionpred.framework.run.batch.schedule import Schedule, Task
from motionpred.framework.run.batch.solve import solve_task
from motionpred.framework.run.pipeline import build_plugins
from motionpred.framework.run_record import Plugins

EXECUTORS = ("local", "ray")
#: How often (s) an idle local worker checks that the batch's process still exists.
PARENT_CHECK_SECONDS = 1.0
#: How long (s) a stopped worker gets to exit after SIGTERM before it is killed.
STOP_GRACE_SECONDS = 5.0
#: Ray tasks in flight per CPU: enough to keep every CPU busy, few enough that an interrupt cancels little.
RAY_TASKS_PER_CPU = 2


def solve_in_process(
    schedule: Schedule, config: Mapping[str, Any], plugins: Plugins, directory: str | None, warm: bool
) -> None:
    """Run every task of ``schedule`` in this process, in order."""
    while (task := schedule.next_task()) is not None:
        for row in solve_task(config, plugins, task.items, directory, warm):
            schedule.solved(row)


# ------------------------------------------------------------------ local worker processes


@dataclass
class _Worker:
    process: BaseProcess
    connection: Connection
    task: Task | None = None


def solve_in_processes(
    schedule: Schedule,
    config: Mapping[str, Any],
    directory: str | None,
    warm: bool,
    workers: int,
    plugins: Plugins | None = None,
) -> None:
    """Run the tasks of ``schedule`` in ``workers`` local worker processes until none is left.

    A worker that dies is reported to the schedule and replaced by a fresh process, which
    takes the returned retry task first. Every worker is stopped (SIGTERM, then SIGKILL after
    :data:`STOP_GRACE_SECONDS`) when this returns or raises (an interrupt included).
    ``plugins``, built from ``config`` in this process, are the workers' own where they start by fork
    (a copy of this process: nothing to build again); else each worker builds them.
    """
    context = _context()
    inherited = plugins if context.get_start_method() == "fork" else None
    live: list[_Worker] = []
    stopping: list[_Worker] = []

    def start(task: Task) -> None:
        ours, theirs = context.Pipe()
        process = context.Process(
            target=_worker_main,
            args=(theirs, config, directory, warm, os.getpid(), inherited),
            daemon=True,
            name="motionpred-batch-worker",
        )
        process.start()
        theirs.close()
        worker = _Worker(process, ours)
        live.append(worker)
        give(worker, task)

    def give(worker: _Worker, task: Task | None) -> None:
        worker.task = task
        if task is None:
            live.remove(worker)
            stopping.append(worker)
        try:
            worker.connection.send(None if task is None else task.items)
        except OSError:  # it died meanwhile: its sentinel says so next
            pass

    try:
        for _ in range(workers):
            task = schedule.next_task()
            if task is None:
                break
            start(task)
        while live:
            waitables: dict[Connection | int, _Worker] = {
                **{w.connection: w for w in live},
                **{w.process.sentinel: w for w in live},
            }
            # wait returns some of the objects it was given, typed as any object it can wait on.
            for ready in cast("list[Connection | int]", wait(list(waitables))):
                worker = waitables[ready]
                if worker not in live:
                    continue
                if _receive(worker, schedule) and ready is worker.connection:
                    if worker.task is None:
                        give(worker, schedule.next_task())
                    continue
                worker.process.join()
                live.remove(worker)
                retry = schedule.lost(worker.task, _exit_reason(worker.process.exitcode)) if worker.task else None
                following = retry or schedule.next_task()
                if following is not None:
                    start(following)
    finally:
        _stop(live + stopping)


def _receive(worker: _Worker, schedule: Schedule) -> bool:
    """Every message waiting from ``worker`` into the schedule; False once its pipe is closed (it died)."""
    try:
        while worker.connection.poll():
            kind, row = worker.connection.recv()
            if kind == "row":
                schedule.solved(row)
            else:
                worker.task = None
    except (EOFError, OSError):
        return False
    return True


def _worker_main(
    connection: Connection,
    config: Mapping[str, Any],
    directory: str | None,
    warm: bool,
    parent: int,
    plugins: Plugins | None,
) -> None:
    """A worker process: build the plugins (unless given), then solve each task sent until told to stop (None)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    plugins = build_plugins(config) if plugins is None else plugins
    try:
        while os.getppid() == parent:
            if not connection.poll(PARENT_CHECK_SECONDS):
                continue
            items = connection.recv()
            if items is None:
                return
            for row in solve_task(config, plugins, items, directory, warm):
                connection.send(("row", row))
                if os.getppid() != parent:
                    return
            connection.send(("done", None))
    except (EOFError, OSError):  # the batch is gone
        return


def _stop(workers: list[_Worker]) -> None:
    """Stop worker processes: SIGTERM, a grace period, then SIGKILL; wait for each."""
    for worker in workers:
        if worker.process.is_alive():
            worker.process.terminate()
    for worker in workers:
        worker.process.join(STOP_GRACE_SECONDS)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join()
        worker.connection.close()


def _exit_reason(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"its worker process was killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"its worker process was killed by signal {-exitcode}"
    return f"its worker process exited with status {exitcode}"


def _context() -> multiprocessing.context.ForkContext | multiprocessing.context.SpawnContext:
    """fork where there is one (workers start in milliseconds, with everything imported), else spawn."""
    if "fork" in multiprocessing.get_all_start_methods() and sys.platform != "darwin":
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


# ------------------------------------------------------------------ Ray

#: Plugins built in a Ray worker process, by config digest (a worker runs many tasks of one batch).
_RAY_PLUGINS: dict[str, Plugins] = {}


def _ray_task(config: Mapping[str, Any], directory: str | None, items: list, warm: bool) -> Iterator[dict[str, Any]]:
    """A Ray generator task: one row per target of ``items``, as each is solved."""
    key = config_digest(config)
    if key not in _RAY_PLUGINS:
        _RAY_PLUGINS.clear()
        _RAY_PLUGINS[key] = build_plugins(config)
    yield from solve_task(config, _RAY_PLUGINS[key], items, directory, warm)


def solve_on_ray(
    schedule: Schedule,
    config: Mapping[str, Any],
    directory: str | None,
    warm: bool,
    workers: int,
    address: str | None = None,
) -> None:
    """Run the tasks of ``schedule`` as Ray tasks, rows streamed back as each target is solved.

    Parameters
    ----------
    address : str, optional
        A Ray cluster to connect to (``ray.init(address=...)``, e.g. ``auto`` or
        ``ray://host:10001``); None starts a local instance with ``workers`` CPUs and no
        dashboard, shut down at the end. Where Ray is already initialized, that instance is used.

    A task whose worker dies (``WorkerCrashedError`` and the like) is reported to the
    schedule; Ray itself retries nothing (``max_retries=0``). Tasks in flight are cancelled
    when this returns or raises. The workers write the run files of the first targets
    (``batch.files``) themselves: on a cluster of several machines the batch folder must be
    on a filesystem they share.
    """
    try:
        import ray
    except ImportError:
        raise UserError("batch.executor=ray needs the ray package: pip install 'motionpred[ray]'") from None
    started = not ray.is_initialized()
    if started:
        handlers = {number: signal.getsignal(number) for number in (signal.SIGINT, signal.SIGTERM)}
        try:
            ray.init(
                address=address,
                num_cpus=None if address else workers,
                include_dashboard=False,
                logging_level=logging.WARNING,
                log_to_driver=False,
            )
        except (ConnectionError, ValueError, RuntimeError) as error:
            raise UserError(
                f"batch.ray_address: cannot start or reach Ray at {address or 'a local instance'}: "
                f"{str(error).splitlines()[0] if str(error) else type(error).__name__}"
            ) from None
        for number, handler in handlers.items():  # Ray's core aborts the process on SIGTERM otherwise
            signal.signal(number, handler)
    remote = ray.remote(max_retries=0, num_cpus=1)(_ray_task)
    running: dict[ray.ObjectRefGenerator, Task] = {}
    try:
        config_ref: ray.ObjectRef[Mapping[str, Any]] = ray.put(dict(config))
        slots = RAY_TASKS_PER_CPU * max(1, int(ray.cluster_resources().get("CPU", workers)))

        def submit() -> None:
            while len(running) < slots and (task := schedule.next_task()) is not None:
                # A generator task's remote call returns an ObjectRefGenerator; Ray's stubs say ObjectRef.
                generator = cast("ray.ObjectRefGenerator", remote.remote(config_ref, directory, task.items, warm))
                running[generator] = task

        submit()
        while running:
            ready, _ = ray.wait(list(running), num_returns=1)
            # ray.wait returns some of the references it was given (here generators), typed as any reference.
            for generator in cast("list[ray.ObjectRefGenerator]", ready):
                task = running[generator]
                try:
                    reference = next(generator)
                except StopIteration:
                    del running[generator]
                    continue
                try:
                    schedule.solved(ray.get(reference))
                except ray.exceptions.RayError as error:
                    del running[generator]
                    retry = schedule.lost(task, f"its Ray worker failed ({type(error).__name__})")
                    if retry is not None:
                        schedule.pending.appendleft(retry)
            submit()
    finally:
        for generator in running:
            ray.cancel(generator, force=True)
        if started:
            ray.shutdown()
