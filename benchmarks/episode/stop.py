"""The one definition of how an episode fails: thresholds, the events, and the loop's stop rule.

:func:`failure_events` is what both the status of a run (:func:`benchmarks.episode.metrics.compute_metrics`)
and the episode loop's early stop (:class:`StopRule`) evaluate, on the same arrays. A run's status
is its physical outcome (:data:`STATUS_RULE`): the first of these events, else ``success``:

- ``slip``: the object's CoM moved more than ``SLIP_LIMIT_M`` in the tray plane since t = 0;
- ``drop``: the object's CoM left the tray: outside its square in x or y, below its top, or more
  than a side above it (detached);
- ``fall``: the base below ``FALL_HEIGHT_M`` or tilted more than ``FALL_TILT_DEG`` (standing:
  ``STAND_MIN_HEIGHT_M``, ``STAND_MAX_TILT_DEG``);
- ``wall_contact``: anything of the robot or the object touches the wall;
- ``controller_stopped`` (at the last tick): the stop rule ended a controller that kept failing;
- ``timeout`` (at the last tick): the object ends farther than ``GOAL_TOLERANCE_M`` from its goal.

A tick whose QP was not solved (``qp_failed``) is not an outcome: the run's ``qp_failures`` and
``fallback_solves`` count them in every row, and a run that carries the object to its goal with a
failed tick on the way is a ``success``.

The loop stops on a drop, a fall or a wall contact (a slip is recorded and the run goes on, so its
size is measured), and on a controller that keeps failing: ``FAILING_TICKS_STOP`` failed ticks in a
row, or failed ticks in a row for ``FAILING_WALL_S`` of wall time.
"""

from __future__ import annotations

import numpy as np

from robots.object import TRAY_HALF_SIDE

SLIP_LIMIT_M = 0.005
GOAL_TOLERANCE_M = 0.05
FALL_HEIGHT_M = 0.25
FALL_TILT_DEG = 25.0
STAND_MIN_HEIGHT_M = 0.30
STAND_MAX_TILT_DEG = 10.0
FAILING_TICKS_STOP = 100
"""Consecutive failed QPs that end an episode (0.1 s at 1 kHz): the run has failed, and an
infeasible QP every tick only burns the fallbacks' time."""
FAILING_WALL_S = 5.0
"""Wall time (s) of consecutive failed QPs that ends an episode (a slow solver that keeps failing)."""
FAILURES = ("slip", "drop", "fall", "wall_contact", "controller_stopped", "timeout")
"""Failure statuses in the order that breaks ties at the same tick."""
STATUS_RULE = "outcome"
"""What a row's ``status`` means, recorded in every row (``status_rule``): ``outcome``, the physical
outcome above. Rows without it were made under ``first_event``, where a failed QP tick was itself a
status (``qp_failure``) when it came first; ``waiter relabel DIR`` brings such a table
to this rule, and the analysis does not mix the two."""
CONTROLLER_STOPPED = "controller_stopped"
STOP_EVENTS = ("drop", "fall", "wall_contact")


def tilt_angle(quat_wxyz: np.ndarray) -> np.ndarray:
    """Angle (rad) between the body z axis and the world z axis, per row."""
    x, y = quat_wxyz[..., 1], quat_wxyz[..., 2]
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))


def failure_events(rel: np.ndarray, base_z: np.ndarray, base_tilt: np.ndarray, wall: np.ndarray,
                   side: float, scenario: str) -> dict[str, np.ndarray]:
    """Per tick, which physical failure events hold. ``rel`` (T x 3): the object's CoM in the tray
    contact frame; ``base_z``, ``base_tilt`` (rad); ``wall`` (booleans)."""
    rel = np.asarray(rel)
    slip = np.linalg.norm(rel[:, :2] - rel[0, :2], axis=1) > SLIP_LIMIT_M if rel.shape[0] else np.zeros(0, bool)
    return {"slip": slip, **stop_events(rel, base_z, base_tilt, wall, side, scenario)}


def stop_events(rel: np.ndarray, base_z: np.ndarray, base_tilt: np.ndarray, wall: np.ndarray,
                side: float, scenario: str) -> dict[str, np.ndarray]:
    """The events of :data:`STOP_EVENTS` (those of :func:`failure_events` but the slip), per tick."""
    dropped = (np.abs(rel[:, 0]) > TRAY_HALF_SIDE) | (np.abs(rel[:, 1]) > TRAY_HALF_SIDE) | (rel[:, 2] < 0.0) | (rel[:, 2] > side)
    min_height, max_tilt = fall_limits(scenario)
    fallen = (base_z < min_height) | (base_tilt > max_tilt)
    return {"drop": dropped, "fall": fallen, "wall_contact": np.asarray(wall, bool)}


def fall_limits(scenario: str) -> tuple[float, float]:
    """(the lowest base height (m), the largest tilt (rad)) before ``scenario``'s robot has fallen."""
    if scenario == "stand":
        return STAND_MIN_HEIGHT_M, float(np.deg2rad(STAND_MAX_TILT_DEG))
    return FALL_HEIGHT_M, float(np.deg2rad(FALL_TILT_DEG))


def stop_bits(events: dict[str, np.ndarray]) -> np.ndarray:
    """:func:`stop_events` packed one byte a tick: bit k set when ``STOP_EVENTS[k]`` holds (1 drop,
    2 fall, 4 wall contact), as the episode's compiled step writes them (sim_io.c, ``stop_bits``)."""
    bits = np.zeros(len(events[STOP_EVENTS[0]]), np.uint8)
    for k, name in enumerate(STOP_EVENTS):
        bits |= events[name].astype(np.uint8) << k
    return bits


class StopRule:
    """The loop's early stop, on the same events as the status (checked on the rows since the last check)."""

    def __init__(self, side: float, scenario: str) -> None:
        self.side, self.scenario = side, scenario
        self.failing = 0
        self.failing_since: float | None = None
        self.reason = ""

    def failed_tick(self, failed: bool, wall_time: float) -> str:
        """Count a tick's QP result; the stop reason once the controller has failed for too long."""
        if not failed:
            self.failing, self.failing_since = 0, None
            return ""
        self.failing += 1
        if self.failing_since is None:
            self.failing_since = wall_time
        if self.failing >= FAILING_TICKS_STOP:
            self.reason = f"{CONTROLLER_STOPPED}: {self.failing} failed QP ticks in a row"
        elif wall_time - self.failing_since >= FAILING_WALL_S:
            self.reason = f"{CONTROLLER_STOPPED}: failed QP ticks in a row for {wall_time - self.failing_since:.1f} s of wall time"
        return self.reason

    def limits(self) -> tuple[float, float, float, float]:
        """The thresholds of :func:`stop_events` for this episode: the tray's half side, the object's
        side (a drop), the lowest base height and the largest tilt (rad; a fall)."""
        return (TRAY_HALF_SIDE, self.side, *fall_limits(self.scenario))

    def terminal(self, bits: np.ndarray) -> str:
        """The first stop event among the given ticks' :func:`stop_bits` (in :data:`STOP_EVENTS`'
        order), or ""."""
        if not bits.any():
            return ""
        for k, name in enumerate(STOP_EVENTS):
            if (bits & (1 << k)).any():
                self.reason = name
                return name
        return ""
