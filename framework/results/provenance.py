"""Where numbers came from: the config (its digest), the versions of the packages that made them, the git commit of
the code and the machine."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Mapping

#: Config keys that do not change a run's files (left out of the digest).
NOT_IN_DIGEST = ("resume", "score")


def config_digest(config: Mapping[str, Any]) -> str:
    """SHA-256 of the config (less :data:`NOT_IN_DIGEST`) as canonical JSON."""
    kept = {key: value for key, value in config.items() if key not in NOT_IN_DIGEST}
    text = json.dumps(kept, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


#: The distributions whose versions a sweep records, when installed.
PACKAGES: tuple[str, ...] = (
    "motionpred",
    "numpy",
    "scipy",
    "nlopt",
    "numba",
    "cyipopt-wheels",
    "cyipopt",
    "torch",
    "pytorch-kinematics",
    "pandas",
    "matplotlib",
    "hydra-core",
    "omegaconf",
    "hydra-joblib-launcher",
    "hydra-submitit-launcher",
    "submitit",
    "hydra-optuna-sweeper",
    "optuna",
    "hydra-ray-launcher",
    "ray",
)
#: The repository the framework is imported from.
REPO_DIR = Path(__file__).resolve().parents[2]


def package_versions() -> dict[str, str]:
    """``{"python": "3.11.x", distribution: version}`` for Python and each installed one of :data:`PACKAGES`."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            continue
    return versions


def versions_text(versions: dict[str, str]) -> str:
    """The versions as one line, ``python=3.11.9 numpy=2.4.6 ...`` (one cell of summary.csv)."""
    return " ".join(f"{name}={number}" for name, number in versions.items())


def git_commit(directory: Path = REPO_DIR) -> str:
    """The commit checked out in ``directory``, with ``+dirty`` when tracked files differ from it.

    Returns ``""`` where git or a repository is not there (an installed wheel, a cluster node without git).
    """
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=directory, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return ""
        changed = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=directory,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return head.stdout.strip() + ("+dirty" if changed.stdout.strip() else "")


def machine() -> dict[str, object]:
    """The machine and its load now: CPU model, CPU count, operating system and 1-minute load average.

    Returns
    -------
    dict
        ``cpu`` (str, the model name where the system says it), ``cpus`` (int, the CPUs this process
        may use), ``system`` (str) and ``load_1min`` (float, runnable processes averaged over a minute;
        None where the system has no load average).
    """
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cpus = os.cpu_count() or 1
    try:
        load: float | None = round(os.getloadavg()[0], 2)
    except (AttributeError, OSError):  # pragma: no cover - Windows
        load = None
    return {"cpu": _cpu_name(), "cpus": cpus, "system": f"{platform.system()} {platform.release()}", "load_1min": load}


def machine_text(info: dict[str, object]) -> str:
    """A :func:`machine` record as one line: ``Intel Xeon ..., 2 CPUs, Linux 6.1; load 1.2``."""
    text = f"{info.get('cpu') or '?'}, {info.get('cpus', '?')} CPUs, {info.get('system') or '?'}"
    load = info.get("load_1min")
    return text + (f"; load average {load:g} (1 min)" if isinstance(load, (int, float)) else "")


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return " ".join(line.split(":", 1)[1].split())
    except OSError:
        pass
    return platform.processor() or platform.machine()
