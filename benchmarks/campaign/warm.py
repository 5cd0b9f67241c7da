"""What a campaign's worker server loads once, before it forks a process per run.

The local executor starts its runs from a fork server (POSIX) that imports this module: the heavy
packages (MuJoCo, Pinocchio, CasADi, SciPy) and the project's modules are imported once, and an
episode of every distinct robot, object size and planner of the campaign (the configs the campaign
hands it once its runs are known: :func:`.server.send_warm_configs`) is set up once, which caches
its robot terms and its object path. Every run is still a process of its own, forked from this warmed state: a
crash or hang of one run costs only that run. A forked run computes what a freshly started process
computes (the caches hold immutable CasADi functions and arrays, keyed by what they depend on).
"""

from __future__ import annotations

import os

from .server import CAMPAIGN_PID_ENV, end_with_parent, wait_for_warm_configs

if CAMPAIGN_PID_ENV in os.environ:  # the server ends with the campaign, before its warm-up too
    end_with_parent(int(os.environ[CAMPAIGN_PID_ENV]))

from ..config import config_from_dict  # noqa: E402
from ..episode import QPExporter, run_episode  # noqa: E402,F401  (imported here, once, for every run)


def warm(configs: list[dict]) -> None:
    """Set up an episode of each config (its robot terms and object path are then cached); errors
    are left for the run itself to report."""
    from ..episode import Episode

    for values in configs:
        try:
            Episode(config_from_dict(values))
        except Exception:  # noqa: BLE001 - a config that cannot be built fails in its run, with its message
            continue


warm(wait_for_warm_configs())
