"""Robot terms of the QP, evaluated numerically by Pinocchio once per tick, straight into the QP's
parameter vector (the arrays below are views into it once :meth:`RobotTerms.bind` is called).

Conventions (Pinocchio's): v = [v_B; omega_B; q_dot] with the base twist in the base frame.
- ``M`` (nv x nv; upper triangle as crba fills it, symmetrised in CasADi), ``h`` = C v + g:
  the dynamics (3)/(9).
- ``J_feet`` (3 per foot x nv, world-aligned linear Jacobians of the foot contact points) and
  ``drift_feet`` = J_dot v, the classical accelerations with zero v_dot (forward kinematics with
  a = 0, then the frame's classical acceleration): (10), (14).
- ``J_obj`` (6 x nv, LOCAL Jacobian of the object CoM frame {B}, rigidly attached to the tray),
  ``drift_obj`` (its spatial acceleration with zero v_dot, LOCAL), ``V_obj`` its body twist:
  (1), (11). J_c^T F_c for the vertex forces is J_obj^T G F_c.
- CoM position/velocity and the composite rigid-body inertia about the CoM (ccrba), base rotation
  and world angular velocity, feet positions/velocities, {B}'s pose: (7), (8), (14).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robots import FOOT_FRAMES, OBJECT_FRAME, Robot

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL

TERM_BLOCKS = {
    # name: shape (rows, cols)
    "M": ("nv", "nv"),
    "h": ("nv", 1),
    "J_feet": (12, "nv"),
    "drift_feet": (12, 1),
    "J_obj": (6, "nv"),
    "drift_obj": (6, 1),
    "V_obj": (6, 1),
    "R_obj": (3, 3),
    "p_obj": (3, 1),
    "p_feet": (3, 4),
    "v_feet": (3, 4),
    "com": (3, 1),
    "vcom": (3, 1),
    "I_com": (3, 3),
    "R_base": (3, 3),
    "omega_base": (3, 1),
    "q_j": ("nj", 1),
    "v_j": ("nj", 1),
}
"""Parameter blocks filled by :class:`RobotTerms` (declared by :class:`wbc.tasks.Symbols`)."""


class RobotTerms:
    """Pinocchio evaluation of everything the QP needs about the robot, written in place."""

    backend = "pinocchio (numeric)"
    compile_time_s = 0.0

    def __init__(self, robot: Robot, object_side: float) -> None:
        self.robot = robot
        self.model = robot.model
        robot.add_object_frame(object_side)
        self.data = robot.model.createData()
        self.half_side = object_side / 2.0
        self.foot_ids = [robot.frame_ids[f] for f in FOOT_FRAMES]
        self.obj_id = robot.frame_ids[OBJECT_FRAME]
        self._zero_a = np.zeros(robot.nv)
        self.mass = robot.mass
        s = self.half_side
        self.vertices_B = np.array([[s, s, -s], [-s, s, -s], [-s, -s, -s], [s, -s, -s]])
        """The cube's bottom vertices (the tray contact points) in {B}: (+-d/2, +-d/2, -d/2)."""
        sizes = {"nv": robot.nv, "nj": robot.nj}
        for name, (r, c) in TERM_BLOCKS.items():
            r, c = sizes.get(r, r), sizes.get(c, c)
            setattr(self, name, np.zeros((r, c)) if c != 1 else np.zeros(r))

    def bind(self, params) -> None:
        """Make every term array a view into the QP's parameter vector (no copy per tick)."""
        for name in TERM_BLOCKS:
            setattr(self, name, params[name])

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate all terms at (q, v)."""
        m, d = self.model, self.data
        pin.crba(m, d, q)
        self.M[:] = d.M
        self.h[:] = pin.nonLinearEffects(m, d, q, v)
        pin.ccrba(m, d, q, v)
        self.com[:] = d.com[0]
        self.vcom[:] = d.hg.linear / self.mass  # ccrba fills hg, not vcom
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
        self.q_j[:] = q[7:]
        self.v_j[:] = v[6:]
