"""Campaign executors: local processes (default) and Ray; both run :func:`execute_run` per run.

Local: one process per run, at most ``jobs`` at a time, forked from a warmed server
(:func:`worker_context`; ``spawn`` where there is no fork). The process writes its own
result file atomically, so a crash (segfault, OOM kill) or a timeout of one run is detected by the
missing file and recorded as that run's row, and the others go on. A worker ends with its parent
(Linux: the kernel's parent-death signal; elsewhere a watchdog thread), so a killed campaign leaves
no worker behind. Ray: one task per run (1 CPU, no retries), on a local Ray instance bound to the
loopback interface or an existing cluster (``address``).

Both executors set one BLAS/OpenMP thread per run (``jobs`` runs already use the cores), so the
same campaign gives the same physics columns under either.
"""

from __future__ import annotations

import os
import time
import traceback
from collections import deque
from pathlib import Path
from multiprocessing.connection import wait
from typing import Callable

from .grid import RunSpec, select_runs
from .server import THREAD_ENV, end_with_parent, send_warm_configs, start_worker_server
from .store import CampaignStore, directory_lock, failure_row, summary_row, write_json_atomic

EXECUTORS = ("local", "ray")


def peak_rss_mb() -> float:
    """This process's peak resident memory (MB; nan where the OS does not report it)."""
    try:
        import resource
    except ImportError:  # Windows
        return float("nan")
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def execute_run(spec: RunSpec) -> dict:
    """Run one campaign run in this process and return ``{"row": ..., "latency_hist": ...}``."""
    from ..config import config_from_dict
    from ..episode import QPExporter, run_episode

    try:
        cfg = config_from_dict(spec.config)
        hooks = [QPExporter(spec.export_qps, os.path.join(spec.export_dir, spec.run_id))] if spec.export_qps else []
        summary = run_episode(cfg, hooks=hooks)
        summary["peak_rss_mb"] = peak_rss_mb()
        return {"row": summary_row(spec, summary), "latency_hist": summary.get("latency_hist", {}),
                "perturbations": summary.get("perturbations", {})}
    except Exception as exc:  # a run's failure is its row, never the campaign's
        row = failure_row(spec, "error", f"{type(exc).__name__}: {exc}")
        row["peak_rss_mb"] = peak_rss_mb()
        return {"row": row, "traceback": traceback.format_exc()}


def _child(spec: RunSpec, path: str) -> None:
    end_with_parent()
    write_json_atomic(Path(path), execute_run(spec))


def worker_context(specs: list[RunSpec]):
    """Where the local executor's run processes come from: the fork server of
    :func:`.server.start_worker_server` (started now unless it was, e.g. by ``waiter campaign``
    before its imports), told to warm these runs' robots and objects (POSIX), else ``spawn``. The
    server sees this process's environment at its start; it ends with this process, as the runs
    do, also while it is still warming: a run it forks for a campaign already killed would run to
    its end and write its result."""
    ctx = start_worker_server()
    send_warm_configs([s.config for s in specs])
    return ctx


def run_local(store: CampaignStore, specs: list[RunSpec], jobs: int, on_done: Callable[[RunSpec, dict], None]) -> None:
    ctx = worker_context(specs)
    pending = deque(specs)
    running: dict = {}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                spec = pending.popleft()
                store.save_config(spec)
                proc = ctx.Process(target=_child, args=(spec, str(store.result_path(spec))), daemon=False)
                proc.start()
                running[proc.sentinel] = (proc, spec, time.monotonic())
            ready = wait(list(running), timeout=1.0)
            now = time.monotonic()
            for sentinel in list(running):
                proc, spec, t0 = running[sentinel]
                if sentinel not in ready and now - t0 > spec.timeout_s:
                    proc.kill()
                    proc.join()
                    store.record(spec, failure_row(spec, "timeout_wall", f"killed after {spec.timeout_s:.0f} s of wall time"))
                elif sentinel in ready:
                    proc.join()
                    if not store.done(spec):
                        changed = store.set_aside(spec)
                        store.record(spec, failure_row(spec, "error", changed) if changed else
                                     failure_row(spec, "crashed", f"worker process exited with code {proc.exitcode}"))
                else:
                    continue
                del running[sentinel]
                on_done(spec, store.rows([spec])[0])
    finally:
        for proc, _, _ in running.values():
            proc.kill()


def run_ray(store: CampaignStore, specs: list[RunSpec], jobs: int, on_done: Callable[[RunSpec, dict], None], address: str | None = None) -> None:
    try:
        import ray
    except ImportError:
        from robots.errors import WaiterError

        raise WaiterError("--executor ray needs Ray: pip install 'legged-waiter[ray]'") from None
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": jobs, "_node_ip_address": "127.0.0.1"}
        ray.init(**kwargs, runtime_env={"env_vars": THREAD_ENV}, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(execute_run)
    try:
        refs = {}
        queue = deque(specs)
        limit = jobs if not address else max(jobs, int(ray.cluster_resources().get("CPU", jobs)))
        while queue or refs:
            while queue and len(refs) < limit:
                spec = queue.popleft()
                store.save_config(spec)
                refs[remote.remote(spec)] = (spec, time.monotonic())
            done, _ = ray.wait(list(refs), num_returns=1, timeout=1.0)
            now = time.monotonic()
            for ref in list(refs):
                spec, t0 = refs[ref]
                if ref in done:
                    try:
                        result = ray.get(ref)
                        store.record(spec, result.pop("row"), result)
                        changed = store.set_aside(spec)
                        if changed:  # a worker's code is not this campaign's
                            store.record(spec, failure_row(spec, "error", changed))
                    except Exception as exc:  # the worker died
                        store.record(spec, failure_row(spec, "crashed", f"Ray task failed: {type(exc).__name__}: {exc}"))
                elif now - t0 > spec.timeout_s:
                    ray.cancel(ref, force=True)
                    store.record(spec, failure_row(spec, "timeout_wall", f"cancelled after {spec.timeout_s:.0f} s of wall time"))
                else:
                    continue
                del refs[ref]
                on_done(spec, store.rows([spec])[0])
    finally:
        if started:
            ray.shutdown()


def default_jobs() -> int:
    """Parallel runs when ``--jobs`` is not given: one per core."""
    return os.cpu_count() or 1


def run_campaign(
    campaign,
    out: str,
    *,
    jobs: int | None = None,
    executor: str = "local",
    address: str | None = None,
    export_qps: int = 0,
    progress: bool = True,
    reuse: tuple[str, ...] = (),
    overwrite: bool = False,
    retry_failed: bool = False,
    where: tuple[str, ...] = (),
) -> CampaignStore:
    """Run every run of ``campaign`` that ``out`` does not hold yet; rebuild ``out/runs.csv``.

    ``reuse``: other campaign directories whose finished runs with the same id (the same resolved
    config, seed included; runs are deterministic) are copied instead of run again.
    ``retry_failed``: redo the runs that did not finish (status error, crashed, timeout_wall).
    ``overwrite``: take over a directory that holds another campaign.
    ``where``: run only the runs whose swept values match (:func:`~.grid.select_runs`); the others
    stay for a later call (the table holds the runs done so far).
    """
    from robots.errors import ParameterError, UnknownNameError

    if executor not in EXECUTORS:
        raise UnknownNameError("--executor", executor, EXECUTORS)
    jobs = default_jobs() if jobs is None else jobs
    if not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("--jobs", jobs, "an integer >= 1")
    if not isinstance(export_qps, int) or export_qps < 0:
        raise ParameterError("--export-qps", export_qps, "an integer >= 0 (QPs saved per run)")
    for other in reuse:
        if not (Path(other) / "runs").is_dir():
            raise ParameterError("--reuse", other, "a campaign directory (one with a runs/ folder)")
    with directory_lock(Path(out)):
        store = CampaignStore(out, campaign, overwrite=overwrite)
        specs = campaign.runs()
        for spec in specs:
            spec.export_qps, spec.export_dir = export_qps, str(store.dir / "qps")
        for other in reuse:
            store.adopt(Path(other), specs)
        todo = [s for s in specs if not store.done(s, retry_failed=retry_failed)]
        todo = select_runs(todo, list(where))
        for spec in todo:  # a run to redo: its old result goes, so the worker's write is the one kept
            store.result_path(spec).unlink(missing_ok=True)
        store.write_table(specs)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(specs), initial=len(specs) - len(todo), desc=campaign.name, unit="run", dynamic_ncols=True)
        failed = 0

        def on_done(spec: RunSpec, row: dict) -> None:
            nonlocal failed
            failed += not row.get("success", False)
            store.write_table(specs)
            if bar is not None:
                bar.set_postfix(failed=failed, last=row.get("status", "?"))
                bar.update(1)

        try:
            if executor == "local":
                run_local(store, todo, jobs, on_done)
            else:
                run_ray(store, todo, jobs, on_done, address)
        finally:
            if bar is not None:
                bar.close()
        store.write_table(specs)
        return store
