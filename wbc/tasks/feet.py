"""(10) stance feet and (14) swing feet, one fixed sparsity for every contact mode and no slack variable."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import QPTask


class FootContacts(QPTask):
    """One two-sided row per foot, J_i v_dot + J_dot_i v in [lo_i, hi_i], and a swing cost.

    Stance (s_i = 1) with the foot touching the ground in this tick's measurement: lo_i = hi_i = 0,
    the foot's acceleration vanishes (10) (the row is an equality of that tick); its reaction
    force, free inside its cone, has a minimum normal force (``f_min``) and a maximum (``f_max``,
    ramped around lift-off and touchdown by the scheduler).
    Stance with the foot touching nothing (it slid off a block's rim, or has not landed yet): (10)
    would hold its acceleration at zero and so keep whatever velocity it has, for as long as the
    stance lasts (a foot that slides off an edge flies on), and as an equality it can make the QP
    infeasible against the torque limits. Its row is free instead and a cost of the same weight as
    the swing's brakes its horizontal and upward velocity, a_i = -``kd_stance`` [v_x, v_y,
    max(v_z, 0)]: a foot still descending to the ground keeps descending.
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
        air = qp.param("airborne", sym.n_feet)  # 1: the foot touches nothing in this tick's measurement
        air3 = ca.vec(ca.repmat(air.T, 3, 1))
        held3 = stance3 * (1.0 - air3)
        v = t["v_feet"]
        brake = -qp.param("kd_stance") * ca.vec(ca.vertcat(v[0:2, :], ca.fmax(v[2, :], 0.0)))
        inf = ca.inf * ca.DM.ones(3 * sym.n_feet)
        lo = ca.if_else(held3 > 0.5, ca.DM.zeros(3 * sym.n_feet), -inf)
        hi = ca.if_else(held3 > 0.5, ca.DM.zeros(3 * sym.n_feet), inf)
        qp.add_inequality(acc, lo, hi)
        target = ca.if_else(stance3 > 0.5, brake, ca.vec(cmd))
        qp.add_cost(acc - target, qp.param("w_swing") * (1.0 - held3))
        # normal force bounds in stance on the foot's own force (a swinging foot's row is unbounded)
        st = sym.stance > 0.5
        f_min = ca.if_else(st, p["f_min"], -ca.inf * ca.DM.ones(sym.n_feet))
        f_max = ca.if_else(st, p["f_max"], ca.inf * ca.DM.ones(sym.n_feet))
        qp.add_inequality(sym.F_gr_raw[2, :].T, f_min, f_max)

    def setup(self, params) -> None:
        params["w_swing"][:] = self.w_swing
        params["kp_swing"][:] = self.kp
        params["kd_swing"][:] = self.kd
        params["kd_stance"][:] = self.kd_stance

    def update(self, ctx, params) -> None:
        np.logical_not(ctx.foot_contact, out=params["airborne"])
