"""(10) stance feet and (14) swing feet, one fixed sparsity for every contact mode and no slack variable."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import QPTask


class FootContacts(QPTask):
    """One two-sided row per foot, J_i v_dot + J_dot_i v in [lo_i, hi_i], and a swing cost.

    Stance (s_i = 1): lo_i = hi_i = -k_i J_i v, (10) with a damping of the foot's velocity (the row is
    an equality of that tick): k_i = 0 while the foot touches the ground (there it is (10) as
    written) and ``kd_stance`` while the schedule says stance but the simulator reports no contact
    (a foot that has not reached the ground yet, or has lost it): (10) alone would let such a foot
    keep its velocity for as long as the stance lasts, and fly away. Only its horizontal and upward
    velocity is braked: a foot still descending to the ground keeps descending. Its reaction force, free inside its cone, has a minimum normal force
    (``f_min``) and a maximum (``f_max``, ramped around lift-off and touchdown by the scheduler).
    Swing (s_i = 0): the row's bounds are infinite and the softened (14) is a cost,
    (1 - s_i) w ||J_i v_dot + J_dot_i v - a_i||^2 with the commanded acceleration
    a_i = x_ddot_d + K_d (x_dot_d - x_dot) + K_p (x_d - x) - J_sw M_c^-1 P J_sw' F_hat_sw: the same
    optimum as (14) with a slack gamma_i penalised by w, without the slack. The foot's force is kept
    out of the dynamics by s_i (see :class:`~wbc.tasks.base.Symbols`). A contact change moves only
    bounds, weights and parameters.
    """

    name = "feet"

    def __init__(self, kp: float, kd: float, w_swing: float, kd_stance: float = 0.0) -> None:
        self.kp, self.kd, self.w_swing, self.kd_stance = kp, kd, w_swing, kd_stance

    def build(self, qp, sym) -> None:
        t, p = sym.t, sym.p
        kp, kd = qp.param("kp_swing"), qp.param("kd_swing")
        cmd = p["foot_acc_ref"] + kd * (p["foot_vel_ref"] - t["v_feet"]) + kp * (p["foot_pos_ref"] - t["p_feet"]) - sym.obs_swing
        acc = ca.mtimes(sym.J_feet, sym.v_dot) + t["drift_feet"]
        stance3 = ca.vec(ca.repmat(sym.stance.T, 3, 1))  # per row: the foot's stance flag
        inf = ca.inf * ca.DM.ones(3 * sym.n_feet)
        kd_held = ca.vec(ca.repmat(qp.param("kd_stance", sym.n_feet).T, 3, 1))
        v = t["v_feet"]
        held = -kd_held * ca.vec(ca.vertcat(v[0:2, :], ca.fmax(v[2, :], 0.0)))  # a descending foot keeps descending
        lo = ca.if_else(stance3 > 0.5, held, -inf)
        hi = ca.if_else(stance3 > 0.5, held, inf)
        qp.add_inequality(acc, lo, hi)
        qp.add_cost(acc - ca.vec(cmd), qp.param("w_swing") * (1.0 - stance3))
        # normal force bounds in stance on the foot's own force (a swinging foot's row is unbounded)
        st = sym.stance > 0.5
        f_min = ca.if_else(st, p["f_min"], -ca.inf * ca.DM.ones(sym.n_feet))
        f_max = ca.if_else(st, p["f_max"], ca.inf * ca.DM.ones(sym.n_feet))
        qp.add_inequality(sym.F_gr_raw[2, :].T, f_min, f_max)

    def setup(self, params) -> None:
        params["w_swing"][:] = self.w_swing
        params["kp_swing"][:] = self.kp
        params["kd_swing"][:] = self.kd

    def update(self, ctx, params) -> None:
        np.multiply(self.kd_stance, ~ctx.foot_contact, out=params["kd_stance"])
