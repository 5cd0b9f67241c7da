"""Foot scheduler: a trot with four-leg stance phases (paper IV-B, V-A).

A cycle is: four-leg stance (``stance_s``, 0.15 s), swing of the diagonal pair (fl, br) for
``swing_s`` (0.115 s), four-leg stance, swing of (fr, bl); 0.53 s a cycle. Each swinging foot goes
back to stance as soon as it touches down after at least ``min_swing_fraction`` of the swing (early
touchdown, e.g. on a block the controller does not know); a late one keeps descending for at most
``max_extension_s`` and then counts as down without a touchdown (a forced touchdown); the next
stance phase starts when both feet of the pair are down. The minimum normal force
of a stance foot ramps from 0 to ``f_min`` over ``ramp_s`` after touchdown and back to 0 over the
last ``ramp_s`` before lift-off. The maximum normal force ramps (linearly) from ``f_peak`` down to
``f_min`` over the last ``unload_s`` before lift-off and back up over ``unload_s`` after touchdown,
so the load moves to the other pair without a jump in the torques. After a forced touchdown, and
whenever a stance foot loses its contact (it slides off a block's edge), both ramps wait at zero
and ``f_min`` until the simulator reports the foot's contact again: a foot in the air cannot carry
load, and asking it to would throw its leg.
"""

from __future__ import annotations

import numpy as np

from wbc.references import DEFAULT_MIN_NORMAL_FORCE, ContactState

PAIRS = ((0, 3), (1, 2))
"""The diagonal pairs in the description's leg order (front-left, front-right, back-left, back-right)."""


class TrotScheduler:
    """Advance with :meth:`update` every tick; it rewrites :attr:`contact` in place and keeps the
    current swing in ``swing_pair`` (None in four-leg stance), ``swing_start`` and ``step_index``."""

    def __init__(self, stance_s: float = 0.15, swing_s: float = 0.115, f_min: float = DEFAULT_MIN_NORMAL_FORCE,
                 ramp_s: float = 0.02, min_swing_fraction: float = 0.6, max_extension_s: float = 0.06,
                 start_s: float = 0.3, stop_s: float = float("inf"), unload_s: float = 0.04, f_peak: float = 250.0) -> None:
        self.stance_s, self.swing_s = stance_s, swing_s
        self.f_min, self.ramp_s = f_min, ramp_s
        self.min_swing_fraction, self.max_extension_s = min_swing_fraction, max_extension_s
        self.start_s, self.stop_s = start_s, stop_s
        self.unload_s, self.f_peak = unload_s, f_peak
        self._phase_start = start_s  # start of the current stance phase
        self.swing_pair: tuple[int, int] | None = None
        self.swing_start = 0.0
        self.step_index = 0
        self._touchdown = [-np.inf] * 4
        self._waiting = [False] * 4
        self.contact = ContactState(np.ones(4, dtype=bool), np.full(4, f_min))
        self.stance_flags = [True] * 4
        """This tick's :attr:`ContactState.stance` as a list of bools (a new list each tick)."""
        self.early_touchdowns = 0
        self.late_touchdowns = 0

    @property
    def cycle_s(self) -> float:
        return 2.0 * (self.stance_s + self.swing_s)

    def next_swing(self) -> tuple[tuple[int, int], float]:
        """The pair that swings next and its nominal start time."""
        return PAIRS[self.step_index % 2], max(self._phase_start, self.start_s) + self.stance_s

    def forecast(self, t: float, t_end: float) -> list[tuple[int, float, float]]:
        """The swings in [t, t_end) at the nominal timing from this tick's phase: (foot, lift-off,
        touchdown) times; a foot of the current swing that is already down is left out, one that is
        late lands at t."""
        out: list[tuple[int, float, float]] = []
        idx = self.step_index
        if self.swing_pair is not None:
            land = max(self.swing_start + self.swing_s, t)
            out += [(i, self.swing_start, land) for i in self.swing_pair if self._touchdown[i] < self.swing_start]
            idx, lift = idx + 1, land + self.stance_s
        else:
            lift = max(max(self._phase_start, self.start_s) + self.stance_s, t)
        while lift < min(t_end, self.stop_s):
            out += [(i, lift, lift + self.swing_s) for i in PAIRS[idx % 2]]
            idx, lift = idx + 1, lift + self.swing_s + self.stance_s
        return out

    def update(self, t: float, foot_contact: np.ndarray) -> ContactState:
        """Advance the schedule to time t given the simulator's foot contacts (scalar arithmetic: a
        tick's schedule costs a few microseconds)."""
        td, waiting = self._touchdown, self._waiting
        touching = foot_contact.tolist()
        pair = self.swing_pair
        if pair is not None:
            elapsed = t - self.swing_start
            if elapsed >= self.min_swing_fraction * self.swing_s:
                for i in pair:
                    if td[i] < self.swing_start and (touching[i] or elapsed >= self.swing_s + self.max_extension_s):
                        td[i] = t
                        waiting[i] = not touching[i]
                        if elapsed < self.swing_s - 1e-9:
                            self.early_touchdowns += 1
                        elif elapsed > self.swing_s + 1e-9:
                            self.late_touchdowns += 1
                if td[pair[0]] >= self.swing_start and td[pair[1]] >= self.swing_start:
                    self.swing_pair = pair = None
                    self._phase_start = t
                    self.step_index += 1
        elif self.start_s <= t < self.stop_s and t - self._phase_start >= self.stance_s:
            self.swing_pair = pair = PAIRS[self.step_index % 2]
            self.swing_start = t
        up = [i for i in pair if td[i] < self.swing_start] if pair is not None else []
        f_min, f_span, ramp_s, unload_s = self.f_min, self.f_peak - self.f_min, self.ramp_s, self.unload_s
        lo, hi, stance = [0.0] * 4, [np.inf] * 4, [True] * 4
        for i in range(4):
            if i in up:
                stance[i] = False
                continue
            if touching[i]:  # a stance foot's load ramps start at its contact
                if waiting[i]:
                    waiting[i] = False
                    td[i] = t
            else:
                waiting[i] = True
                td[i] = t
            since = t - td[i]
            ramped = since / ramp_s  # the ramps clipped to [0, 1] in comparisons (no calls)
            lo[i] = f_min if ramped >= 1.0 else f_min * (ramped if ramped > 0.0 else 0.0)
            if since < unload_s:
                hi[i] = f_min + f_span * (since / unload_s if since > 0.0 else 0.0)
        if pair is None and self.start_s <= t < self.stop_s:
            to_lift = self._phase_start + self.stance_s - t
            scale = min(max(to_lift / self.ramp_s, 0.0), 1.0)
            unload = min(max(to_lift / self.unload_s, 0.0), 1.0)
            for i in PAIRS[self.step_index % 2]:
                lo[i] *= scale
                if unload < 1.0:
                    hi[i] = min(hi[i], f_min + f_span * unload)
        c = self.contact
        c.stance[:] = self.stance_flags = stance
        c.force_bounds[:] = lo + hi
        return c
