"""(10) stance feet and (14) swing feet with one fixed sparsity for every contact mode."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import QPTerm


class FootContacts(QPTerm):
    """J_i v_dot + J_dot_i v - gamma_i = a_i for every foot i.

    Stance: a_i = 0 and gamma_i in [0, 0] (10); its reaction force is free inside its cone with a
    minimum normal force. Swing: a_i is the commanded acceleration of (14),
    x_ddot_d + K_d (x_dot_d - x_dot) + K_p (x_d - x) - J_sw M_c^-1 P J_sw^T F_hat_sw, gamma_i is
    free and penalised with weight ``w_slack`` (the softened (14)), and the foot's force is bounded
    to [0, 0]. Contact changes only move bounds and parameters, so one compiled function serves
    every mode and warm starts carry over.
    """

    name = "feet"

    def __init__(self, kp: float, kd: float, w_slack: float, exact_cone: bool) -> None:
        self.kp, self.kd, self.w_slack = kp, kd, w_slack
        self.exact_cone = exact_cone

    def build(self, qp, sym) -> None:
        p = sym.p
        kp, kd = qp.param("kp_swing"), qp.param("kd_swing")
        cmd = p["foot_acc_ref"] + kd * (p["foot_vel_ref"] - p["v_feet"]) + kp * (p["foot_pos_ref"] - p["p_feet"]) - p["obs_swing"]
        a, gamma_lo, gamma_hi, lam_lo, lam_hi = [], [], [], [], []
        cols = qp.layout.cols
        free_lo = -np.inf if self.exact_cone else 0.0
        for i in range(sym.n_feet):
            st = sym.stance[i] > 0.5
            a.append(ca.if_else(st, ca.DM.zeros(3), cmd[:, i]))
            gamma_lo.append(ca.if_else(st, ca.DM.zeros(3), -ca.inf * ca.DM.ones(3)))
            gamma_hi.append(ca.if_else(st, ca.DM.zeros(3), ca.inf * ca.DM.ones(3)))
            lam_lo.append(ca.if_else(st, free_lo * ca.DM.ones(cols), ca.DM.zeros(cols)))
            lam_hi.append(ca.if_else(st, ca.inf * ca.DM.ones(cols), ca.DM.zeros(cols)))
        gamma = qp.var("gamma")
        qp.add_equality(ca.mtimes(p["J_feet"], sym.v_dot) + p["drift_feet"] - gamma - ca.vertcat(*a))
        qp.set_bounds("gamma", ca.vertcat(*gamma_lo), ca.vertcat(*gamma_hi))
        qp.add_cost(gamma, qp.param("w_swing"))
        qp.set_bounds("lambda_gr", ca.vertcat(*lam_lo), ca.vertcat(*lam_hi))
        # minimum normal force in stance; no row for a swinging foot (its force is fixed to zero, and
        # a redundant 0 >= 0 row is degenerate for dual active-set solvers)
        f_min = ca.vertcat(*[ca.if_else(sym.stance[i] > 0.5, p["f_min"][i], -ca.inf) for i in range(sym.n_feet)])
        f_max = ca.vertcat(*[ca.if_else(sym.stance[i] > 0.5, p["f_max"][i], ca.inf) for i in range(sym.n_feet)])
        qp.add_inequality(sym.F_gr[2, :].T, f_min, f_max)

    def setup(self, params) -> None:
        params["w_swing"][:] = self.w_slack
        params["kp_swing"][:] = self.kp
        params["kd_swing"][:] = self.kd
