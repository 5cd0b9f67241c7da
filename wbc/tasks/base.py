"""Base class of the QP's pieces and the symbolic quantities they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from robots import OBJECT_FRAME
from robots.object import VERTEX_SIGNS

from ..references import CONTACT_BLOCKS, REFERENCE_BLOCKS
from ..symbolic import symmetric_from_upper

if TYPE_CHECKING:  # pragma: no cover
    from ..params import Params
    from ..qp_builder import QPBuilder
    from ..references import ContactState, References
    from ..robot_terms import TermVector

GRAVITY = 9.81


@dataclass
class TickContext:
    """Per-tick data for pieces whose update needs more than the shared parameter blocks."""

    terms: "TermVector"
    refs: "References"
    contact: "ContactState"
    foot_contact: np.ndarray
    """The feet touching the ground in this tick's measurement (4 booleans, in the description's leg order)."""


class QPTask(ABC):
    """One cost or constraint of the whole-body QP.

    ``build`` declares parameters and adds CasADi expressions of zeta (once, before compilation);
    ``setup`` fills the parameters that stay constant during a run (once; optional);
    ``update`` fills this piece's parameters from the tick's data (every tick; optional).
    """

    name: str = "task"

    @abstractmethod
    def build(self, qp: "QPBuilder", sym: "Symbols") -> None: ...

    def setup(self, params: "Params") -> None:  # noqa: B027 - optional hook
        return None

    def update(self, ctx: TickContext, params: "Params") -> None:  # noqa: B027 - optional hook
        return None


class Symbols:
    """Shared symbolic quantities, built once from the robot terms and the per-tick parameter blocks.

    Robot terms (:data:`wbc.robot_terms.TERM_BLOCKS`, the QP function's first input) are ``t[name]``;
    references (:data:`wbc.references.REFERENCE_BLOCKS`) and the contact mode
    (:data:`wbc.references.CONTACT_BLOCKS`) are parameters ``p[name]``. From them:

    - ``F_gr`` (3 x n_feet): ground reaction forces in {W}, s_i F_hat_gr Lambda_gr,i per foot, with
      s_i the foot's stance flag: a swinging foot's coefficients exist in every contact mode (one
      sparsity), but its force enters nothing;
    - ``F_c`` (3 x 4): tray-on-object contact forces in the tray/object frame, F_hat_c Lambda_b;
    - ``F_b`` (6): the body wrench G F_c on the object at its CoM in {B} (2);
    - ``tau_contacts`` (nv): J_st' F_gr - J_c' F_c, the generalized contact force on the robot
      (the robot feels -F_c at the tray points, so J_c' F_c = J_obj' G F_c);
    - ``a_obj`` (6): J_obj v_dot + J_dot_obj v, the spatial acceleration of {B} (LOCAL);
    - ``dynamics`` (nv): M v_dot + h - J_st' F_gr + J_c' F_c, zero on the base rows (9) and the
      joint torques on the others (13);
    - ``F_ext`` (3 x n_feet) and ``obs_swing`` (3 x n_feet): the momentum observer's force estimates
      at the feet and its term of the swing command (14), zeros without an observer
      (:mod:`wbc.observer` fills them).
    """

    def __init__(self, qp: "QPBuilder", robot, n_feet: int = 4, n_tray: int = 4) -> None:
        cols = qp.layout.cols
        nv = robot.nv
        self.nv, self.nj, self.n_feet, self.n_tray = nv, nv - 6, n_feet, n_tray
        self.t = qp.terms
        self.p = {}
        for name, (r, c) in {**REFERENCE_BLOCKS, **CONTACT_BLOCKS}.items():
            self.p[name] = qp.param(name, r, c)
        self.v_dot = qp.var("v_dot")
        self.M = symmetric_from_upper(self.t["M"], robot.mass_matrix_pattern())
        support = np.vstack([robot.support(f) for f in robot.foot_frames])
        self.J_feet = self.t["J_feet"] * ca.DM(np.repeat(support, 3, axis=0).astype(float))
        self.J_obj = self.t["J_obj"] * ca.DM(np.tile(robot.support(OBJECT_FRAME), (6, 1)).astype(float))
        self.edges_gr = qp.param("edges_gr", 3, cols)
        self.edges_b = qp.param("edges_b", 3, cols)
        self.half_side = qp.param("half_side")
        self.stance = self.p["stance"]
        lam_gr = ca.reshape(qp.var("lambda_gr"), cols, n_feet)
        lam_b = ca.reshape(qp.var("lambda_b"), cols, n_tray)
        self.F_gr_raw = ca.mtimes(self.edges_gr, lam_gr)
        self.F_gr = self.F_gr_raw * ca.repmat(self.stance.T, 3, 1)
        self.F_c = ca.mtimes(self.edges_b, lam_b)
        s = self.half_side
        self.vertices = [ca.vertcat(sx * s, sy * s, -s) for sx, sy in VERTEX_SIGNS]
        self.F_b = ca.vertcat(
            ca.sum2(self.F_c), sum(ca.cross(self.vertices[i], self.F_c[:, i]) for i in range(n_tray))
        )
        self.tau_contacts = ca.mtimes(self.J_feet.T, ca.vec(self.F_gr)) - ca.mtimes(self.J_obj.T, self.F_b)
        self.a_obj = ca.mtimes(self.J_obj, self.v_dot) + self.t["drift_obj"]
        self.dynamics = ca.mtimes(self.M, self.v_dot) + self.t["h"] - self.tau_contacts
        R_obj, p_obj = self.t["R_obj"], self.t["p_obj"]
        self.tray_points = [p_obj + ca.mtimes(R_obj, vtx) for vtx in self.vertices]
        self.F_ext = ca.SX.zeros(3, n_feet)
        self.obs_swing = ca.SX.zeros(3, n_feet)
