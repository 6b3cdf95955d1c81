"""Where numbers came from: the versions of the packages that made them and the git commit of the code."""

from __future__ import annotations

import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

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
