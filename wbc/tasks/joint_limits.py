"""Joint position and velocity limits as soft acceleration bounds."""

from __future__ import annotations

import casadi as ca

from .base import QPTerm


class JointLimits(QPTerm):
    """ddq_lo <= q_ddot + s <= ddq_hi with a free slack s penalised (weight ``w_slack``): one
    two-sided row per joint; s is zero inside the bounds and absorbs (at a cost) what must exceed them.

    From position over the horizon H: q + q_dot H + q_ddot H^2 / 2 inside [q_lo, q_hi]; from speed
    over H_v: |q_dot + q_ddot H_v| <= v_max. The bounds are the tighter of the two; the slack keeps
    the QP feasible near a limit at speed (a hard bound over 10 ms can be unreachable there).
    """

    name = "joint_limits"

    def __init__(self, limits, horizon: float = 0.01, velocity_horizon: float = 0.01, w_slack: float = 1e4) -> None:
        self.limits = limits
        self.H, self.Hv, self.w_slack = horizon, velocity_horizon, w_slack

    def build(self, qp, sym) -> None:
        nj = sym.nj
        q, qd = sym.p["q_j"], sym.p["v_j"]
        lo, hi, vmax = qp.param("q_lo", nj), qp.param("q_hi", nj), qp.param("v_max", nj)
        H, Hv = self.H, self.Hv
        qdd_hi = ca.fmin(2.0 * (hi - q - qd * H) / H**2, (vmax - qd) / Hv)
        qdd_lo = ca.fmax(2.0 * (lo - q - qd * H) / H**2, (-vmax - qd) / Hv)
        s = qp.var("s_q")
        qp.add_inequality(sym.v_dot[6:] + s, qdd_lo, qdd_hi)
        qp.add_cost(s, qp.param("w_joint_slack"))

    def setup(self, params) -> None:
        params["w_joint_slack"][:] = self.w_slack
        params["q_lo"][:] = self.limits.lower
        params["q_hi"][:] = self.limits.upper
        params["v_max"][:] = self.limits.velocity
