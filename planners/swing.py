"""Swing-foot reference: two cubic splines, lift then lower, each half of the swing (paper IV-B)."""

from __future__ import annotations

import numpy as np


def _cubic(p0: np.ndarray, p1: np.ndarray, v0: np.ndarray, v1: np.ndarray, T: float, s: float):
    """Position, velocity, acceleration at time s in [0, T] of the cubic Hermite from (p0, v0) to (p1, v1)."""
    a0, a1 = p0, v0
    a2 = (3 * (p1 - p0) - (2 * v0 + v1) * T) / T**2
    a3 = (2 * (p0 - p1) + (v0 + v1) * T) / T**3
    return a0 + a1 * s + a2 * s**2 + a3 * s**3, a1 + 2 * a2 * s + 3 * a3 * s**2, 2 * a2 + 6 * a3 * s


def swing_reference(start: np.ndarray, end: np.ndarray, height: float, T: float, t: float, descent_speed: float = 0.2):
    """Foot (pos, vel, acc) at time t of a swing of length T from ``start`` to ``end``.

    First half: cubic from ``start`` (at rest) to the apex (midpoint + ``height``, horizontal speed
    |end - start| / T, zero vertical speed); second half: cubic from the apex to ``end`` (at rest).
    Past T (a late touchdown) the foot keeps descending at ``descent_speed`` below ``end``.
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    h = T / 2.0
    mid = 0.5 * (start + end)
    apex = mid + np.array([0.0, 0.0, height + max(0.0, end[2] - start[2]) * 0.5])
    v_apex = np.zeros(3)
    v_apex[:2] = (end[:2] - start[:2]) / T * 1.5
    zero = np.zeros(3)
    if t <= 0.0:
        return start.copy(), zero.copy(), zero.copy()
    if t < h:
        return _cubic(start, apex, zero, v_apex, h, t)
    if t <= T:
        return _cubic(apex, end, v_apex, zero, h, t - h)
    p = end.copy()
    p[2] -= descent_speed * (t - T)
    return p, np.array([0.0, 0.0, -descent_speed]), zero.copy()
