"""The local executor's worker server: started first, told what to warm once the runs are known.

A campaign's runs are processes forked from one server (:mod:`.warm`) that has imported the heavy
packages and set up an episode of each distinct robot and object once. Its imports take about as
long as the campaign's own (loading and expanding the grid, which imports the config layer), so
:func:`start_worker_server` is called before those (``waiter campaign`` does it first thing): the
two import at once on two cores, and the server then waits for the list of configs to warm, which
:func:`send_warm_configs` hands it when the runs to do are known. This module imports only the
standard library, so that starting the server costs the campaign nothing.
"""

from __future__ import annotations

import atexit
import json
import multiprocessing as mp
import os
import shutil
import tempfile
import time
from pathlib import Path

THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""One BLAS/OpenMP thread per run: ``jobs`` runs already use the cores."""
CAMPAIGN_PID_ENV = "LEGGED_WAITER_CAMPAIGN_PID"
"""The campaign's process id, for its worker server (:mod:`.warm`) to end with it."""
WARM_ENV = "LEGGED_WAITER_WARM"
"""The file the server reads the configs to warm from (JSON; it waits until the file is there)."""

_server: dict = {}


def end_with_parent(parent: int | None = None) -> None:
    """Make this process end when its parent does. ``parent``: the process id its parent must have
    (default: the one it has now); a process whose parent is already gone ends at once."""
    import signal

    parent = os.getppid() if parent is None else parent
    if os.getppid() != parent:
        os._exit(1)
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
            if os.getppid() != parent:  # it ended before the signal was armed
                os._exit(1)
            return
    except (OSError, AttributeError):
        pass
    import threading

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def start_worker_server():
    """The multiprocessing context the local executor's runs start from: a fork server, started now
    (once per process) with this process's environment and one BLAS thread per run (POSIX); else
    ``spawn``. The server imports :mod:`.warm` and waits for :func:`send_warm_configs`; it ends with
    this process, also while it is still importing or warming."""
    os.environ.update({k: os.environ.get(k, v) for k, v in THREAD_ENV.items()})
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context("spawn")
    if not _server:
        folder = tempfile.mkdtemp(prefix="legged-waiter-warm-")
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        os.environ[WARM_ENV] = os.path.join(folder, "configs.json")
        os.environ[CAMPAIGN_PID_ENV] = str(os.getpid())
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload([f"{__package__}.warm"])
        from multiprocessing import forkserver

        forkserver.ensure_running()
        _server.update(context=ctx, configs=Path(os.environ[WARM_ENV]))
    return _server["context"]


def send_warm_configs(configs: list[dict]) -> None:
    """Hand the started server (:func:`start_worker_server`) the run configs to warm, as
    :func:`warm_configs` reduces them; only the first call of a process counts (the server warms
    once)."""
    path = _server.get("configs")
    if path is None or path.exists():
        return
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(warm_configs(configs)))
    os.replace(tmp, path)


def warm_configs(configs: list[dict]) -> list[dict]:
    """One run config per distinct (robot, object side, scenario but its seed, planner, terms
    backend): what the robot terms and the planned object path depend on (a seed's perturbed start
    moves the path, so seeds are not warmed one by one)."""
    seen, out = set(), []
    for values in configs:
        scenario = {k: v for k, v in values.get("scenario", {}).items() if k != "seed"}
        key = json.dumps([values.get("robot"), values.get("object", {}).get("side"), scenario,
                          values.get("planner"), {k: values.get("controller", {}).get(k) for k in ("terms", "codegen")}],
                         sort_keys=True, default=str)
        if key not in seen:
            seen.add(key)
            out.append(values)
    return out


def wait_for_warm_configs() -> list[dict]:
    """In the server: the configs :func:`send_warm_configs` wrote (none when the file is not named)."""
    name = os.environ.get(WARM_ENV)
    if not name:
        return []
    path = Path(name)
    while not path.exists():
        time.sleep(0.01)
    return json.loads(path.read_text())
