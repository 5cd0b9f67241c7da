"""What ran a result: package versions (solvers included), Python, the machine and the git commit."""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGES = ("legged-waiter", "numpy", "scipy", "casadi", "pin", "mujoco", "adam-robotics", "qpsolvers", "daqp", "clarabel",
            "piqp", "proxsuite", "osqp", "quadprog", "highspy", "pandas", "statsmodels")
ROOT = Path(__file__).resolve().parent.parent


def package_versions() -> dict[str, str]:
    """Installed version of each package of :data:`PACKAGES` ("" when it is not installed)."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = ""
    return out


def cpu_model() -> str:
    """The processor's model name (Linux: /proc/cpuinfo), else the platform's processor string."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def git_commit() -> str:
    """The commit of the checkout the code runs from, with ``+dirty`` when it has local changes; "" outside git."""
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        if head.returncode != 0:
            return ""
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return ""


@functools.cache
def environment() -> dict:
    """Versions, Python, platform, CPU and commit, as one record (the same for every run of a process)."""
    import os

    return {"versions": package_versions(), "python": platform.python_version(), "platform": platform.platform(),
            "cpu": cpu_model(), "cores": os.cpu_count() or 0, "commit": git_commit()}


def flat_environment() -> dict[str, str]:
    """:func:`environment` as flat ``version.<package>`` / ``env.<key>`` columns (campaign rows)."""
    env = environment()
    out = {f"version.{k}": v for k, v in env["versions"].items()}
    out.update({f"env.{k}": v for k, v in env.items() if k != "versions"})
    return out
