"""Base class of the QP's pieces and the symbolic quantities they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from ..params import Params
    from ..qp_builder import QPBuilder
    from ..references import ContactState, References
    from ..robot_terms import RobotTerms

GRAVITY = 9.81


@dataclass
class TickContext:
    """Per-tick data for terms whose update needs more than the shared parameter blocks."""

    q: np.ndarray
    v: np.ndarray
    terms: "RobotTerms"
    refs: "References"
    contact: "ContactState"


class QPTerm(ABC):
    """One cost or constraint of the whole-body QP.

    ``build`` declares parameters and adds CasADi expressions of zeta (once, before compilation);
    ``setup`` fills the parameters that stay constant during a run (once; optional);
    ``update`` fills this term's parameters from the tick's data (every tick; optional).
    """

    name: str = "term"

    @abstractmethod
    def build(self, qp: "QPBuilder", sym: "Symbols") -> None: ...

    def setup(self, params: "Params") -> None:  # noqa: B027 - optional hook
        return None

    def update(self, ctx: TickContext, params: "Params") -> None:  # noqa: B027 - optional hook
        return None


class Symbols:
    """Shared symbolic quantities, built once from the parameter blocks every tick fills.

    Robot terms (:data:`wbc.robot_terms.TERM_BLOCKS`), references (:data:`REFERENCE_BLOCKS`) and
    the contact mode are parameters; from them:

    - ``F_gr`` (3 x n_feet): ground reaction forces in {W}, F_hat_gr Lambda_gr per foot;
    - ``F_c`` (3 x 4): tray-on-object contact forces in the tray/object frame, F_hat_c Lambda_b;
    - ``F_b`` (6): the body wrench G F_c on the object at its CoM in {B} (2);
    - ``tau_contacts`` (nv): J_st^T F_gr - J_c^T F_c, the generalized contact force on the robot
      (the robot feels -F_c at the tray points, so J_c^T F_c = J_obj^T G F_c);
    - ``a_obj`` (6): J_obj v_dot + J_dot_obj v, the spatial acceleration of {B} (LOCAL);
    - ``dynamics`` (nv): M v_dot + h - J_st^T F_gr + J_c^T F_c, zero on the base rows (9) and the
      joint torques on the others (13).
    """

    def __init__(self, qp: "QPBuilder", nv: int, n_feet: int = 4, n_tray: int = 4) -> None:
        from ..robot_terms import TERM_BLOCKS
        from ..symbolic import symmetric_from_upper

        cols = qp.layout.cols
        self.nv, self.nj, self.n_feet, self.n_tray = nv, nv - 6, n_feet, n_tray
        sizes = {"nv": nv, "nj": nv - 6}
        self.p = {}
        for name, (r, c) in TERM_BLOCKS.items():
            self.p[name] = qp.param(name, sizes.get(r, r), sizes.get(c, c))
        for name, (r, c) in REFERENCE_BLOCKS.items():
            self.p[name] = qp.param(name, sizes.get(r, r), sizes.get(c, c))
        self.v_dot = qp.var("v_dot")
        self.M = symmetric_from_upper(self.p["M"])
        self.edges_gr = qp.param("edges_gr", 3, cols)
        self.edges_b = qp.param("edges_b", 3, cols)
        self.half_side = qp.param("half_side")
        self.stance = self.p["stance"]
        lam_gr = ca.reshape(qp.var("lambda_gr"), cols, n_feet)
        lam_b = ca.reshape(qp.var("lambda_b"), cols, n_tray)
        self.F_gr = ca.mtimes(self.edges_gr, lam_gr)
        self.F_c = ca.mtimes(self.edges_b, lam_b)
        s = self.half_side
        self.vertices = [ca.vertcat(sx * s, sy * s, -s) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        self.F_b = ca.vertcat(
            ca.sum2(self.F_c), sum(ca.cross(self.vertices[i], self.F_c[:, i]) for i in range(n_tray))
        )
        J_feet, J_obj = self.p["J_feet"], self.p["J_obj"]
        self.tau_contacts = ca.mtimes(J_feet.T, ca.vec(self.F_gr)) - ca.mtimes(J_obj.T, self.F_b)
        self.a_obj = ca.mtimes(J_obj, self.v_dot) + self.p["drift_obj"]
        self.dynamics = ca.mtimes(self.M, self.v_dot) + self.p["h"] - self.tau_contacts
        # observer: estimated forces at the feet, least squares on J_feet^T F_hat = r (4 x 3 -> 3 x 4)
        JJt = ca.mtimes(J_feet, J_feet.T) + 1e-9 * ca.SX.eye(3 * n_feet)
        self.F_ext = ca.reshape(ca.solve(JJt, ca.mtimes(J_feet, self.p["r_obs"])), 3, n_feet)
        R_obj, p_obj = self.p["R_obj"], self.p["p_obj"]
        self.tray_points = [p_obj + ca.mtimes(R_obj, vtx) for vtx in self.vertices]


REFERENCE_BLOCKS = {
    "com_ref": (3, 3),  # columns: position, velocity, acceleration ({W})
    "base_quat_ref": (4, 1),  # wxyz
    "base_w_ref": (3, 2),  # angular velocity, angular acceleration ({W})
    "obj_ref": (3, 3),  # object {B}: position, velocity, acceleration ({W})
    "obj_quat_ref": (4, 1),
    "obj_w_ref": (3, 2),
    "foot_pos_ref": (3, 4),
    "foot_vel_ref": (3, 4),
    "foot_acc_ref": (3, 4),
    "stance": (4, 1),  # 1 in stance, 0 in swing
    "f_min": (4, 1),  # minimum normal force of each stance foot (N)
    "f_max": (4, 1),  # maximum normal force of each stance foot (N, may be inf)
    "r_obs": ("nv", 1),  # the observer's generalized residual (zeros when off)
    "obs_swing": (3, 4),  # the observer term of (14) per swing foot
}
"""Per-tick parameter blocks written from :class:`~wbc.references.References` and the observer."""
