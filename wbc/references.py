"""What the planners hand to the controller each tick: references and the contact schedule.

Both are flat records: every field is a view into one vector (:attr:`References.vector`,
:attr:`ContactState.vector`) laid out exactly as the controller's parameter blocks
(:data:`REFERENCE_BLOCKS`, :data:`CONTACT_BLOCKS`), so handing them over is one copy each.
"""

from __future__ import annotations

import numpy as np

REFERENCE_BLOCKS = {
    "com_ref": (3, 3),  # columns: position, velocity, acceleration ({W})
    "base_quat_ref": (4, 1),  # wxyz
    "base_w_ref": (3, 2),  # angular velocity, angular acceleration ({W})
    "obj_ref": (3, 3),  # object {B}: position, velocity, acceleration ({W})
    "obj_quat_ref": (4, 1),
    "obj_w_ref": (3, 2),
    "foot_pos_ref": (3, 4),  # one column per foot (fl, fr, bl, br)
    "foot_vel_ref": (3, 4),
    "foot_acc_ref": (3, 4),
}
"""The controller's per-tick reference parameter blocks, in the order of :attr:`References.vector`."""
CONTACT_BLOCKS = {
    "stance": (4, 1),  # 1 in stance, 0 in swing
    "f_min": (4, 1),  # minimum normal force of each stance foot (N)
    "f_max": (4, 1),  # maximum normal force of each stance foot (N, may be inf)
}
"""The contact-mode parameter blocks, in the order of :attr:`ContactState.vector`."""
REFERENCE_SIZE = sum(r * c for r, c in REFERENCE_BLOCKS.values())
DEFAULT_MIN_NORMAL_FORCE = 2.0
"""Minimum normal force of a foot in four-leg stance (N); ``planner.min_normal_force``."""


class References:
    """Desired motion in {W}: CoM, base orientation, object {B}, and the feet (used when swinging).

    Quaternions are wxyz. Angular velocities and accelerations are world-frame vectors. Feet arrays
    are (4, 3), one row per foot.
    """

    def __init__(self) -> None:
        v = self.vector = np.zeros(REFERENCE_SIZE)
        self.com_pos, self.com_vel, self.com_acc = v[0:3], v[3:6], v[6:9]
        self.base_quat = v[9:13]
        self.base_omega, self.base_omega_dot = v[13:16], v[16:19]
        self.obj_pos, self.obj_vel, self.obj_acc = v[19:22], v[22:25], v[25:28]
        self.obj_quat = v[28:32]
        self.obj_omega, self.obj_omega_dot = v[32:35], v[35:38]
        self.foot_pos = v[38:50].reshape(4, 3)
        self.foot_vel = v[50:62].reshape(4, 3)
        self.foot_acc = v[62:74].reshape(4, 3)
        self.base_quat[0] = self.obj_quat[0] = 1.0


class ContactState:
    """Per foot (fl, fr, bl, br): in stance or not, and the normal force bounds (N) in stance.

    The scheduler ramps ``max_normal_force`` down before a lift-off and up after a touchdown, so the
    load moves between the feet without a jump in the torques.
    """

    def __init__(self, stance=None, min_normal_force=None, max_normal_force=None) -> None:
        self.vector = np.zeros(12)
        self.stance = np.ones(4, dtype=bool) if stance is None else np.array(stance, dtype=bool)
        self.min_normal_force = self.vector[4:8]
        self.max_normal_force = self.vector[8:12]
        self.min_normal_force[:] = DEFAULT_MIN_NORMAL_FORCE if min_normal_force is None else min_normal_force
        self.max_normal_force[:] = np.inf if max_normal_force is None else max_normal_force

    def packed(self) -> np.ndarray:
        """:attr:`vector` with the stance flags written in (as 1.0 / 0.0)."""
        self.vector[0:4] = self.stance
        return self.vector
