"""Object trajectory planners: ``paper`` (artificial potentials + cubic splines) and ``quintic``.

Both plan in the vertical plane of the path (the course runs along -y at x = 0): the object keeps
its start height except where the scene's wall forces it under the lintel, with the object's top
and the robot 2 cm clear of it. The time law along the path is a smooth ramp to the cruise speed.

- ``paper``: an elastic band z_i(y_i) relaxed in an artificial potential: attraction to the start
  height, a repulsive barrier (1/rho - 1/rho0)^2 from the lintel (rho: vertical distance below the
  highest allowed position of the object's CoM), a smoothing term; the relaxed waypoints are
  interpolated by cubic splines z(y) (a sequence of cubic segments), composed with the time law.
- ``quintic``: minimum-jerk quintic segments between a few waypoints of the same geometry (start,
  dip entry, dip, dip exit, goal), each with zero velocity and acceleration in z at its ends.
"""

from __future__ import annotations

import bisect
import ctypes
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from robots.course import Course
from robots.errors import ParameterError, UnknownNameError

from .config import OBJECT_PLANNERS

GRAVITY = 9.81


@dataclass
class PathSpec:
    start: np.ndarray
    goal: np.ndarray
    speed: float
    clearance: float = 0.02
    ramp_s: float = 2.0
    start_delay_s: float = 0.5


def allowed_height(course: Course, y: np.ndarray, side: float, clearance: float, y_pad: float = 0.0) -> np.ndarray:
    """Highest allowed z of the object's CoM at each y (inf where no obstacle is above); ``y_pad``
    widens the obstacle's span (the band's node spacing, so the spline between nodes stays clear).

    The span is where the object's footprint, or behind it the robot's parts that stand higher than
    the lintel (``course.trail``), is under the wall, widened by the clearance."""
    zmax = np.full_like(y, np.inf, dtype=float)
    w = course.wall
    if w is None:
        return zmax
    lo, hi = w.y_range
    ahead = side / 2.0 + clearance + y_pad
    behind = max(side / 2.0, course.trail) + clearance + y_pad
    if course.object_goal[1] < course.object_start[1]:  # travelling along -y: the trailing parts pass the wall's low side last
        inside = (y > lo - behind) & (y < hi + ahead)
    else:
        inside = (y > lo - ahead) & (y < hi + behind)
    zmax[inside] = w.gap_height - clearance - side / 2.0
    return zmax


BAND_SOURCE = Path(__file__).with_name("relax_band.c")
_BAND_SIGNATURES = {"wbc_relax_band": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_long, ctypes.c_double, ctypes.c_long, ctypes.c_double,
                                                      ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_void_p])}

_BANDS: dict[bytes, np.ndarray] = {}
"""Relaxed bands computed in this process, by their inputs (a campaign's warmed worker server
computes each of its courses' bands once; the runs forked from it find them here)."""


def relax_band(y: np.ndarray, z_nom: float, zmax: np.ndarray, iters: int = 20000, rho0: float = 0.08,
               eta: float = 1e-5, k_att: float = 4.0, k_smooth: float = 300.0) -> np.ndarray:
    """Gradient descent of the elastic band in the potential; endpoints fixed at z_nom (the same
    inputs give the same band: computed once per process, by ``relax_band.c`` when a C compiler is
    there, the same bits as numpy's :func:`_relax_band`)."""
    key = np.asarray(zmax, float).tobytes() + np.array([z_nom, iters, rho0, eta, k_att, k_smooth], float).tobytes()
    if key not in _BANDS:
        zmax = np.ascontiguousarray(zmax, dtype=float)
        _BANDS[key] = _relax_band_compiled(zmax, z_nom, iters, rho0, eta, k_att, k_smooth)
        if _BANDS[key] is None:
            _BANDS[key] = _relax_band(zmax, z_nom, iters, rho0, eta, k_att, k_smooth)
    return _BANDS[key].copy()


def _relax_band_compiled(zmax: np.ndarray, z_nom: float, iters: int, rho0: float, eta: float, k_att: float,
                         k_smooth: float) -> np.ndarray | None:
    """:func:`_relax_band` by ``relax_band.c``, or None without a C compiler (or a usable cache)."""
    from wbc.codegen import optional_source

    lib = optional_source(BAND_SOURCE, _BAND_SIGNATURES)
    if lib is None:
        return None
    z = np.empty_like(zmax)
    if lib.wbc_relax_band(zmax.ctypes.data, zmax.size, z_nom, int(iters), rho0, eta, k_att, k_smooth, z.ctypes.data) != 0:
        return None
    return z


def _relax_band(zmax: np.ndarray, z_nom: float, iters: int, rho0: float, eta: float, k_att: float, k_smooth: float) -> np.ndarray:
    z = np.minimum(z_nom, np.where(np.isfinite(zmax), zmax - 0.5 * rho0, z_nom))
    for _ in range(iters):
        rho = np.where(np.isfinite(zmax), zmax - z, np.inf)
        near = rho < rho0
        grad = k_att * (z - z_nom)
        r = np.where(near, np.maximum(rho, 1e-4), 1.0)
        grad = grad + np.where(near, eta * (1.0 / r - 1.0 / rho0) / r**2, 0.0)  # d/dz of the barrier
        lap = np.zeros_like(z)
        lap[1:-1] = 2 * z[1:-1] - z[:-2] - z[2:]
        grad = grad + k_smooth * lap
        step = 0.4 / (k_att + 4 * k_smooth)
        z_new = z - np.clip(step * grad, -1e-3, 1e-3)  # at most 1 mm a step: the barrier is stiff
        z_new[0] = z_new[-1] = z_nom
        z = np.minimum(z_new, np.where(np.isfinite(zmax), zmax - 5e-3, np.inf))  # 5 mm spline allowance
    return z


_RAMP_POWERS = np.array([3.0, 4.0, 5.0, 6.0])
"""The powers of the ramp's polynomials that numpy computes with ``pow`` (``x**2`` is a product)."""


class TimeLaw:
    """s(t) from 0 to L: smooth (quintic) ramp-up to ``speed``, cruise, ramp-down (vectorised over t)."""

    def __init__(self, length: float, speed: float, ramp_s: float, delay_s: float) -> None:
        self.L, self.v, self.Tr, self.t0 = length, speed, ramp_s, delay_s
        ramp_len = speed * ramp_s / 2.0
        if 2 * ramp_len > length:
            self.Tr = length / speed
            ramp_len = length / 2.0
        self.cruise = (length - 2 * ramp_len) / speed
        self.duration = delay_s + 2 * self.Tr + self.cruise
        self._s1 = float(self._ramp(np.array([self.Tr]))[0][0])

    def _ramp(self, tau: np.ndarray):  # velocity profile 0 -> v, smoothstep (C2); returns (s, v, a) of the ramp
        x = np.clip(tau / self.Tr, 0.0, 1.0)
        vel = self.v * (10 * x**3 - 15 * x**4 + 6 * x**5)
        pos = self.v * self.Tr * (2.5 * x**4 - 3 * x**5 + x**6)
        acc = self.v / self.Tr * (30 * x**2 - 60 * x**3 + 30 * x**4)
        return pos, vel, acc

    def _ramp_at(self, tau: float) -> tuple[float, float, float]:
        """:meth:`_ramp` at one time, in the same operations (the same values). The powers are
        numpy's: a SIMD build of numpy (AVX-512) takes ``x**3`` of an array from its own vector
        ``pow``, which differs from the C library's (a Python float's ``**``) in the last bit of
        about one value in twenty; the rest is products and sums, the same in both."""
        x = min(max(tau / self.Tr, 0.0), 1.0)
        x3, x4, x5, x6 = np.power(np.array([x]), _RAMP_POWERS).tolist()
        vel = self.v * (10 * x3 - 15 * x4 + 6 * x5)
        pos = self.v * self.Tr * (2.5 * x4 - 3 * x5 + x6)
        acc = self.v / self.Tr * (30 * (x * x) - 60 * x3 + 30 * x4)  # numpy squares x**2 by x * x
        return pos, vel, acc

    def at(self, t: float) -> tuple[float, float, float]:
        """(s, s', s'') at one time: the branch :meth:`__call__` selects, without its arrays."""
        tau = float(t) - self.t0
        if tau <= 0:
            return 0.0, 0.0, 0.0
        if tau >= 2 * self.Tr + self.cruise:
            return self.L, 0.0, 0.0
        if tau >= self.Tr + self.cruise:
            pos, vel, acc = self._ramp_at(self.Tr - (tau - self.Tr - self.cruise))
            return self.L - pos, vel, -acc
        if tau >= self.Tr:
            return self._s1 + self.v * (tau - self.Tr), self.v, 0.0
        return self._ramp_at(tau)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tau = np.asarray(t, float) - self.t0
        up = self._ramp(tau)
        down = self._ramp(self.Tr - (tau - self.Tr - self.cruise))
        cruising = (tau >= self.Tr) & (tau < self.Tr + self.cruise)
        braking = (tau >= self.Tr + self.cruise) & (tau < 2 * self.Tr + self.cruise)
        done = tau >= 2 * self.Tr + self.cruise
        s = np.where(cruising, self._s1 + self.v * (tau - self.Tr), np.where(braking, self.L - down[0], up[0]))
        sd = np.where(cruising, self.v, np.where(braking, down[1], up[1]))
        sdd = np.where(cruising, 0.0, np.where(braking, -down[2], up[2]))
        s, sd, sdd = np.where(done, self.L, s), np.where(done, 0.0, sd), np.where(done, 0.0, sdd)
        before = tau <= 0
        return np.where(before, 0.0, s), np.where(before, 0.0, sd), np.where(before, 0.0, sdd)


class ObjectTrajectory:
    """p(t) = start + s(t) u (horizontal) with z = z(y): position, velocity, acceleration in {W}.

    The shared planner interface: ``traj.sample_at(ts) -> (P, V, A)`` ((T, 3) arrays at the times
    ``ts``), ``traj(t) -> (p, v, a)`` at one time, ``duration``, and, when ``tilts`` is True,
    ``traj.tilt_at(ts) -> (R (T, 3, 3), W, W_dot)``, the tray's rotation from its start orientation and
    its angular velocity and acceleration in {W} (level trajectories do not tilt).
    """

    tilts = False
    planning_time_s = 0.0

    def __init__(self, spec: PathSpec, z_of_s) -> None:
        self.spec = spec
        self.start, self.goal = np.asarray(spec.start, float), np.asarray(spec.goal, float)
        d = self.goal[:2] - self.start[:2]
        self.length = float(np.linalg.norm(d))
        self.u = d / self.length
        self.law = TimeLaw(self.length, spec.speed, spec.ramp_s, spec.start_delay_s)
        self.z_of_s = z_of_s  # arc lengths s (array) -> (z, dz/ds, d2z/ds2)

    @property
    def duration(self) -> float:
        return self.law.duration

    def sample_at(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = self.law(np.atleast_1d(np.asarray(ts, float)))
        z, z1, z2 = self.z_of_s(s)
        P = np.empty((s.size, 3))
        V = np.empty((s.size, 3))
        A = np.empty((s.size, 3))
        P[:, :2] = self.start[:2] + s[:, None] * self.u
        V[:, :2] = sd[:, None] * self.u
        A[:, :2] = sdd[:, None] * self.u
        P[:, 2], V[:, 2], A[:, 2] = z, z1 * sd, z2 * sd**2 + z1 * sdd
        return P, V, A

    def __call__(self, t: float):
        P, V, A = self.sample_at([t])
        return P[0], V[0], A[0]

    def sample_one(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample_at` at the one time ``t`` ((1, 3) arrays, the same values), in scalar
        arithmetic where the profile allows it (a swing's start asks for one time, in a tick)."""
        at = getattr(self.z_of_s, "at", None) if type(self).sample_at is ObjectTrajectory.sample_at else None
        if at is None:  # another trajectory (the OCP's), or a height profile without a scalar form
            return self.sample_at([t])
        s, sd, sdd = self.law.at(t)
        z, z1, z2 = at(s)
        P, V, A = np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3))
        P[0, :2] = self.start[:2] + s * self.u
        V[0, :2] = sd * self.u
        A[0, :2] = sdd * self.u
        P[0, 2], V[0, 2], A[0, 2] = z, z1 * sd, z2 * (sd * sd) + z1 * sdd
        return P, V, A

    def sample(self, dt: float = 0.01):
        """Times and (T, 3) positions, velocities, accelerations."""
        t = np.arange(0.0, self.duration + dt, dt)
        return (t, *self.sample_at(t))


def plan_object_path(name: str, course: Course, side: float, speed: float, clearance: float = 0.02,
                     start_delay_s: float = 0.5, ramp_s: float = 2.0) -> ObjectTrajectory:
    """Plan the object's trajectory from ``course.object_start`` to ``course.object_goal`` with
    ``paper`` or ``quintic`` (``ocp`` needs the object and the cone: :func:`planners.ocp.plan_ocp`)."""
    if name not in ("paper", "quintic"):
        raise UnknownNameError("planner.name", name, OBJECT_PLANNERS)
    if not speed > 0:
        raise ParameterError("planner.speed", speed, "a speed > 0 m/s")
    spec = PathSpec(np.asarray(course.object_start, float), np.asarray(course.object_goal, float), speed, clearance, ramp_s, start_delay_s)
    start, goal = spec.start, spec.goal
    length = float(np.linalg.norm(goal[:2] - start[:2]))
    u = (goal[:2] - start[:2]) / length
    s = np.linspace(0.0, length, 81)
    y = start[1] + s * u[1]
    zmax = allowed_height(course, y, side, clearance, y_pad=float(s[1] - s[0]))
    z_nom = float(start[2])
    if name == "paper":
        z = relax_band(s, z_nom, zmax)
        traj = ObjectTrajectory(spec, _spline_profile(CubicSpline(s, z, bc_type="clamped")))
    else:
        traj = ObjectTrajectory(spec, _quintic_profile(s, z_nom, zmax))
    return traj


class _SplineProfile:
    """s -> (z, z', z'') of a cubic spline, clamped to its knots (arrays), and :meth:`at` one s."""

    def __init__(self, spline: CubicSpline) -> None:
        self.lo, self.hi = float(spline.x[0]), float(spline.x[-1])
        self.pieces = (spline, spline.derivative(1), spline.derivative(2))
        self._knots = spline.x.tolist()
        self._coefs = [poly.c.T.tolist() for poly in self.pieces]  # per piece, per interval: highest power first

    def __call__(self, ss: np.ndarray):
        ss = np.clip(ss, self.lo, self.hi)
        return tuple(poly(ss) for poly in self.pieces)

    def at(self, s: float) -> tuple[float, float, float]:
        """The three at one s, summed as scipy's piecewise polynomials sum them (lowest power first,
        the powers by repeated products: the same values)."""
        s = min(max(s, self.lo), self.hi)
        i = min(max(bisect.bisect_right(self._knots, s) - 1, 0), len(self._knots) - 2)
        d = s - self._knots[i]
        out = []
        for coefs in self._coefs:
            c = coefs[i]
            total, power = 0.0, 1.0
            for k in range(len(c) - 1, -1, -1):
                total = total + c[k] * power
                power *= d
            out.append(total)
        return out[0], out[1], out[2]


def _spline_profile(spline: CubicSpline) -> _SplineProfile:
    return _SplineProfile(spline)


def _quintic_profile(s: np.ndarray, z_nom: float, zmax: np.ndarray):
    """Quintic segments z(s): nominal -> dip -> nominal over the obstacle's span, with margins."""
    blocked = np.isfinite(zmax) & (zmax < z_nom)
    if not blocked.any():
        return lambda ss: (np.full_like(ss, z_nom), np.zeros_like(ss), np.zeros_like(ss))
    z_dip = float(np.min(zmax[blocked])) - 0.005
    s_in, s_out = float(s[blocked][0]), float(s[blocked][-1])
    span = max(0.6, 4.0 * (z_nom - z_dip))  # descend over >= 0.6 m
    knots = [(0.0, z_nom), (max(0.0, s_in - span), z_nom), (s_in, z_dip), (s_out, z_dip), (min(s[-1], s_out + span), z_nom), (float(s[-1]), z_nom)]

    def f(ss: np.ndarray):
        z, z1, z2 = np.full_like(ss, z_nom), np.zeros_like(ss), np.zeros_like(ss)
        for (a, za), (b, zb) in zip(knots[:-1], knots[1:]):
            T = b - a
            if T <= 0:
                continue
            on = (ss >= a) & (ss <= b) if b < knots[-1][0] else ss >= a
            x = np.clip((ss[on] - a) / T, 0.0, 1.0)
            dz = zb - za
            z[on] = za + dz * (10 * x**3 - 15 * x**4 + 6 * x**5)
            z1[on] = dz / T * (30 * x**2 - 60 * x**3 + 30 * x**4)
            z2[on] = dz / T**2 * (60 * x - 180 * x**2 + 120 * x**3)
        return z, z1, z2

    return f
