"""Campaigns: the grid of runs (:mod:`.grid`), their on-disk store (:mod:`.store`), the executors
that run them (:mod:`.executors`; their worker server :mod:`.server`), statistics (:mod:`.analysis`)
and figures (:mod:`.plots`).

The names below are imported on first use, so that :mod:`.server` (standard library only) can
start the worker server before the grid's imports (the config layer, the planners) are paid.
"""

from __future__ import annotations

import importlib

_HOMES = {"EXECUTORS": "executors", "execute_run": "executors", "run_campaign": "executors",
          "Campaign": "grid", "RunSpec": "grid", "load_campaign": "grid",
          "CampaignStore": "store", "code_digest": "store"}
__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
    globals()[name] = value
    return value
