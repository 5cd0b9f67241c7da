"""``waiter relabel DIR``: bring a stored campaign table to the current status rule.

A row made under the earlier rule (``first_event``: a failed QP tick was the status ``qp_failure``
when it came first) means the same under the current one (:data:`~benchmarks.episode.stop.STATUS_RULE`,
the physical outcome) unless its status is ``qp_failure``: its first event was a physical one, or
there was none. Those rows get the rule written in. A ``qp_failure`` row does not say what
happened to the object, so its run is made again from its stored config (``configs/<id>.json``,
as ``waiter run`` reads it: a key added since takes the value the older code behaved as,
``benchmarks.config.ADDED_SINCE``; by the current code; the row keeps its index, id and swept
values). Nothing else runs. The
directory does not need its campaign file: stored tables whose campaign file has changed since
are relabelled as they are.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..config import read_config_file
from ..episode.stop import STATUS_RULE
from .executors import default_jobs, run_local
from .grid import RunSpec
from .store import CampaignStore, directory_lock, read_result, write_json_atomic


class StoredDirectory(CampaignStore):
    """A campaign directory as it is on disk (its results and configs), without its campaign file."""

    def __init__(self, directory: str | Path) -> None:  # noqa: D107 - no campaign to check against
        self.dir = Path(directory)
        self.runs_dir = self.dir / "runs"
        self.campaign = None

    def done(self, spec: RunSpec, retry_failed: bool = False) -> bool:
        result = self.result(spec)
        return result is not None and result["row"].get("status_rule") == STATUS_RULE

    def save_config(self, spec: RunSpec) -> None:
        """The stored config is the run's own: nothing to write."""

    def all_rows(self) -> list[dict]:
        rows = [r["row"] for p in self.runs_dir.glob("*.json") if (r := read_result(p)) is not None]
        return sorted(rows, key=lambda r: int(r.get("run_index", 0)))


def _spec(row: dict, config: dict, timeout_s: float) -> RunSpec:
    keys = list(row)
    swept = {k: row[k] for k in keys[keys.index("variant") + 1: keys.index("status")]} if "variant" in keys and "status" in keys else {}
    from ..config import config_from_dict

    return RunSpec(int(row["run_index"]), str(row["run_id"]), swept, str(row.get("variant", "")),
                   config_from_dict(config).to_dict(), timeout_s=timeout_s)


def relabel(directory: str | Path, jobs: int | None = None) -> tuple[int, list[str]]:
    """Mark the rows whose meaning cannot change, re-run the ``qp_failure`` ones; rebuild ``runs.csv``.
    Returns (rows marked, ids of the runs made again)."""
    from robots.errors import WaiterError

    store = StoredDirectory(directory)
    if not store.runs_dir.is_dir():
        raise WaiterError(f"{directory}: not a campaign directory (no runs/ in it)")
    meta = store.dir / "campaign.json"
    timeout_s = float(json.loads(meta.read_text()).get("timeout_s", 1800.0)) if meta.is_file() else 1800.0
    with directory_lock(store.dir):
        marked, rerun = 0, []
        for p in sorted(store.runs_dir.glob("*.json")):
            result = read_result(p)
            if result is None or result["row"].get("status_rule") == STATUS_RULE:
                continue
            row = result["row"]
            if row.get("status") != "qp_failure":
                row["status_rule"] = STATUS_RULE
                write_json_atomic(p, result)
                marked += 1
                continue
            config = store.dir / "configs" / f"{p.stem}.json"
            if not config.is_file():
                raise WaiterError(f"{p}: a qp_failure row whose config {config} is missing: it cannot be run again")
            rerun.append(_spec(row, read_config_file(config), timeout_s))  # as `waiter run` reads it (keys added since)
        if rerun:
            run_local(store, rerun, jobs or default_jobs(), lambda spec, row: None)
        store.write_rows(store.all_rows())
    return marked, [s.run_id for s in rerun]
