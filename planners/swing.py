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

    Height: two cubic splines, lift (from ``start`` at rest to the apex, ``height`` above the
    higher end, zero vertical speed) and lower (from the apex to ``end`` at rest), each T / 2.
    Horizontal: a quintic smoothstep over the whole swing (at rest at both ends), so most of the
    forward motion happens near the apex and the foot clears the edge of a block it steps onto.
    Past T (a late touchdown) the foot keeps descending at ``descent_speed`` below ``end``.
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    h = T / 2.0
    zero = np.zeros(3)
    if t <= 0.0:
        return start.copy(), zero.copy(), zero.copy()
    if t <= T:
        apex_z = max(start[2], end[2]) + height
        if t < h:
            z, vz, az = _cubic(np.array([start[2]]), np.array([apex_z]), np.zeros(1), np.zeros(1), h, t)
        else:
            z, vz, az = _cubic(np.array([apex_z]), np.array([end[2]]), np.zeros(1), np.zeros(1), h, t - h)
        x = t / T
        d = end[:2] - start[:2]
        pos = np.empty(3)
        vel = np.empty(3)
        acc = np.empty(3)
        pos[:2] = start[:2] + d * (10 * x**3 - 15 * x**4 + 6 * x**5)
        vel[:2] = d * (30 * x**2 - 60 * x**3 + 30 * x**4) / T
        acc[:2] = d * (60 * x - 180 * x**2 + 120 * x**3) / T**2
        pos[2], vel[2], acc[2] = z[0], vz[0], az[0]
        return pos, vel, acc
    p = end.copy()
    p[2] -= descent_speed * (t - T)
    return p, np.array([0.0, 0.0, -descent_speed]), zero.copy()
