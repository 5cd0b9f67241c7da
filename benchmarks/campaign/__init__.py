"""Campaigns: the grid of runs (:mod:`.grid`), their on-disk store (:mod:`.store`), the executors
that run them (:mod:`.executors`), statistics (:mod:`.analysis`) and figures (:mod:`.plots`)."""

from .executors import EXECUTORS, execute_run, run_campaign
from .grid import Campaign, RunSpec, load_campaign
from .store import CampaignStore, code_digest

__all__ = ["EXECUTORS", "Campaign", "CampaignStore", "RunSpec", "code_digest", "execute_run", "load_campaign", "run_campaign"]
