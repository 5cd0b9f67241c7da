"""Robot terms: everything the QP and the planners need about the robot at one state (q, v).

Computed once per control tick by the episode loop (the state estimate) and read by the planner and
the controller; the controller's compiled QP function reads :attr:`RobotTerms.vector` in place.
Two backends fill the same blocks: :class:`RobotTerms` (Pinocchio, numerically) and
:class:`wbc.robot_terms_symbolic.SymbolicRobotTerms` (CasADi expressions of (q, v), compiled).

Conventions (Pinocchio's): v = [v_B; omega_B; q_dot] with the base twist in the base frame.
- ``M`` (nv x nv; its upper triangle is what counts, as crba fills it), ``h`` = C v + g: the
  dynamics (3)/(9); ``Mdot_v`` = dM/dt v = (C + C') v, for the momentum observer.
- ``J_feet`` (3 per foot x nv, world-aligned linear Jacobians of the foot contact points) and
  ``drift_feet`` = J_dot v, the classical accelerations with zero v_dot: (10), (14).
- ``J_obj`` (6 x nv, LOCAL Jacobian of the object CoM frame {B}, rigidly attached to the tray),
  ``drift_obj`` (its spatial acceleration with zero v_dot, LOCAL), ``V_obj`` its body twist:
  (1), (11). J_c' F_c for the vertex forces is J_obj' G F_c.
- CoM position/velocity and the composite rigid-body inertia about the CoM (ccrba), base rotation
  and world angular velocity, feet positions/velocities, {B}'s pose, and the state itself: (7), (8),
  (14).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robots import OBJECT_FRAME, Robot

from .layout import Blocks
from .references import N_FEET

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL

TERM_BLOCKS = {
    # name: shape (rows, cols); "nv" and "nj" stand for the robot's sizes
    "M": ("nv", "nv"),
    "h": ("nv", 1),
    "Mdot_v": ("nv", 1),
    "J_feet": (3 * N_FEET, "nv"),
    "drift_feet": (3 * N_FEET, 1),
    "J_obj": (6, "nv"),
    "drift_obj": (6, 1),
    "V_obj": (6, 1),
    "R_obj": (3, 3),
    "p_obj": (3, 1),
    "p_feet": (3, N_FEET),
    "v_feet": (3, N_FEET),
    "com": (3, 1),
    "vcom": (3, 1),
    "I_com": (3, 3),
    "R_base": (3, 3),
    "omega_base": (3, 1),
    "v": ("nv", 1),
    "q_j": ("nj", 1),
    "v_j": ("nj", 1),
}
"""The blocks of the robot-term vector, in order, each stored column-major (as CasADi reads it)."""
TERMS = ("auto", "numeric", "symbolic")


def term_layout(nv: int) -> Blocks:
    """TERM_BLOCKS with the robot's sizes filled in."""
    sizes = {"nv": nv, "nj": nv - 6}
    return Blocks({name: (sizes.get(r, r), sizes.get(c, c)) for name, (r, c) in TERM_BLOCKS.items()})


class TermVector:
    """The robot-term vector and a named, writable (rows, cols) view of each block."""

    def __init__(self, nv: int) -> None:
        self.layout = term_layout(nv)
        self.vector = np.zeros(self.layout.size)
        for name in self.layout:
            setattr(self, name, self.layout.matrix(self.vector, name))

    @property
    def feet(self) -> np.ndarray:
        """Foot contact points (4 x 3, one row per foot): a view, no copy."""
        return self.p_feet.T


class RobotTerms(TermVector):
    """Pinocchio's evaluation of every block at (q, v), written in place into :attr:`vector`."""

    mode = "numeric"
    backend = "pinocchio"
    compile_time_s = 0.0

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot.nv)
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.foot_ids = [robot.frame_ids[f] for f in robot.foot_frames]
        self.obj_id = robot.frame_ids[OBJECT_FRAME]
        self._zero_a = np.zeros(robot.nv)

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate all terms at (q, v)."""
        m, d = self.model, self.data
        self.M[:] = pin.crba(m, d, q)
        self.h[:] = pin.nonLinearEffects(m, d, q, v)
        C = pin.computeCoriolisMatrix(m, d, q, v)
        self.Mdot_v[:] = C @ v + C.T @ v
        pin.ccrba(m, d, q, v)
        self.com[:] = d.com[0]
        self.vcom[:] = d.hg.linear / self.robot.mass  # ccrba fills hg, not vcom
        self.I_com[:] = d.Ig.inertia
        pin.computeJointJacobians(m, d, q)
        pin.forwardKinematics(m, d, q, v, self._zero_a)
        pin.updateFramePlacements(m, d)
        J, drift, pf, vf = self.J_feet, self.drift_feet, self.p_feet, self.v_feet
        for i, fid in enumerate(self.foot_ids):
            J[3 * i : 3 * i + 3] = pin.getFrameJacobian(m, d, fid, LWA)[:3]
            drift[3 * i : 3 * i + 3] = pin.getFrameClassicalAcceleration(m, d, fid, LWA).linear
            pf[:, i] = d.oMf[fid].translation
            vf[:, i] = pin.getFrameVelocity(m, d, fid, LWA).linear
        o = self.obj_id
        self.J_obj[:] = pin.getFrameJacobian(m, d, o, LOCAL)
        self.drift_obj[:] = pin.getFrameAcceleration(m, d, o, LOCAL).vector
        self.V_obj[:] = pin.getFrameVelocity(m, d, o, LOCAL).vector
        M_obj = d.oMf[o]
        self.R_obj[:] = M_obj.rotation
        self.p_obj[:] = M_obj.translation
        self.R_base[:] = d.oMi[1].rotation
        self.omega_base[:] = self.R_base @ v[3:6]
        self.v[:] = v
        self.q_j[:] = q[7:]
        self.v_j[:] = v[6:]


def resolve_terms(terms: str, codegen: str) -> str:
    """``controller.terms`` -> "numeric" | "symbolic" (``auto``: symbolic when compiled and available)."""
    if terms != "auto":
        return terms
    from .codegen import resolve_mode
    from .robot_terms_symbolic import has_symbolic_library

    return "symbolic" if resolve_mode(codegen) == "jit" and has_symbolic_library() else "numeric"


def make_robot_terms(robot: Robot, terms: str = "auto", codegen: str = "auto") -> "RobotTerms":
    """The robot-term backend of ``controller.terms`` / ``controller.codegen`` for ``robot``."""
    if resolve_terms(terms, codegen) == "symbolic":
        from .robot_terms_symbolic import SymbolicRobotTerms

        return SymbolicRobotTerms(robot, codegen)
    return RobotTerms(robot)
