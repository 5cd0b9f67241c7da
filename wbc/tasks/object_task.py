"""The object task in three forms: ``consistent`` (default), ``paper`` ((8) + (11)) and ``paper_literal``.

Object dynamics (1) in {B}: F_b = M_b a + C_b V + N_b with a the spatial acceleration of {B}
(LOCAL), M_b = diag(m I3, I_b), C_b V = [m w x v; w x I_b w], N_b = [-m R^T g; 0], and
F_b = G F_c (2) from the four vertex forces.

- ``paper``: (11) J_B v_dot + J_dot_B v = y as a hard equality, with y the PD-corrected desired
  acceleration y = V_dot_ref + K_d E_dot + K_p E (the paper calls the right-hand side of (11) "the
  desired object acceleration"), and (8) || G F_c - F_b,ref ||_Q2 in the cost, F_b,ref = M_b y +
  C_b V + N_b. The QP's tray forces F_c are decision variables tied to the motion only through the
  cost: Lambda_b >= 0 then bounds forces that need not be exactly the ones that act.
- ``paper_literal``: as ``paper`` but (11) imposes the reference's feed-forward acceleration
  V_dot_ref alone, and y enters only (8). Nothing feeds the tray's pose error back into its motion,
  so the tray drifts from its reference (on the default course the object is lost after ~3 s): kept
  as a documented variant, not as a controller to use.
- ``consistent``: the object rides on the tray, so its contact wrench is what its motion needs:
  G F_c = M_b (J_B v_dot + J_dot_B v) + C_b V + N_b is a hard equality, and the tracking moves into
  the cost as || J_B v_dot + J_dot_B v - y ||_Q2 (the softened (11), with feedback
  y = V_dot_ref + K_d E_dot + K_p E). Then Lambda_b >= 0 bounds the forces that really act and
  non-sliding is a hard property of the commanded tray motion. The weights act on accelerations
  here (``q_object_acc``) and on wrenches in the paper form (``q_object``).

The object's state is that of the tray-attached frame {B} (assumption A2: the object's pose on
the tray is known and, while it does not slide, fixed); errors E_b use the world-frame PD rotated
into {B}, which equals the paper's body-frame errors for isotropic gains.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..symbolic import log_so3, quat_wxyz_to_matrix
from .base import GRAVITY, QPTask

OBJECT_TASKS = ("consistent", "paper", "paper_literal")


class ObjectTask(QPTask):
    name = "object"

    def __init__(self, form: str, mass: float, inertia: float, kp, kd, weights) -> None:
        self.form = form
        self.Mdiag = np.array([mass] * 3 + [inertia] * 3)
        self.kp = np.broadcast_to(np.asarray(kp, float), (6,)).copy()
        self.kd = np.broadcast_to(np.asarray(kd, float), (6,)).copy()
        self.weights = np.broadcast_to(np.asarray(weights, float), (6,)).copy()

    def build(self, qp, sym) -> None:
        t, p = sym.t, sym.p
        Mdiag, Q = qp.param("obj_Mdiag", 6), qp.param("Q_obj", 6)
        kp, kd = qp.param("kp_obj", 6), qp.param("kd_obj", 6)
        R, V = t["R_obj"], t["V_obj"]
        v_loc, w_loc = V[:3], V[3:]
        m, I = Mdiag[0], Mdiag[3:]
        bias = ca.vertcat(
            m * (ca.cross(w_loc, v_loc) + ca.mtimes(R.T, ca.DM([0.0, 0.0, GRAVITY]))),
            ca.cross(w_loc, I * w_loc),
        )
        ref, wref = p["obj_ref"], p["obj_w_ref"]
        v_w, w_w = ca.mtimes(R, v_loc), ca.mtimes(R, w_loc)
        dphi = log_so3(ca.mtimes(quat_wxyz_to_matrix(p["obj_quat_ref"]), R.T))
        acc_w = ref[:, 2] + kd[:3] * (ref[:, 1] - v_w) + kp[:3] * (ref[:, 0] - t["p_obj"])
        alpha_w = wref[:, 1] + kd[3:] * (wref[:, 0] - w_w) + kp[3:] * dphi
        # desired spatial acceleration of {B} (LOCAL): classical minus the w x v term
        y = ca.vertcat(ca.mtimes(R.T, acc_w) - ca.cross(w_loc, v_loc), ca.mtimes(R.T, alpha_w))
        if self.form == "consistent":
            qp.add_equality(sym.F_b - (Mdiag * sym.a_obj + bias))
            qp.add_cost(sym.a_obj - y, Q)
        else:
            if self.form == "paper":
                qp.add_equality(sym.a_obj - y)
            else:
                a_ref = ca.vertcat(ca.mtimes(R.T, ref[:, 2]) - ca.cross(w_loc, v_loc), ca.mtimes(R.T, wref[:, 1]))
                qp.add_equality(sym.a_obj - a_ref)
            qp.add_cost(sym.F_b - (Mdiag * y + bias), Q)

    def setup(self, params) -> None:
        params["obj_Mdiag"][:] = self.Mdiag
        params["Q_obj"][:] = self.weights
        params["kp_obj"][:] = self.kp
        params["kd_obj"][:] = self.kd
