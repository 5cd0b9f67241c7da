"""Foot scheduler: a trot with four-leg stance phases (paper IV-B, V-A).

A cycle is: four-leg stance (``stance_s``, 0.15 s), swing of the diagonal pair (fl, br) for
``swing_s`` (0.115 s), four-leg stance, swing of (fr, bl); 0.53 s a cycle. Each swinging foot goes
back to stance as soon as it touches down after at least ``min_swing_fraction`` of the swing (early
touchdown, e.g. on a block the controller does not know); a late one keeps descending for at most
``max_extension_s``; the next stance phase starts when both feet of the pair are down. The minimum normal force
of a stance foot ramps from 0 to ``f_min`` over ``ramp_s`` after touchdown and back to 0 over the
last ``ramp_s`` before lift-off. The maximum normal force ramps (linearly) from ``f_peak`` down to
``f_min`` over the last ``unload_s`` before lift-off and back up over ``unload_s`` after touchdown,
so the load moves to the other pair without a jump in the torques.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PAIRS = ((0, 3), (1, 2))  # (fl, br), (fr, bl) in the order fl, fr, bl, br


@dataclass
class GaitPhase:
    """The scheduler's answer at one instant."""

    stance: np.ndarray  # (4,) bool
    min_normal_force: np.ndarray  # (4,)
    max_normal_force: np.ndarray  # (4,)
    swing_pair: tuple[int, int] | None
    swing_start: float
    swing_phase: float  # 0..1 of the nominal swing (may exceed 1 during an extension)
    step_index: int


class TrotScheduler:
    def __init__(self, stance_s: float = 0.15, swing_s: float = 0.115, f_min: float = 2.0, ramp_s: float = 0.02,
                 min_swing_fraction: float = 0.6, max_extension_s: float = 0.06, start_s: float = 0.3,
                 stop_s: float = float("inf"), unload_s: float = 0.04, f_peak: float = 250.0) -> None:
        self.stance_s, self.swing_s = stance_s, swing_s
        self.f_min, self.ramp_s = f_min, ramp_s
        self.min_swing_fraction, self.max_extension_s = min_swing_fraction, max_extension_s
        self.start_s, self.stop_s = start_s, stop_s
        self.unload_s, self.f_peak = unload_s, f_peak
        self._phase_start = start_s  # start of the current stance phase
        self._swinging: tuple[int, int] | None = None
        self._swing_start = 0.0
        self._touchdown = np.full(4, -np.inf)
        self._step = 0
        self.early_touchdowns = 0
        self.late_touchdowns = 0

    @property
    def cycle_s(self) -> float:
        return 2.0 * (self.stance_s + self.swing_s)

    def next_swing(self) -> tuple[tuple[int, int], float]:
        """The pair that swings next and its nominal start time."""
        return PAIRS[self._step % 2], max(self._phase_start, self.start_s) + self.stance_s

    def update(self, t: float, contact: np.ndarray) -> GaitPhase:
        """Advance the schedule to time t given the simulator's foot contacts."""
        if self._swinging is not None:
            elapsed = t - self._swing_start
            if elapsed >= self.min_swing_fraction * self.swing_s:
                for i in self._swinging:
                    if self._touchdown[i] < self._swing_start and (contact[i] or elapsed >= self.swing_s + self.max_extension_s):
                        self._touchdown[i] = t
                        if elapsed < self.swing_s - 1e-9:
                            self.early_touchdowns += 1
                        elif elapsed > self.swing_s + 1e-9:
                            self.late_touchdowns += 1
            if all(self._touchdown[i] >= self._swing_start for i in self._swinging):
                self._swinging = None
                self._phase_start = t
                self._step += 1
        elif t >= self.start_s and t < self.stop_s and t - self._phase_start >= self.stance_s:
            self._swinging = PAIRS[self._step % 2]
            self._swing_start = t
        stance = np.ones(4, dtype=bool)
        fmin = np.full(4, self.f_min)
        fmin *= np.clip((t - self._touchdown) / self.ramp_s, 0.0, 1.0)
        fmax = np.full(4, np.inf)
        loading = np.clip((t - self._touchdown) / self.unload_s, 0.0, 1.0)
        ramping = loading < 1.0
        fmax[ramping] = self.f_min + (self.f_peak - self.f_min) * loading[ramping]
        if self._swinging is not None:
            up = [i for i in self._swinging if self._touchdown[i] < self._swing_start]
            stance[up] = False
            fmin[up] = 0.0
        elif t >= self.start_s and t < self.stop_s:
            to_lift = self._phase_start + self.stance_s - t
            nxt = list(PAIRS[self._step % 2])
            fmin[nxt] *= np.clip(to_lift / self.ramp_s, 0.0, 1.0)
            unloading = np.clip(to_lift / self.unload_s, 0.0, 1.0)
            if unloading < 1.0:
                fmax[nxt] = np.minimum(fmax[nxt], self.f_min + (self.f_peak - self.f_min) * unloading)
        phase = (t - self._swing_start) / self.swing_s if self._swinging is not None else 0.0
        return GaitPhase(stance, fmin, fmax, self._swinging, self._swing_start, phase, self._step)
