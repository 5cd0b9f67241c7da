"""(7) CoM task: the total contact wrench about the whole-body CoM tracks F_com,ref."""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..symbolic import log_so3, quat_wxyz_to_matrix
from .base import GRAVITY, QPTask


class CentroidalWrench(QPTask):
    """f1 = || sum_i [f_i; r_i x f_i] - sum_j [R f_cj; r_cj x R f_cj] + W_obs - F_com,ref ||_Q1.

    r are positions relative to the CoM in {W}; the second sum is the object's reaction on the tray
    (the robot feels -F_c); W_obs the wrench of the observer's stance-foot estimates (J^T F_hat_st).
    F_com,ref = [m (a_ref + g z) + Kp e_p + Kd e_v ; I_c w_dot_ref + Kp_o dphi + Kd_o e_w], with the
    composite inertia I_c of the whole robot about its CoM (Pinocchio's ccrba) instead of the
    massless-limb model; e_p, e_v the CoM errors, dphi = log(R_ref R^T) the base orientation error.
    """

    name = "centroidal"

    def __init__(self, mass: float, kp, kd, weights) -> None:
        self.mass = mass
        self.kp = np.broadcast_to(np.asarray(kp, float), (6,)).copy()
        self.kd = np.broadcast_to(np.asarray(kd, float), (6,)).copy()
        self.weights = np.broadcast_to(np.asarray(weights, float), (6,)).copy()

    def build(self, qp, sym) -> None:
        t, p = sym.t, sym.p
        com = t["com"]
        R = t["R_obj"]
        wrench = ca.SX.zeros(6)
        for i in range(sym.n_feet):
            f = sym.F_gr[:, i]
            wrench += ca.vertcat(f, ca.cross(t["p_feet"][:, i] - com, f))
            fe = sym.stance[i] * sym.F_ext[:, i]
            wrench += ca.vertcat(fe, ca.cross(t["p_feet"][:, i] - com, fe))
        for j in range(sym.n_tray):
            f = -ca.mtimes(R, sym.F_c[:, j])
            wrench += ca.vertcat(f, ca.cross(sym.tray_points[j] - com, f))
        kp, kd = qp.param("kp_com", 6), qp.param("kd_com", 6)
        ref = p["com_ref"]
        lin = self.mass * (ref[:, 2] + ca.DM([0.0, 0.0, GRAVITY])) + kp[:3] * (ref[:, 0] - com) + kd[:3] * (ref[:, 1] - t["vcom"])
        dphi = log_so3(ca.mtimes(quat_wxyz_to_matrix(p["base_quat_ref"]), t["R_base"].T))
        w_ref = p["base_w_ref"]
        ang = ca.mtimes(t["I_com"], w_ref[:, 1]) + kp[3:] * dphi + kd[3:] * (w_ref[:, 0] - t["omega_base"])
        self.F_ref = ca.vertcat(lin, ang)
        qp.add_cost(wrench - self.F_ref, qp.param("Q_com", 6))

    def setup(self, params) -> None:
        params["Q_com"][:] = self.weights
        params["kp_com"][:] = self.kp
        params["kd_com"][:] = self.kd
