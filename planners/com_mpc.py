"""A model-predictive CoM planner: the robot and the object as two point masses over a short horizon.

The model (a linear inverted pendulum with a known second mass, the "cart-table" form):

- The robot's CoM c moves in the horizontal plane at the height h above the ground that the
  walking planner's CoM reference gives (its vertical acceleration is neglected); its horizontal
  acceleration a is piecewise constant over the knots of length ``dt``, so c and v follow exactly.
- The object is a point mass m_o on the planned object trajectory (position, acceleration known):
  the tray's force on it, m_o (a_o + g), enters as a known load.
- The ground forces of the stance feet are parallel, f_i = lambda_i F with sum lambda_i = 1 and
  lambda_i = 0 for a foot in the air, F the total ground force. Their moment balance about the CoMs
  is the zero-moment-point condition, linear in (c, a) for the known object terms::

      zmp = [M g c - M h a + m_o (g + a_oz) p_o - m_o h_o a_o] / (M g + m_o (g + a_oz))
          = sum_i lambda_i p_i   (held by a heavy penalty rather than as an equality, so that a
                                  push the support cannot absorb still gives a plan)

  with p_i the stance feet (horizontal) and h_o the object's height above the ground.
- F in the ground's friction cone (an inner pyramid of ``cone_edges`` faces, coefficient
  ``mu``): since every foot's force is parallel to F, each foot's force is then in its cone.

The contact sequence over the horizon comes from the trot scheduler (its nominal timing from this
tick's phase), the footholds of the feet that land within it from the walking planner's rule.
Decision variables per knot: a (2), lambda (4). The cost tracks the walking
planner's CoM reference (position, velocity, acceleration) and keeps the ZMP near the centre of the
support (lambda near the equal split). One QP of 6 N variables, built once as a CasADi ``qpsol``
(DAQP through CasADi's conic interface), re-solved at ``rate_hz`` from the measured CoM state.

This is the centroidal planner of the locomotion issue; the paper's own CoM reference is the
object's reference plus a constant offset ("+*", paper IV-B), which the walking planner keeps as
the default.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from robots.errors import ParameterError

GRAVITY = 9.81


def two_mass_zmp(M: float, m_o: float, c, a, h, obj_xy, obj_h, obj_acc_xy, obj_acc_z):
    """The horizontal ZMP of the robot's CoM ``c`` (height ``h`` above the ground, horizontal
    acceleration ``a``) and the object at ``obj_xy`` (height ``obj_h``, acceleration ``obj_acc_xy``,
    ``obj_acc_z``); plain arithmetic, so it takes CasADi expressions (the QP) and NumPy arrays
    (the check of a plan) alike."""
    gz_o = GRAVITY + obj_acc_z
    return (M * GRAVITY * c - M * h * a + m_o * gz_o * obj_xy - m_o * obj_h * obj_acc_xy) / (M * GRAVITY + m_o * gz_o)


@dataclass
class ComMPCOptions:
    rate_hz: float = 50.0
    """How often the plan is re-solved from the measured CoM state (Hz)."""
    knots: int = 12
    horizon_s: float = 0.48
    """Length of the horizon (s); the knots are ``horizon_s / knots`` apart."""
    ground_friction: float = 0.3
    """The planner's ground friction coefficient (the controller's default: the slipperiest block has 0.4)."""
    cone_edges: int = 4
    w_pos: float = 100.0
    w_vel: float = 10.0
    w_acc: float = 0.1
    w_centre: float = 0.01
    """Weight of lambda's distance from the equal split (the ZMP's margin inside the support)."""
    w_zmp: float = 1e5
    """Weight of the ZMP's distance from the support (m^-2): large, so that the plan leaves the
    support only when nothing else is feasible (after a push), instead of having no solution."""

    def validate(self) -> "ComMPCOptions":
        for key in ("rate_hz", "horizon_s", "ground_friction", "w_pos", "w_vel", "w_acc", "w_centre", "w_zmp"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"planner.mpc_{key}", v, "a finite number > 0")
        if not (isinstance(self.knots, int) and 2 <= self.knots <= 200):
            raise ParameterError("planner.mpc_knots", self.knots, "an integer in [2, 200]")
        if not (isinstance(self.cone_edges, int) and 3 <= self.cone_edges <= 32):
            raise ParameterError("planner.mpc_cone_edges", self.cone_edges, "an integer in [3, 32]")
        return self

    @property
    def dt(self) -> float:
        return self.horizon_s / self.knots


class ComMPC:
    """The horizon QP, built once; :meth:`solve` re-solves it and returns the planned CoM motion.

    Parameters of a solve (N = ``knots``): the CoM's position and velocity now (2 each); per knot the
    CoM reference (position, velocity, acceleration, N x 2 each), the CoM height above the ground
    (N), the object's horizontal position and height above the ground and its acceleration (N x 4:
    x, y, h_o, and N x 3), the feet's horizontal positions (N x 4 x 2) and which feet stand (N x 4).
    """

    def __init__(self, robot_mass: float, object_mass: float, options: ComMPCOptions | None = None) -> None:
        self.opt = o = (options or ComMPCOptions()).validate()
        self.M, self.m_o = float(robot_mass), float(object_mass)
        N, dt = o.knots, o.dt
        a = ca.SX.sym("a", N, 2)
        lam = ca.SX.sym("lam", N, 4)
        c0, v0 = ca.SX.sym("c0", 2), ca.SX.sym("v0", 2)
        c_ref, v_ref, a_ref = ca.SX.sym("c_ref", N, 2), ca.SX.sym("v_ref", N, 2), ca.SX.sym("a_ref", N, 2)
        h = ca.SX.sym("h", N)
        obj = ca.SX.sym("obj", N, 3)     # x, y, height above ground
        obj_acc = ca.SX.sym("obj_acc", N, 3)
        feet = ca.SX.sym("feet", N, 8)   # x0 y0 x1 y1 ... per knot
        lam_nom = ca.SX.sym("lam_nom", N, 4)
        M, m_o, g = self.M, self.m_o, GRAVITY
        mu = o.ground_friction * np.cos(np.pi / o.cone_edges)
        normals = [(np.cos((2 * j + 1) * np.pi / o.cone_edges), np.sin((2 * j + 1) * np.pi / o.cone_edges))
                   for j in range(o.cone_edges)]
        c, v = c0.T, v0.T
        cost = 0
        cons = []
        for k in range(N):
            ak = a[k, :]
            zmp = two_mass_zmp(M, m_o, c, ak, h[k], obj[k, 0:2], obj[k, 2], obj_acc[k, 0:2], obj_acc[k, 2])
            support = ca.horzcat(ca.dot(lam[k, :], feet[k, 0::2]), ca.dot(lam[k, :], feet[k, 1::2]))
            cons.append(ca.sum2(lam[k, :]))
            F = M * ak + m_o * obj_acc[k, 0:2]
            Fz = M * g + m_o * (g + obj_acc[k, 2])
            cons += [n[0] * F[0] + n[1] * F[1] - mu * Fz for n in normals]
            cost += o.w_acc * ca.sumsqr(ak - a_ref[k, :]) + o.w_zmp * ca.sumsqr(zmp - support)
            cost += o.w_centre * ca.sumsqr(lam[k, :] - lam_nom[k, :])
            c = c + dt * v + 0.5 * dt**2 * ak
            v = v + dt * ak
            cost += o.w_pos * ca.sumsqr(c - c_ref[k, :]) + o.w_vel * ca.sumsqr(v - v_ref[k, :])
        x = ca.vertcat(ca.vec(a), ca.vec(lam))
        p = ca.vertcat(c0, v0, ca.vec(c_ref), ca.vec(v_ref), ca.vec(a_ref), h, ca.vec(obj), ca.vec(obj_acc),
                       ca.vec(feet), ca.vec(lam_nom))
        gexpr = ca.vertcat(*cons)
        self._solver = ca.qpsol("com_mpc", "daqp", {"x": x, "p": p, "f": cost, "g": gexpr},
                                {"error_on_fail": False, "print_time": False})
        self._lbg = np.tile(np.r_[1.0, np.full(o.cone_edges, -np.inf)], N)
        self._ubg = np.tile(np.r_[1.0, np.zeros(o.cone_edges)], N)
        n_a, n_l = 2 * N, 4 * N
        self._lbx = np.r_[np.full(n_a, -np.inf), np.zeros(n_l)]
        self._ubx = np.r_[np.full(n_a, np.inf), np.ones(n_l)]
        self._n_a, self._n_l = n_a, n_l
        self._x0 = np.zeros(x.shape[0])
        k, j = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
        self._time = np.arange(N) * dt  # knot k starts at k dt: c_k = c_0 + k dt v_0 + sum_j<k dt^2 (k - j - 1/2) a_j
        self._vel_map = np.where(j < k, dt, 0.0)
        self._pos_map = np.where(j < k, dt**2 * (k - j - 0.5), 0.0)
        self.solve_times: list[float] = []
        self.zmp_gap_max = 0.0
        """The largest distance (m) of a planned ZMP from its support point of any solve so far: how
        far a plan had to leave the support."""
        self.failures = 0

    def solve(self, c0: np.ndarray, v0: np.ndarray, c_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
              h: np.ndarray, obj: np.ndarray, obj_acc: np.ndarray, feet: np.ndarray, stance: np.ndarray):
        """Solve the horizon; returns (C, V, A): the planned CoM position and velocity at the start of
        each knot (N x 2 each) and its acceleration over the knot (N x 2). ``feet`` is N x 4 x 2,
        ``stance`` N x 4 (bool), ``obj`` N x 3 (x, y, height above ground)."""
        N = self.opt.knots
        t0 = time.perf_counter()
        stance = np.asarray(stance, bool)
        n_st = stance.sum(axis=1, keepdims=True)
        lam_nom = np.where(n_st > 0, stance / np.maximum(n_st, 1), 0.25)
        p = np.concatenate([c0, v0, c_ref.ravel("F"), v_ref.ravel("F"), a_ref.ravel("F"), h, obj.ravel("F"),
                            obj_acc.ravel("F"), feet.reshape(N, 8).ravel("F"), lam_nom.ravel("F")])
        ubx = self._ubx.copy()
        ubx[self._n_a:self._n_a + self._n_l] = np.where(n_st > 0, stance, 1.0).ravel("F")  # no foot down: free
        sol = self._solver(x0=self._x0, p=p, lbx=self._lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg)
        self.solve_times.append(time.perf_counter() - t0)
        x = np.asarray(sol["x"]).ravel()
        if not self._solver.stats()["success"] or not np.all(np.isfinite(x)):
            self.failures += 1
            return None
        self._x0 = x
        A = x[:self._n_a].reshape(N, 2, order="F")
        V = v0 + self._vel_map @ A
        C = c0 + self._time[:, None] * v0 + self._pos_map @ A
        lam = x[self._n_a:].reshape(N, 4, order="F")
        support = np.einsum("ki,kij->kj", lam, feet)
        zmp = two_mass_zmp(self.M, self.m_o, C, A, h[:, None], obj[:, :2], obj[:, 2:3], obj_acc[:, :2], obj_acc[:, 2:3])
        self.zmp_gap_max = max(self.zmp_gap_max, float(np.linalg.norm(zmp - support, axis=1).max()))
        return C, V, A

    def stats(self) -> dict:
        return mpc_stats(self.solve_times, self.failures, self.zmp_gap_max)


def mpc_stats(solve_times: list[float], failures: int, zmp_gap_max: float) -> dict:
    """Solve time per call (s: median, 95th percentile, max), calls, failures, the largest ZMP gap."""
    ts = np.asarray(solve_times)
    if ts.size == 0:
        return {"mpc_calls": 0}
    return {"mpc_calls": int(ts.size), "mpc_solve_median_s": float(np.median(ts)),
            "mpc_solve_p95_s": float(np.percentile(ts, 95)), "mpc_solve_max_s": float(ts.max()),
            "mpc_failures": failures, "mpc_zmp_gap_max_m": zmp_gap_max}
