"""One episode: the per-tick loop, the simulator reader, perturbations, the run log, metrics, video.

The tick, top to bottom (:meth:`Episode.tick`): read the simulator's state -> update the state
estimate (the robot terms, once) -> planner -> controller -> actuate -> step the simulator ->
record; hooks (:mod:`benchmarks.episode.hooks`) see every tick.
"""

from .hooks import QPConflicts, QPExporter, QPRecorder, TickHook, TickInfo
from .loop import Episode, EpisodeResult, run_episode
from .metrics import compute_metrics
from .recorder import load_log, log_frame, save_log

__all__ = ["Episode", "EpisodeResult", "QPConflicts", "QPExporter", "QPRecorder", "TickHook", "TickInfo", "compute_metrics",
           "load_log", "log_frame", "run_episode", "save_log"]
