"""Swing-foot reference: two cubic splines, lift then lower, each half of the swing (paper IV-B)."""

from __future__ import annotations

import numpy as np


def _cubic_rest_to_rest(z0: float, z1: float, T: float, s: np.ndarray):
    """Position, velocity, acceleration at times s in [0, T] of the cubic from z0 to z1, at rest at both ends."""
    a2 = 3 * (z1 - z0) / T**2
    a3 = 2 * (z0 - z1) / T**3
    return z0 + a2 * s**2 + a3 * s**3, 2 * a2 * s + 3 * a3 * s**2, 2 * a2 + 6 * a3 * s


def swing_trajectory(start: np.ndarray, end: np.ndarray, height: float, T: float, ts: np.ndarray,
                     descent_speed: float = 0.2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Foot positions, velocities and accelerations (each len(ts) x 3) at the times ``ts`` of a swing
    of length T from ``start`` to ``end``.

    Height: two cubic splines, lift (from ``start`` at rest to the apex, ``height`` above the
    higher end, zero vertical speed) and lower (from the apex to ``end`` at rest), each T / 2.
    Horizontal: a quintic smoothstep over the whole swing (at rest at both ends), so most of the
    forward motion happens near the apex and the foot clears the edge of a block it steps onto.
    Before 0 the foot is at ``start``; past T (a late touchdown) it keeps descending at
    ``descent_speed`` below ``end``.
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    ts = np.asarray(ts, float)
    h = T / 2.0
    apex = max(start[2], end[2]) + height
    tc = np.clip(ts, 0.0, T)
    x = (tc / T)[:, None]
    d = end[:2] - start[:2]
    pos = np.empty((ts.size, 3))
    vel = np.zeros((ts.size, 3))
    acc = np.zeros((ts.size, 3))
    pos[:, :2] = start[:2] + d * (10 * x**3 - 15 * x**4 + 6 * x**5)
    vel[:, :2] = d * (30 * x**2 - 60 * x**3 + 30 * x**4) / T
    acc[:, :2] = d * (60 * x - 180 * x**2 + 120 * x**3) / T**2
    up = tc < h
    zu, vu, au = _cubic_rest_to_rest(start[2], apex, h, tc)
    zd, vd, ad = _cubic_rest_to_rest(apex, end[2], h, tc - h)
    pos[:, 2], vel[:, 2], acc[:, 2] = np.where(up, zu, zd), np.where(up, vu, vd), np.where(up, au, ad)
    before, late = ts <= 0.0, ts > T
    pos[before], vel[before], acc[before] = start, 0.0, 0.0
    if late.any():
        pos[late] = end
        pos[late, 2] -= descent_speed * (ts[late] - T)
        vel[late] = [0.0, 0.0, -descent_speed]
        acc[late] = 0.0
    return pos, vel, acc


def swing_reference(start: np.ndarray, end: np.ndarray, height: float, T: float, t: float, descent_speed: float = 0.2):
    """:func:`swing_trajectory` at one time t: (pos, vel, acc), each a 3-vector."""
    p, v, a = swing_trajectory(start, end, height, T, np.array([t]), descent_speed)
    return p[0], v[0], a[0]
