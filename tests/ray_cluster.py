"""A two-node Ray cluster on this machine for the tests: ``ray start --head`` and ``ray start --address``.

Each node is a ``ray start --block`` process of its own session, on a free port and a
temporary folder of its own, so that another Ray instance on the machine is left alone
(``ray stop`` would stop every Ray process of the user). :meth:`LocalRayCluster.stop`
ends the processes this cluster started (its nodes and every process they started,
the Ray workers included) and waits until they are gone.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Ray's token authentication (on by default for a new local cluster since Ray 2.5x, with a token written to
#: ~/.ray) is off for the test's cluster and its driver: the cluster is local and short-lived.
AUTH_MODE = "disabled"
#: How long (s) a node gets to come up before the test gives up.
START_SECONDS = 120.0
#: How long (s) the nodes get to stop after SIGTERM before their processes are killed.
STOP_SECONDS = 15.0


def _ray_command() -> str:
    return str(Path(sys.executable).with_name("ray"))


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _children() -> dict[int, list[int]]:
    """Every live process's children, by parent pid (from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(parent, []).append(int(entry.name))
    return children


def descendants(pid: int) -> list[int]:
    """``pid``'s live descendants (children, their children, ...)."""
    children, found, queue = _children(), [], [pid]
    while queue:
        for child in children.get(queue.pop(), []):
            found.append(child)
            queue.append(child)
    return found


def alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def titled(pids: list[int], prefix: bytes) -> list[int]:
    """The processes of ``pids`` whose command line starts with ``prefix`` (Ray titles a task's worker ``ray::NAME``)."""
    found = []
    for pid in pids:
        try:
            if (Path("/proc") / str(pid) / "cmdline").read_bytes().startswith(prefix):
                found.append(pid)
        except OSError:
            continue
    return found


class LocalRayCluster:
    """A head node and a worker node, ``cpus`` CPUs each, started by :meth:`start`; :attr:`address` to connect to.

    The driver (the test's process) must have ``RAY_AUTH_MODE`` set to :data:`AUTH_MODE` too.
    """

    def __init__(self, cpus: int = 1) -> None:
        self.cpus = cpus
        from ray.util import get_node_ip_address

        self.port = _free_port()
        self.address = f"{get_node_ip_address()}:{self.port}"  # Ray takes 127.0.0.1 for this address anyway
        self.folder = tempfile.mkdtemp(prefix="mpray")  # short: Ray's socket paths live under it
        self.nodes: list[subprocess.Popen] = []
        self._seen: set[int] = set()

    def _start_node(self, *arguments: str) -> subprocess.Popen:
        environment = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_AUTH_MODE=AUTH_MODE)
        process = subprocess.Popen(
            [_ray_command(), "start", "--block", f"--num-cpus={self.cpus}", "--disable-usage-stats", *arguments],
            env=environment,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        self.nodes.append(process)
        return process

    def start(self) -> "LocalRayCluster":
        """Start the head, then the worker node, and wait until the cluster has both (and their CPUs)."""
        import ray

        self._start_node("--head", f"--port={self.port}", "--include-dashboard=false", f"--temp-dir={self.folder}")
        deadline = time.monotonic() + START_SECONDS
        while True:
            try:
                ray.init(address=self.address, logging_level="ERROR", log_to_driver=False)
                break
            except (ConnectionError, RuntimeError, ValueError, ray.exceptions.RayError):
                if time.monotonic() > deadline or self.nodes[0].poll() is not None:
                    raise RuntimeError(f"the Ray head at {self.address} did not come up") from None
                time.sleep(0.5)
        try:
            self._start_node(f"--address={self.address}")
            while len([node for node in ray.nodes() if node["Alive"]]) < 2:
                if time.monotonic() > deadline or self.nodes[1].poll() is not None:
                    raise RuntimeError(f"the second Ray node did not join {self.address}")
                time.sleep(0.5)
        finally:
            ray.shutdown()
        return self

    def processes(self, node: int | None = None) -> list[int]:
        """The live processes of the cluster (of one node: 0 the head, 1 the worker node), the nodes included."""
        chosen = self.nodes if node is None else [self.nodes[node]]
        found = [pid for process in chosen for pid in [process.pid, *descendants(process.pid)] if alive(pid)]
        self._seen.update(found)
        return found

    def kill_node(self, node: int = 1) -> None:
        """SIGKILL a node and every process it started (its raylet and its Ray workers): a node lost."""
        for pid in self.processes(node):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.nodes[node].wait(STOP_SECONDS)

    def stop(self) -> list[int]:
        """Stop both nodes (SIGTERM, SIGKILL after :data:`STOP_SECONDS`); returns the processes still alive (none)."""
        self.processes()
        for process in self.nodes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + STOP_SECONDS
        while any(alive(pid) for pid in self._seen) and time.monotonic() < deadline:
            time.sleep(0.5)
        for pid in self._seen:
            if alive(pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        for process in self.nodes:
            process.wait(STOP_SECONDS)
        time.sleep(0.5)
        shutil.rmtree(self.folder, ignore_errors=True)
        return [pid for pid in self._seen if alive(pid)]
