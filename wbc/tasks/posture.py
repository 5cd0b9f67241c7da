"""A joint posture task: an example of a user term added without editing the package."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import QPTask


class PostureTask(QPTask):
    """|| q_ddot_sel - (kp (q_ref - q) - kd q_dot) ||^2_w on the selected joints (indices into q[7:])."""

    name = "posture"

    def __init__(self, q_ref, joints, weight: float = 1.0, kp: float = 100.0, kd: float = 20.0) -> None:
        self.q_ref = np.asarray(q_ref, float)
        self.joints = [int(j) for j in joints]
        self.weight, self.kp, self.kd = weight, kp, kd

    def build(self, qp, sym) -> None:
        q = ca.vertcat(*[sym.t["q_j"][j] for j in self.joints])
        qd = ca.vertcat(*[sym.t["v_j"][j] for j in self.joints])
        qdd = ca.vertcat(*[sym.v_dot[6 + j] for j in self.joints])
        target = self.kp * (qp.param("posture_ref", len(self.joints)) - q) - self.kd * qd
        qp.add_cost(qdd - target, self.weight)

    def setup(self, params) -> None:
        params["posture_ref"][:] = self.q_ref
