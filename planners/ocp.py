"""Planner ``ocp``: the object's motion as a CasADi optimal-control problem with non-sliding constraints.

Decision variables on a uniform grid of N intervals (duration T free, or fixed by the config):

- state x_k = [p, v, a] (object CoM, {W}) and [phi, theta, phi_dot, theta_dot, phi_ddot,
  theta_ddot] (tray roll about world x and pitch about world y; the heading is the start's);
- control: the jerk of p and of (phi, theta), constant over each interval. The integrator chain is
  integrated exactly (the transition of a triple integrator), so this is direct multiple shooting
  whose "integration" has no error: between knots the trajectory is the cubic polynomial the knots
  define, which the output evaluates and the tests check between knots;
- at every knot the four bottom-vertex contact forces f_i (tray frame) and a cone utilisation u.

Constraints per knot: the object dynamics (1) for a cube (isotropic inertia I = m d^2 / 6, so the
gyroscopic term vanishes) equal the contact wrench, G F_c = [R^T m (a - g); R^T I omega_dot] about
the CoM in the tray frame; each f_i inside the tray cone shrunk by u (the controller's choice:
inner/outer pyramid faces n_j . f_t <= u rho_k f_z, or the exact cone f_t^2 <= (u mu f_z)^2 as a
smooth constraint), u <= 1 - safety margin, and f_z >= 10 % of m g / 4 (no vertex unloads: the cube
does not tip); vertical acceleration above -(1 - safety) g; the speed below ``planner.speed`` and
the acceleration below ``ocp_max_acc``; tilt below ``ocp_max_tilt_deg``; the course: the object's
top (with its tilt) under the lintel wherever the object overlaps the wall's y-range (a smooth
indicator of y, padded by one knot spacing), x inside the gap, z in the reachable range.
Boundary: at rest and level at the start (the measured object position) and at the goal.

Objective: w_time T + w_jerk sum ||j||^2 h + w_margin mean(u) (the average cone utilisation:
lower is more robust). Warm start: the ``paper`` planner's trajectory on the same grid.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from robots.course import Course
from robots.object import bottom_vertices
from robots.errors import ParameterError, WaiterError
from wbc.cones import validate_cone

from .object_path import GRAVITY, ObjectTrajectory, allowed_height, plan_object_path

REACH_Z = (0.45, 0.9)
"""Range of the object's CoM height (m) the robot reaches with the tray level (start: 0.8 m)."""


class PlanningError(WaiterError):
    """The trajectory optimisation failed or is infeasible."""


@dataclass
class OCPOptions:
    knots: int = 80
    duration: float = 0.0
    """Fixed duration of the motion (s); 0 = free final time."""
    w_time: float = 1.0
    w_jerk: float = 1.0
    w_margin: float = 10.0
    safety: float = 0.2
    """The cone utilisation is kept below 1 - safety (a 20 % margin on mu by default)."""
    max_tilt_deg: float = 15.0
    max_acc: float = 2.0
    max_speed: float = 0.15

    def validate(self) -> "OCPOptions":
        if not isinstance(self.knots, int) or self.knots < 10:
            raise ParameterError("planner.ocp_knots", self.knots, "an integer >= 10")
        if self.duration < 0:
            raise ParameterError("planner.ocp_duration", self.duration, "seconds >= 0 (0: free final time)")
        if not 0.0 <= self.safety < 1.0:
            raise ParameterError("planner.ocp_safety", self.safety, "a fraction in [0, 1)")
        for k in ("w_time", "w_jerk", "w_margin"):
            if getattr(self, k) < 0:
                raise ParameterError(f"planner.ocp_{k}", getattr(self, k), "a weight >= 0")
        for k in ("max_tilt_deg", "max_acc", "max_speed"):
            if not getattr(self, k) > 0:
                raise ParameterError(f"planner.ocp_{k}" if k != "max_speed" else "planner.speed", getattr(self, k), "a value > 0")
        return self


def tilt_rotation(phi, theta, lib=np):
    """R = Rx(phi) Ry(theta) (world-frame roll then pitch), for numpy or casadi symbols."""
    c1, s1, c2, s2 = lib.cos(phi), lib.sin(phi), lib.cos(theta), lib.sin(theta)
    if lib is np:
        zero = np.zeros_like(c1)
        return np.array([[c2, zero, s2], [s1 * s2, c1, -s1 * c2], [-c1 * s2, s1, c1 * c2]], dtype=float)
    rows = [[c2, 0.0, s2], [s1 * s2, c1, -s1 * c2], [-c1 * s2, s1, c1 * c2]]
    return ca.vertcat(*[ca.horzcat(*r) for r in rows])


def tilt_rates(phi, phid, thd, phidd, thdd, lib=np):
    """World angular velocity and acceleration of Rx(phi) Ry(theta)."""
    zero = 0.0 * phi
    ey = [zero, lib.cos(phi), lib.sin(phi)]  # Rx(phi) e_y
    dey = [zero, -lib.sin(phi) * phid, lib.cos(phi) * phid]
    w = [phid, thd * ey[1], thd * ey[2]]
    wd = [phidd, thdd * ey[1] + thd * dey[1], thdd * ey[2] + thd * dey[2]]
    if lib is np:
        return np.array(w, float), np.array(wd, float)
    return ca.vertcat(*w), ca.vertcat(*wd)


def face_normals(kind: str, edges: int, mu: float) -> tuple[np.ndarray, float]:
    """Tangential face normals (k x 2) and the face distance per unit utilisation and normal force
    (rho: mu cos(pi/k) for the inner pyramid, mu for the outer one)."""
    ang = 2.0 * np.pi * np.arange(1, edges + 1) / edges + np.pi / edges
    rho = mu * np.cos(np.pi / edges) if kind == "inner" else mu
    return np.stack([np.cos(ang), np.sin(ang)], axis=1), float(rho)


def vertex_map(side: float) -> np.ndarray:
    """G (6 x 12): the wrench about the cube's CoM (tray frame) of forces at its 4 bottom vertices
    (in :data:`robots.object.VERTEX_SIGNS` order)."""
    G = np.zeros((6, 12))
    for i, r in enumerate(bottom_vertices(side)):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return G


class OCPTrajectory(ObjectTrajectory):
    """The optimised trajectory: piecewise-cubic position and tilt (constant jerk per interval)."""

    tilts = True

    def __init__(self, t0: float, h: float, X: np.ndarray, J: np.ndarray, info: dict) -> None:
        self.t0, self.h, self.X, self.J = t0, h, X, J  # X: (N+1, 15) knots, J: (N, 5) jerks
        self.N = J.shape[0]
        self.info = info
        self.planning_time_s = info["planning_time_s"]
        self.start, self.goal = X[0, :3].copy(), X[-1, :3].copy()

    @property
    def duration(self) -> float:
        return self.t0 + self.N * self.h

    def _states(self, ts) -> np.ndarray:
        """[p, v, a] (9) and [ang, ang_d, ang_dd] (6) at the times ``ts`` (T x 15), exact on the cubic pieces."""
        tau = np.atleast_1d(np.asarray(ts, float)) - self.t0
        k = np.clip((tau / self.h).astype(int), 0, self.N - 1)
        s = np.clip(tau - k * self.h, 0.0, self.h)[:, None]
        s = np.where(tau[:, None] <= 0, 0.0, s)
        x, j = self.X[k], self.J[k]
        x = np.where(tau[:, None] <= 0, self.X[0], x)
        j = np.where(tau[:, None] <= 0, 0.0, j)
        out = np.empty((tau.size, 15))
        for pos, vel, acc, jj in ((slice(0, 3), slice(3, 6), slice(6, 9), j[:, :3]), (slice(9, 11), slice(11, 13), slice(13, 15), j[:, 3:])):
            p, v, a = x[:, pos], x[:, vel], x[:, acc]
            out[:, pos] = p + v * s + a * s**2 / 2 + jj * s**3 / 6
            out[:, vel] = v + a * s + jj * s**2 / 2
            out[:, acc] = a + jj * s
        return out

    def sample_at(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = self._states(ts)
        return x[:, 0:3], x[:, 3:6], x[:, 6:9]

    def tilt_at(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R_tilt (T, 3, 3), omega (T, 3), omega_dot (T, 3)) in {W} at the times ``ts``."""
        x = self._states(ts)
        R = np.moveaxis(tilt_rotation(x[:, 9], x[:, 10]), -1, 0)
        w, wd = tilt_rates(x[:, 9], x[:, 11], x[:, 12], x[:, 13], x[:, 14])
        return R, np.moveaxis(w, -1, 0), np.moveaxis(wd, -1, 0)

    def tilt(self, t: float):
        """(R_tilt, omega, omega_dot) in {W} at t."""
        R, w, wd = self.tilt_at([t])
        return R[0], w[0], wd[0]


def plan_ocp(course: Course, mass: float, side: float, mu: float, cone: str, edges: int, options: OCPOptions,
             clearance: float = 0.02, start_delay_s: float = 0.5, ramp_s: float = 2.0) -> OCPTrajectory:
    """Solve the OCP from ``course.object_start`` to ``course.object_goal`` (see the module doc)."""
    validate_cone(cone, edges)
    opt = options.validate()
    t_wall = time.perf_counter()
    N = opt.knots
    start, goal = np.asarray(course.object_start, float), np.asarray(course.object_goal, float)
    warm = plan_object_path("paper", course, side, opt.max_speed, clearance, start_delay_s=0.0, ramp_s=ramp_s)
    T0 = opt.duration or warm.duration

    o = ca.Opti()
    X = o.variable(15, N + 1)
    U = o.variable(5, N)
    F = o.variable(12, N + 1)
    util = o.variable(1, N + 1)
    T = o.parameter() if opt.duration else o.variable()
    h = T / N
    groups: dict[str, list] = {k: [] for k in ("integrator", "boundary", "wrench", "cone", "normal_force", "lintel", "gap", "reach", "speed", "acceleration", "vertical_acc", "tilt", "duration")}

    def eq(name, lhs, rhs):
        groups[name].append(("eq", lhs - rhs))
        o.subject_to(lhs == rhs)

    def le(name, lhs, rhs):
        groups[name].append(("le", lhs - rhs))
        o.subject_to(lhs <= rhs)

    # exact integration of the triple integrators (multiple shooting without integration error)
    for k in range(N):
        x, j = X[:, k], U[:, k]
        for pos, n, jj in ((0, 3, j[:3]), (9, 2, j[3:])):
            p, v, a = x[pos : pos + n], x[pos + n : pos + 2 * n], x[pos + 2 * n : pos + 3 * n]
            nxt = ca.vertcat(p + v * h + a * h**2 / 2 + jj * h**3 / 6, v + a * h + jj * h**2 / 2, a + jj * h)
            eq("integrator", X[pos : pos + 3 * n, k + 1], nxt)
    rest = np.zeros(6)
    eq("boundary", X[:9, 0], np.r_[start, rest])
    eq("boundary", X[:9, N], np.r_[goal, rest])
    eq("boundary", X[9:, 0], 0)
    eq("boundary", X[9:, N], 0)
    if not opt.duration:
        le("duration", 0.2 * T0, T)
        le("duration", T, 3.0 * T0)

    G = vertex_map(side)
    inertia = mass * side**2 / 6.0
    fz_min = 0.1 * mass * GRAVITY / 4.0
    normals, rho = face_normals(cone, edges, mu) if cone != "exact" else (None, mu)
    w = course.wall
    tilt_max = np.deg2rad(opt.max_tilt_deg)
    spacing = float(np.linalg.norm(goal[:2] - start[:2])) / N
    for k in range(N + 1):
        x = X[:, k]
        p, v, a = x[0:3], x[3:6], x[6:9]
        phi, th, phid, thd, phidd, thdd = x[9], x[10], x[11], x[12], x[13], x[14]
        R = tilt_rotation(phi, th, ca)
        _, wd = tilt_rates(phi, phid, thd, phidd, thdd, ca)
        wrench = ca.vertcat(R.T @ (mass * (a - np.array([0.0, 0.0, -GRAVITY]))), R.T @ (inertia * wd))
        eq("wrench", G @ F[:, k], wrench)
        for i in range(4):
            f = F[3 * i : 3 * i + 3, k]
            le("normal_force", fz_min, f[2])
            if cone == "exact":
                le("cone", f[0] ** 2 + f[1] ** 2, (util[k] * mu * f[2]) ** 2)
            else:
                le("cone", normals @ f[:2], util[k] * rho * f[2])
        le("cone", util[k], 1.0 - opt.safety)
        le("cone", 0, util[k])
        le("vertical_acc", -(1.0 - opt.safety) * GRAVITY, a[2])
        le("speed", ca.sumsqr(v[:2]), opt.max_speed**2)
        le("acceleration", ca.sumsqr(a), opt.max_acc**2)
        le("tilt", ca.vertcat(phi, th), tilt_max)
        le("tilt", -tilt_max, ca.vertcat(phi, th))
        le("reach", REACH_Z[0], p[2])
        le("reach", p[2], REACH_Z[1])
        if w is not None:
            lo, hi = w.y_range
            pad = side / 2.0 + clearance + spacing + 0.03
            ind = 1.0 / (1.0 + ca.exp(-(p[1] - (lo - pad)) / 0.005)) / (1.0 + ca.exp(-((hi + pad) - p[1]) / 0.005))
            top = p[2] + side / 2.0 * (1.0 + np.sqrt(2.0) * ca.sqrt(phi**2 + th**2 + 1e-8))
            le("lintel", top - (w.gap_height - clearance), 1.0 - ind)
            half_gap = w.gap_width / 2.0 - side / np.sqrt(2.0) - clearance
            le("gap", ca.fabs(p[0] - w.gap_center_x), half_gap + 1.0 - ind)

    cost = opt.w_time * T + opt.w_jerk * h * ca.sumsqr(U) + opt.w_margin * ca.sum2(util) / (N + 1)
    o.minimize(cost)

    # warm start: the paper planner's trajectory on the same grid, level tray, static force split
    tk = np.linspace(0.0, warm.duration, N + 1)
    P = np.array([np.concatenate(warm(ti)) for ti in tk])
    X0 = np.zeros((15, N + 1))
    X0[:9] = P.T
    if opt.duration:  # rescale the warm start to the fixed duration
        s = warm.duration / opt.duration
        X0[3:6] *= s
        X0[6:9] *= s**2
    Ginv = np.linalg.pinv(G)
    F0 = np.array([Ginv @ np.r_[mass * (X0[6:9, k] + [0.0, 0.0, GRAVITY]), 0.0, 0.0, 0.0] for k in range(N + 1)]).T
    o.set_initial(X, X0)
    o.set_initial(U, np.diff(X0[[6, 7, 8, 13, 14]], axis=1) / (T0 / N))
    o.set_initial(F, F0)
    o.set_initial(util, 0.5)
    if opt.duration:
        o.set_value(T, opt.duration)
    else:
        o.set_initial(T, T0)
    o.solver("ipopt", {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.max_iter": 3000, "ipopt.tol": 1e-8})
    try:
        sol = o.solve()
    except RuntimeError:
        stats = o.stats()
        worst = _worst_group(o, groups)
        raise PlanningError(
            f"planner 'ocp' failed: IPOPT status {stats.get('return_status', '?')!r} after {stats.get('iter_count', '?')} iterations;"
            f" the most violated constraint group is {worst[0]!r} (violation {worst[1]:.3g}). Try a longer planner.ocp_duration (0: free),"
            f" a smaller planner.ocp_safety, or a slower planner.speed."
        ) from None
    Xs, Us = np.asarray(sol.value(X)), np.asarray(sol.value(U)).reshape(5, N)
    Ts = float(sol.value(T)) if not opt.duration else opt.duration
    info = {
        "planning_time_s": time.perf_counter() - t_wall,
        "ipopt_status": o.stats()["return_status"],
        "iterations": int(o.stats()["iter_count"]),
        "duration_s": Ts,
        "forces": np.asarray(sol.value(F)).T.reshape(N + 1, 4, 3),
        "utilisation": np.asarray(sol.value(util)).ravel(),
        "mu": mu, "cone": cone, "edges": edges, "mass": mass, "side": side, "safety": opt.safety,
    }
    return OCPTrajectory(start_delay_s, Ts / N, Xs.T, Us.T, info)


def _worst_group(o: ca.Opti, groups: dict) -> tuple[str, float]:
    """The constraint group with the largest violation at IPOPT's last iterate."""
    worst = ("none", 0.0)
    for name, cons in groups.items():
        viol = 0.0
        for kind, expr in cons:
            val = np.atleast_1d(np.asarray(o.debug.value(expr), float))
            viol = max(viol, float(np.max(np.abs(val)) if kind == "eq" else max(0.0, np.max(val))))
        if viol > worst[1]:
            worst = (name, viol)
    return worst


def required_utilisation(traj: OCPTrajectory, t: float, mu: float, cone: str, edges: int) -> float:
    """Smallest cone utilisation u (1 = on the cone) with which four bottom-vertex forces can
    produce the wrench the object dynamics need at ``t`` (an LP, checked independently of the
    OCP's own force variables); inf when no forces with f_z >= 0 can."""
    from scipy.optimize import linprog

    info = traj.info
    p, v, a = traj(t)
    R, _, wd = traj.tilt(t)
    m, side = info["mass"], info["side"]
    wrench = np.r_[R.T @ (m * (a + [0.0, 0.0, GRAVITY])), R.T @ (m * side**2 / 6.0 * wd)]
    G = vertex_map(side)
    if cone == "exact":
        normals, rho = face_normals("inner", 32, mu)  # a 32-face inner pyramid: within 0.5 % of the cone
    else:
        normals, rho = face_normals(cone, edges, mu)
    # variables: 12 forces and u; minimise u s.t. G f = wrench, normals . f_t - u rho f_z <= 0 (bilinear
    # in u: bisection on u with an LP feasibility check)
    def feasible(u: float) -> bool:
        A = np.zeros((4 * len(normals), 12))
        for i in range(4):
            A[i * len(normals) : (i + 1) * len(normals), 3 * i : 3 * i + 2] = normals
            A[i * len(normals) : (i + 1) * len(normals), 3 * i + 2] = -u * rho
        bounds = [(None, None), (None, None), (0.0, None)] * 4
        res = linprog(np.zeros(12), A_ub=A, b_ub=np.zeros(A.shape[0]), A_eq=G, b_eq=wrench, bounds=bounds, method="highs")
        return res.status == 0

    lo, hi = 0.0, 1.0
    if not feasible(hi):
        return float("inf")
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi
