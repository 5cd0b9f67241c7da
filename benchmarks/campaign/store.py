"""The on-disk state of a campaign: ``campaign.json``, ``configs/``, ``runs/``, ``runs.csv``.

A finished run is one JSON file ``runs/<id>.json``, written atomically by the process that ran it;
``runs.csv`` is rebuilt from those files (atomically) after every run. So a campaign killed at any
moment (even ``kill -9``) loses at most the runs in flight, and running it again does only the runs
without a file, or whose file was made by other code (the row's ``code_digest``), or whose file is
damaged (named in a warning, then redone): no duplicate, torn or lost rows. A run stored before a
config key was added (which changes every run's id) is found by its stored config, read with the
key at the value its code behaved as, and stays the campaign's row until redone. One process at a time
uses a directory (an advisory lock, ``.lock``), and a directory holds one campaign: another one
(a different base, ``--set``, axes, variants, repetitions or seeds) is refused, naming what differs. A run that raises,
crashes or times out is a row whose ``status`` says so (``error``, ``crashed``, ``timeout_wall``)
and whose ``error`` says why; ``retry_failed`` redoes those. A directory that holds another
campaign is refused unless ``overwrite`` is given.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import hashlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

from robots.errors import WaiterError

from ..atomic import atomic_open
from ..provenance import flat_environment
from .grid import Campaign, RunSpec

METRIC_COLUMNS = (
    "status", "success", "error", "slip_max_m", "object_goal_error_m", "R", "R_sim", "T", "S",
    "qp_failures", "fallback_solves", "peak_joint_speed", "base_min_height_m", "base_max_tilt_deg",
    "failure_time_s", "sim_time_s", "wall_time_s", "realtime_factor", "deadline_misses",
    "setup_s", "planning_s", "peak_rss_mb", "status_rule",
)
TIMING_COLUMNS = ("wall_time_s", "realtime_factor", "deadline_misses", "setup_s", "planning_s", "peak_rss_mb")
"""Columns that measure this machine, not the physics: they differ between executors and runs."""
PLANNER_COLUMNS = ("mpc_", "touchdown_error_", "footholds_")
"""Prefixes of the planner's summary entries that become ``planner.<key>`` columns: the MPC CoM
planner's calls, failures and solve time per call, the swing feet's landing error, the terrain
rule's moved and unsafe footholds."""
RUN_FAILURES = ("error", "crashed", "timeout_wall")
"""Statuses of runs that did not finish (as opposed to runs whose robot failed): retried on request."""
CODE_PACKAGES = ("robots", "wbc", "planners")
RUN_MODULES = ("benchmarks/config.py", "benchmarks/campaign/grid.py", "benchmarks/campaign/store.py",
               "benchmarks/campaign/executors.py", "benchmarks/episode/config.py", "benchmarks/episode/hooks.py",
               "benchmarks/episode/loop.py", "benchmarks/episode/metrics.py", "benchmarks/episode/perturb.py",
               "benchmarks/episode/reader.py", "benchmarks/episode/recorder.py", "benchmarks/episode/stop.py")


class StoreError(WaiterError):
    """A campaign directory cannot be used as asked."""


@functools.cache
def code_digest() -> str:
    """Hash of the code that makes a run's row (the robot, controller and planner packages with the
    robot models, and the run/row modules of ``benchmarks``; not analysis or plotting): a stored run
    counts as done (on resume or ``--reuse``) only when it was made by the same code."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parents[2]
    files = [p for pkg in CODE_PACKAGES for p in (root / pkg).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    for path in sorted(files + [root / m for m in RUN_MODULES]):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


@functools.cache
def _custom_digest(custom: str) -> str:
    """Hash of the source file of ``controller.custom``'s module ('' when it cannot be found)."""
    import importlib.util

    try:
        found = importlib.util.find_spec(custom.partition(":")[0])
    except (ImportError, ValueError):
        return ""
    origin = Path(found.origin) if found is not None and found.origin else None
    return hashlib.sha256(origin.read_bytes()).hexdigest()[:12] if origin is not None and origin.is_file() else ""


def run_digest(spec: RunSpec, code: str | None = None) -> str:
    """:func:`code_digest` (or ``code``, one taken earlier), extended by the source of the run's own
    controller (``controller.custom``) when it has one: a change of that module redoes the run like
    a change of this project's code."""
    code = code_digest() if code is None else code
    custom = spec.config.get("controller", {}).get("custom", "")
    if not custom:
        return code
    return hashlib.sha256(f"{code}:{custom}:{_custom_digest(custom)}".encode()).hexdigest()[:12]


def summary_row(spec: RunSpec, summary: dict) -> dict[str, Any]:
    """The flat ``runs.csv`` row of a finished run."""
    row: dict[str, Any] = {"run_index": spec.index, "run_id": spec.run_id, "variant": spec.variant, **spec.swept}
    for key in METRIC_COLUMNS:
        row[key] = summary.get(key, "")
    for group in ("tick_us", "solve_us"):
        for stat, v in summary.get(group, {}).items():
            row[f"{group}.{stat}"] = v
    for stage, stats in summary.get("stage_us", {}).items():
        for stat, v in stats.items():
            row[f"stage_us.{stage}.{stat}"] = v
    for key, v in summary.get("planner", {}).items():
        if key.startswith(PLANNER_COLUMNS):
            row[f"planner.{key}"] = v
    row["config_hash"] = spec.run_id
    row["code_digest"] = run_digest(spec)
    row.update(flat_environment())
    return row


def failure_row(spec: RunSpec, status: str, error: str) -> dict[str, Any]:
    row = summary_row(spec, {})
    row.update(status=status, success=False, error=error)
    return row


def is_timing_column(name: str) -> bool:
    return name in TIMING_COLUMNS or name.startswith(("tick_us.", "solve_us.", "stage_us.", "planner.mpc_solve_", "version.", "env."))


def write_json_atomic(path: Path, obj: Any) -> None:
    with atomic_open(path) as fh:
        json.dump(obj, fh, indent=1, default=_json_default)


def _json_default(x):
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _csv_value(v: Any) -> Any:
    if isinstance(v, float) and math.isnan(v):
        return ""
    return v


def read_result(path: Path) -> dict | None:
    """A run's stored result, or None when the file is missing; a damaged file (torn, empty, no row)
    is reported on stderr and treated as missing, so its run is redone."""
    if not path.is_file():
        return None
    try:
        with open(path) as fh:
            result = json.load(fh)
        if not isinstance(result, dict) or not isinstance(result.get("row"), dict):
            raise ValueError("no 'row' object")
        return result
    except (OSError, ValueError) as exc:
        print(f"waiter: warning: {path} is damaged ({exc}); its run will be redone", file=sys.stderr)
        return None


class CampaignStore:
    """The directory of one campaign. ``overwrite`` lets a different campaign take over a directory
    that holds another one (its ``runs.csv`` and ``campaign.json`` are replaced)."""

    def __init__(self, out: str | Path, campaign: Campaign, *, overwrite: bool = False) -> None:
        self.dir = Path(out)
        if self.dir.exists() and not self.dir.is_dir():
            raise StoreError(f"--out {str(self.dir)!r} is a file; expected a campaign directory")
        self.campaign = campaign
        meta = self.dir / "campaign.json"
        if meta.is_file() and not overwrite:
            other = _read_meta(meta)
            differ = [] if other is None else _identity_differences(other, campaign.to_dict())
            if differ:
                raise StoreError(f"{self.dir} holds campaign {other.get('name')!r} with a different {', '.join(differ)} than this one "
                                 f"({campaign.name!r}): choose another --out, or pass --overwrite to replace its table")
        self.code = code_digest()
        """The code this campaign runs, taken when the store opens: every check compares a run with it,
        so that an edit of the code while the campaign runs is found, not taken as this code's."""
        self.runs_dir = self.dir / "runs"
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "configs").mkdir(exist_ok=True)
        write_json_atomic(meta, campaign.to_dict())

    def result_path(self, spec: RunSpec) -> Path:
        return self.runs_dir / f"{spec.run_id}.json"

    def result(self, spec: RunSpec) -> dict | None:
        """The run's stored result: under its id, else under the id an earlier version gave the same
        config (:meth:`earlier_ids`)."""
        result = read_result(self.result_path(spec))
        if result is None and spec.run_id in self.earlier_ids:
            result = read_result(self.runs_dir / f"{self.earlier_ids[spec.run_id]}.json")
        return result

    @functools.cached_property
    def earlier_ids(self) -> dict[str, str]:
        """Today's run id -> the id of a stored run of the same config made before a key was added
        to the config (a run's id hashes every key its version had, so a new key gives every run a
        new id): its stored config (``configs/<id>.json``) read as ``waiter run`` reads it, with the
        keys added since at the values its code behaved as, is today's config of that id. Such a run
        is this campaign's row until it is redone (its result made by older code); its files stay."""
        from ..config import ConfigError, config_from_dict, read_config_file

        if self.campaign is None:
            return {}
        today = {spec.run_id for spec in self.campaign.runs()}
        out: dict[str, str] = {}
        for path in sorted(self.runs_dir.glob("*.json")):
            config = self.dir / "configs" / path.name
            if path.stem in today or not config.is_file():
                continue
            try:
                run_id = config_from_dict(read_config_file(config)).digest()
            except (ConfigError, OSError, ValueError, TypeError):
                continue  # not a run of this campaign's configs (edited, damaged, or of keys no longer known)
            if run_id in today:
                out.setdefault(run_id, path.stem)
        return out

    def done(self, spec: RunSpec, retry_failed: bool = False) -> bool:
        """A result of this run made by the current code exists (older code's results are redone, and
        with ``retry_failed`` so are runs that did not finish)."""
        result = self.result(spec)
        if result is None or result["row"].get("code_digest") != run_digest(spec, self.code):
            return False
        return not (retry_failed and result["row"].get("status") in RUN_FAILURES)

    def set_aside(self, spec: RunSpec) -> str:
        """A run that ended without a result of this campaign's code: if its process stored one made by
        other code (the code was edited while it ran), move it out of the runs to
        ``set_aside/<id>.<its digest>.json`` (nothing is lost) and say so; else ''."""
        found = read_result(self.result_path(spec))
        theirs = found["row"].get("code_digest") if found is not None else None
        if found is None or theirs == run_digest(spec, self.code):
            return ""
        kept = self.dir / "set_aside" / f"{spec.run_id}.{theirs}.json"
        kept.parent.mkdir(exist_ok=True)
        os.replace(self.result_path(spec), kept)
        return (f"the project's code changed while the run ran (its code digest {theirs}, this campaign's {self.code}): "
                f"its result is kept as {kept.relative_to(self.dir)}; `--retry-failed` redoes the run (edit a copy of the code, "
                "not the tree a campaign runs from)")

    def save_config(self, spec: RunSpec) -> None:
        """Store the run's config as ``configs/<id>.json`` (lazily, when the run starts); a stored one
        whose content is not its id (edited, damaged) is named and written again."""
        from ..config import config_digest, stored_config_today

        p = self.dir / "configs" / f"{spec.run_id}.json"
        if p.exists():
            try:
                stored = json.loads(p.read_text())
                if config_digest(stored) == spec.run_id:
                    return
                if config_digest(stored_config_today(stored, spec.run_id)) == spec.run_id:  # written before 0.4: today's values
                    write_json_atomic(p, spec.config)
                    return
            except (OSError, ValueError, TypeError, AttributeError):
                pass
            print(f"waiter: warning: {p} does not hold the config of run {spec.run_id} (edited or damaged); it is written again",
                  file=sys.stderr)
        write_json_atomic(p, spec.config)

    def record(self, spec: RunSpec, row: dict, extra: dict | None = None) -> None:
        """Store a run's row unless its process already did (first write wins)."""
        mine = read_result(self.result_path(spec))
        if mine is None or mine["row"].get("code_digest") != run_digest(spec, self.code):
            write_json_atomic(self.result_path(spec), {"row": row, **(extra or {})})

    def adopt(self, other: Path, specs: list[RunSpec]) -> int:
        """Copy the finished runs of campaign directory ``other`` that have the ids of ``specs``
        (their row's index and swept values are rewritten for this campaign); return the count."""
        if not (other / "runs").is_dir():
            raise StoreError(f"--reuse {str(other)!r} is not a campaign directory (no runs/ in it)")
        n = 0
        for spec in specs:
            src = read_result(other / "runs" / f"{spec.run_id}.json")
            if self.done(spec) or src is None or src["row"].get("code_digest") != run_digest(spec, self.code):
                continue
            src_row = src.pop("row")
            row = summary_row(spec, {})  # this campaign's index, variant and swept columns, in order
            row.update({k: v for k, v in src_row.items() if k not in ("run_index", "variant", *spec.swept)})
            write_json_atomic(self.result_path(spec), {"row": row, **src, "reused_from": str(other)})
            self.save_config(spec)
            n += 1
        return n

    def rows(self, specs: list[RunSpec]) -> list[dict]:
        out = []
        for spec in specs:
            result = self.result(spec)
            if result is not None:
                out.append(result["row"])
        return out

    def write_table(self, specs: list[RunSpec]) -> Path:
        """Rebuild ``runs.csv`` from the stored runs, in run order (atomic replace)."""
        return self.write_rows(self.rows(specs))

    def write_rows(self, rows: list[dict]) -> Path:
        """``runs.csv`` of these rows, the columns in their first appearance's order (atomic replace)."""
        columns: list[str] = []
        for r in rows:
            columns.extend(k for k in r if k not in columns)
        path = self.dir / "runs.csv"
        with atomic_open(path, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: _csv_value(r.get(k, "")) for k in columns})
        return path


IDENTITY = ("name", "base", "overrides", "axes", "variants", "repetitions", "seed0")
"""What decides a campaign's rows (with the code, which each row's ``code_digest`` records): another
campaign into a directory differs in one of these."""
LOCK_FILE = ".lock"


def _identity_differences(stored: dict, current: dict) -> list[str]:
    """The identity fields in which a stored ``campaign.json`` differs from ``current`` (compared as
    JSON; the base as today reads it: a config key added since the file was written takes the value
    its code behaved as, :func:`benchmarks.config.with_keys_added_since`)."""
    now = json.loads(json.dumps(current, default=_json_default))
    if isinstance(stored.get("base"), dict):
        stored = {**stored, "base": _base_today(stored["base"])}
    return [k for k in IDENTITY if k in stored and stored[k] != now.get(k)]  # a key older files lack is not compared


def _base_today(base: dict) -> dict:
    """A stored campaign's base (a whole config of its version) with today's keys; as it is when it
    is no valid config today (it then differs from any current base)."""
    from ..config import ConfigError, config_from_dict, with_keys_added_since

    try:
        return json.loads(json.dumps(config_from_dict(with_keys_added_since(base)).to_dict(), default=_json_default))
    except (ConfigError, ValueError, TypeError):
        return base


@contextlib.contextmanager
def directory_lock(directory: Path):
    """An advisory lock on ``directory/.lock``, held while this process runs a campaign there (the
    system releases it when the process ends, however it ends): a second campaign process into the
    same directory is refused, naming the process that holds it."""
    import fcntl
    import os
    import socket
    import time

    directory.mkdir(parents=True, exist_ok=True)
    with open(directory / LOCK_FILE, "a+") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise StoreError(f"{directory} is in use by {holder}: one campaign process per directory; wait for it to "
                             "end, or choose another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        fh.flush()
        yield


def _read_meta(path: Path) -> dict | None:
    try:
        meta = json.loads(path.read_text())
        return meta if isinstance(meta, dict) else None
    except (OSError, ValueError):
        print(f"waiter: warning: {path} is damaged; it is rewritten", file=sys.stderr)
        return None
