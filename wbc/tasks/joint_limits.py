"""Joint position and velocity limits as bounds on the joint accelerations that are always feasible."""

from __future__ import annotations

import casadi as ca

from .base import QPTask


class JointLimitBounds(QPTask):
    """q_ddot_lo <= q_ddot <= q_ddot_hi, simple bounds on the joint accelerations (no slack variable).

    From the position over the horizon H: q + q_dot H + q_ddot H^2 / 2 inside [q_lo, q_hi]; from the
    speed: |q_dot + q_ddot H| <= v_max; and so that braking stays possible: the joint can still stop
    before its limit decelerating at ``a_brake``, q_dot + q_ddot H <= sqrt(2 a_brake (q_hi - q)) (and
    the mirror image). The upper bound is the tightest of these but never below -a_brake, the lower
    one never above a_brake, and lower <= upper: whatever the state, the bounds admit a braking
    acceleration of at most ``a_brake``, so they never make the QP infeasible by themselves.

    The bounds hold for the arm and for the legs whose foot swings. A stance leg's joints move with
    the base (its foot is held by (10)), so bounds on them would compete with the contact and the
    torque limits (a knee thrown past its speed limit by a touchdown could not be braked without
    moving the base): they are lifted in stance, by the mode parameter, in one fixed sparsity.
    """

    name = "joint_limits"

    def __init__(self, limits, leg_of_joint, horizon: float = 0.01, a_brake: float = 100.0) -> None:
        self.limits = limits
        self.leg_of_joint = list(leg_of_joint)
        self.H, self.a_brake = horizon, a_brake

    def build(self, qp, sym) -> None:
        nj = sym.nj
        q, qd = sym.t["q_j"], sym.t["v_j"]
        lo, hi, vmax = qp.param("q_lo", nj), qp.param("q_hi", nj), qp.param("v_max", nj)
        a = qp.param("a_brake")
        H = self.H
        stop_hi = ca.sqrt(2.0 * a * ca.fmax(hi - q, 0.0))
        stop_lo = ca.sqrt(2.0 * a * ca.fmax(q - lo, 0.0))
        up = ca.fmin(ca.fmin(2.0 * (hi - q - qd * H) / H**2, (vmax - qd) / H), (stop_hi - qd) / H)
        down = ca.fmax(ca.fmax(2.0 * (lo - q - qd * H) / H**2, (-vmax - qd) / H), (-stop_lo - qd) / H)
        up = ca.fmax(up, -a)
        down = ca.fmin(down, a)
        down = ca.fmin(down, up)
        held = ca.vertcat(*[sym.stance[leg] if leg >= 0 else 0.0 for leg in self.leg_of_joint]) > 0.5
        up = ca.if_else(held, ca.inf * ca.DM.ones(nj), up)
        down = ca.if_else(held, -ca.inf * ca.DM.ones(nj), down)
        qp.set_bounds("v_dot", ca.vertcat(-ca.inf * ca.DM.ones(6), down), ca.vertcat(ca.inf * ca.DM.ones(6), up))

    def setup(self, params) -> None:
        params["q_lo"][:] = self.limits.lower
        params["q_hi"][:] = self.limits.upper
        params["v_max"][:] = self.limits.velocity
        params["a_brake"][:] = self.a_brake
