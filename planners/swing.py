"""Swing-foot reference: two cubic splines, lift then lower, each half of the swing (paper IV-B).

A planner's swing tables (:func:`swing_tables` at sorted sample times) are made in one compiled
call when a C compiler is there (``swing_table.c``: numpy's products and sums in numpy's order, so
the same values to the bit), else in numpy."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("swing_table.c")


class _SwingTimesArgs(ctypes.Structure):
    """``wbc_swing_times`` of swing_table.c: the addresses of a :class:`SwingTimes`' arrays."""

    _fields_ = [(name, ctypes.c_void_p) for name in ("b0", "b1", "b2", "lift1", "lift2", "lift3", "lower1", "lower2", "lower3",
                                                       "late_s")] \
        + [(name, ctypes.c_long) for name in ("samples", "first_down", "last_before", "first_late")] \
        + [(name, ctypes.c_double) for name in ("T", "T2", "h2", "h3")]


_SIGNATURES = {"wbc_swing_tables": (None, [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_double,
                                         ctypes.c_double, ctypes.c_void_p])}


class SwingTimes:
    """What :func:`swing_trajectory` computes from the swing's length ``T`` and the sample times
    ``ts`` alone (the smoothstep's polynomials, the powers of the time into each half, which samples
    are before, in the lift, in the lowering and past the end): a planner whose swings share their
    length and sample times makes it once, and each swing is then a few array operations (the same
    values). Sorted times (a planner's ticks) select those parts as slices, others as masks; with
    ``compiled`` (and a C compiler) the tables at sorted times are made by swing_table.c."""

    def __init__(self, T: float, ts: np.ndarray, compiled: bool = True) -> None:
        ts = np.asarray(ts, float)
        self.T, self.ts = T, ts
        self.h = h = T / 2.0
        tc = np.clip(ts, 0.0, T)
        x = (tc / T)[:, None]
        self.smooth = (10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4, 60 * x - 180 * x**2 + 120 * x**3)
        up, before, late = tc < h, ts <= 0.0, ts > T
        ordered = ts.size < 2 or bool(np.all(ts[1:] >= ts[:-1]))
        if ordered:  # each part is a run of samples
            n = ts.size
            first_down, last_before, first_late = int(up.sum()), int(before.sum()), n - int(late.sum())
            up, before, late = slice(0, first_down), slice(0, last_before), slice(first_late, n)
            down = slice(first_down, n)
        else:
            down = ~up
        self.up, self.down, self.before, self.late = up, down, before, late
        lift, lower = tc[up], tc[down] - h
        self.lift = (lift, lift**2, lift**3)
        self.lower = (lower, lower**2, lower**3)
        self.late_s = ts[late] - T
        if compiled and ordered:
            from wbc.codegen import optional_source

            self._lib = optional_source(SOURCE, _SIGNATURES)
        else:
            self._lib = None
        if self._lib is not None:
            arrays = [np.ascontiguousarray(a[:, 0]) for a in self.smooth] + [np.ascontiguousarray(a) for a in (*self.lift, *self.lower)]
            arrays.append(np.ascontiguousarray(self.late_s))
            self._keep = arrays  # the C side holds their addresses
            self._args = _SwingTimesArgs(*(a.ctypes.data for a in arrays), n, first_down, last_before, first_late,
                                         T, T**2, h**2, h**3)
            self._ref = ctypes.byref(self._args)
            self._feet = np.zeros((2, 0, 3))  # the ends of the feet of a call, copied in (its address taken once)

    def _tables(self, starts: np.ndarray, ends: np.ndarray, height: float, descent_speed: float) -> np.ndarray:
        """The compiled :func:`swing_tables` (k x 3 x 3 x samples, before its transposition)."""
        k = starts.shape[0]
        if self._feet.shape[1] < k:
            self._feet = np.zeros((2, k, 3))
            self._feet_at = (self._feet.ctypes.data, self._feet[1].ctypes.data)
        self._feet[0, :k], self._feet[1, :k] = starts, ends
        out = np.empty((k, 3, 3, self.ts.size))
        self._lib.wbc_swing_tables(self._ref, *self._feet_at, k, height, descent_speed,
                                   ctypes.addressof(ctypes.c_char.from_buffer(out)))  # a new array's address, cheaper than out.ctypes
        return out

    @property
    def compiled(self) -> bool:
        """Whether :func:`swing_tables` at these times is the compiled call (else numpy)."""
        return self._lib is not None

    def matches(self, T: float, ts: np.ndarray) -> bool:
        return T == self.T and (ts is self.ts or (ts.shape == self.ts.shape and bool(np.array_equal(ts, self.ts))))


def _cubic_rest_to_rest(z0: float, z1: float, T: float, s: tuple[np.ndarray, np.ndarray, np.ndarray]):
    """Position, velocity, acceleration of the cubic from z0 to z1 over [0, T], at rest at both ends,
    at the times whose (s, s^2, s^3) are given."""
    s1, s2, s3 = s
    a2 = 3 * (z1 - z0) / T**2
    a3 = 2 * (z0 - z1) / T**3
    return z0 + a2 * s2 + a3 * s3, 2 * a2 * s1 + 3 * a3 * s2, 2 * a2 + 6 * a3 * s1


def swing_table(start: np.ndarray, end: np.ndarray, height: float, T: float, ts: np.ndarray,
                descent_speed: float = 0.2, times: SwingTimes | None = None) -> np.ndarray:
    """:func:`swing_trajectory` as one array, len(ts) x 3 x 3: (sample, position / velocity /
    acceleration, xyz), a planner's table of the swing's rows."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    return swing_tables(start[None], end[None], height, T, ts, descent_speed, times)[0]


def swing_tables(starts: np.ndarray, ends: np.ndarray, height: float, T: float, ts: np.ndarray,
                 descent_speed: float = 0.2, times: SwingTimes | None = None) -> np.ndarray:
    """:func:`swing_table` of several feet swinging together (``starts``, ``ends``: k x 3): a
    k x len(ts) x 3 x 3 array (the same values as k tables, element for element). It is computed
    with the samples along the last axis (long contiguous loops; numpy is slow over an inner axis
    of 2 or 3) and returned as a transposed view of that."""
    starts, ends = np.asarray(starts, float), np.asarray(ends, float)
    ts = np.asarray(ts, float)
    if times is None or not times.matches(T, ts):
        times = SwingTimes(T, ts)
    k = starts.shape[0]
    if times.compiled and starts.shape == ends.shape == (k, 3) and k and times.ts.size:
        return times._tables(starts, ends, height, descent_speed).transpose(0, 3, 1, 2)
    out = np.empty((k, 3, 3, times.ts.size))  # foot, position / velocity / acceleration, xyz, sample
    pos, vel, acc = out[:, 0], out[:, 1], out[:, 2]
    apex = (np.maximum(starts[:, 2], ends[:, 2]) + height)[:, None]
    z0, z1 = starts[:, 2:3], ends[:, 2:3]
    d = (ends[:, :2] - starts[:, :2])[:, :, None]
    b0, b1, b2 = (b[:, 0] for b in times.smooth)
    pos[:, :2] = starts[:, :2, None] + d * b0
    vel[:, :2] = d * b1 / T
    acc[:, :2] = d * b2 / T**2
    up, down = times.up, times.down
    pos[:, 2, up], vel[:, 2, up], acc[:, 2, up] = _cubic_rest_to_rest(z0, apex, times.h, times.lift)
    pos[:, 2, down], vel[:, 2, down], acc[:, 2, down] = _cubic_rest_to_rest(apex, z1, times.h, times.lower)
    before, late = times.before, times.late
    pos[:, :, before] = starts[:, :, None]
    vel[:, :, before] = 0.0
    acc[:, :, before] = 0.0
    if times.late_s.size:
        pos[:, :, late] = ends[:, :, None]
        pos[:, 2, late] -= descent_speed * times.late_s
        vel[:, :, late] = np.array([0.0, 0.0, -descent_speed])[:, None]
        acc[:, :, late] = 0.0
    return out.transpose(0, 3, 1, 2)


def swing_trajectory(start: np.ndarray, end: np.ndarray, height: float, T: float, ts: np.ndarray,
                     descent_speed: float = 0.2, times: SwingTimes | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Foot positions, velocities and accelerations (each len(ts) x 3) at the times ``ts`` of a swing
    of length T from ``start`` to ``end`` (``times``: :class:`SwingTimes` of this T and ts, made once).

    Height: two cubic splines, lift (from ``start`` at rest to the apex, ``height`` above the
    higher end, zero vertical speed) and lower (from the apex to ``end`` at rest), each T / 2.
    Horizontal: a quintic smoothstep over the whole swing (at rest at both ends), so most of the
    forward motion happens near the apex and the foot clears the edge of a block it steps onto.
    Before 0 the foot is at ``start``; past T (a late touchdown) it keeps descending at
    ``descent_speed`` below ``end``.
    """
    tab = swing_table(start, end, height, T, ts, descent_speed, times)
    return tab[:, 0], tab[:, 1], tab[:, 2]


def swing_reference(start: np.ndarray, end: np.ndarray, height: float, T: float, t: float, descent_speed: float = 0.2):
    """:func:`swing_trajectory` at one time t: (pos, vel, acc), each a 3-vector."""
    p, v, a = swing_trajectory(start, end, height, T, np.array([t]), descent_speed)
    return p[0], v[0], a[0]
