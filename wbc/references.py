"""What the planners hand to the controller each tick: references and the contact schedule.

Both are flat records: every field is a view into one vector (:attr:`References.vector`,
:attr:`ContactState.vector`) laid out exactly as the controller's parameter blocks
(:data:`REFERENCE_BLOCKS`, :data:`CONTACT_BLOCKS`), so handing them over is one copy each.
"""

from __future__ import annotations

import numpy as np

from robots.description import LEG_ROLES

from .layout import Blocks

N_FEET = len(LEG_ROLES)
"""Feet of every robot (a quadruped: the description declares four legs)."""
REFERENCE_BLOCKS = {
    "com_ref": (3, 3),  # columns: position, velocity, acceleration ({W})
    "base_quat_ref": (4, 1),  # wxyz
    "base_w_ref": (3, 2),  # angular velocity, angular acceleration ({W})
    "obj_ref": (3, 3),  # object {B}: position, velocity, acceleration ({W})
    "obj_quat_ref": (4, 1),
    "obj_w_ref": (3, 2),
    "foot_pos_ref": (3, N_FEET),  # one column per foot, in the description's leg order
    "foot_vel_ref": (3, N_FEET),
    "foot_acc_ref": (3, N_FEET),
}
"""The controller's per-tick reference parameter blocks, in the order of :attr:`References.vector`."""
REFERENCES = Blocks(REFERENCE_BLOCKS)
TIME_ONLY = REFERENCES.span("com_ref", "obj_w_ref")
"""The leading references that depend on time only (CoM, base orientation, object): what a planner
can tabulate before the run and what the run log keeps per tick."""
CONTACT_BLOCKS = {
    "stance": (N_FEET, 1),  # 1 in stance, 0 in swing
    "f_min": (N_FEET, 1),  # minimum normal force of each stance foot (N)
    "f_max": (N_FEET, 1),  # maximum normal force of each stance foot (N, may be inf)
}
"""The contact-mode parameter blocks, in the order of :attr:`ContactState.vector`."""
CONTACTS = Blocks(CONTACT_BLOCKS)
REFERENCE_SIZE = REFERENCES.size
DEFAULT_MIN_NORMAL_FORCE = 2.0
"""Minimum normal force of a foot in four-leg stance (N); ``planner.min_normal_force``."""


class References:
    """Desired motion in {W}: CoM, base orientation, object {B}, and the feet (used when swinging).

    Quaternions are wxyz. Angular velocities and accelerations are world-frame vectors. Feet arrays
    are (4, 3), one row per foot. Every attribute is a view of :attr:`vector`, laid out by
    :data:`REFERENCES`.
    """

    def __init__(self) -> None:
        v = self.vector = np.zeros(REFERENCES.size)
        self.com_pos, self.com_vel, self.com_acc = REFERENCES.columns(v, "com_ref")
        self.base_quat = v[REFERENCES.slice("base_quat_ref")]
        self.base_omega, self.base_omega_dot = REFERENCES.columns(v, "base_w_ref")
        self.obj_pos, self.obj_vel, self.obj_acc = REFERENCES.columns(v, "obj_ref")
        self.obj_quat = v[REFERENCES.slice("obj_quat_ref")]
        self.obj_omega, self.obj_omega_dot = REFERENCES.columns(v, "obj_w_ref")
        self.foot_pos = REFERENCES.columns(v, "foot_pos_ref")
        self.foot_vel = REFERENCES.columns(v, "foot_vel_ref")
        self.foot_acc = REFERENCES.columns(v, "foot_acc_ref")
        self.base_quat[0] = self.obj_quat[0] = 1.0


class ContactState:
    """Per foot (in the description's leg order): in stance or not, and the normal force bounds (N)
    in stance; laid out by :data:`CONTACTS`.

    The scheduler ramps ``max_normal_force`` down before a lift-off and up after a touchdown, so the
    load moves between the feet without a jump in the torques.
    """

    def __init__(self, stance=None, min_normal_force=None, max_normal_force=None) -> None:
        self.vector = np.zeros(CONTACTS.size)
        self.stance = np.ones(N_FEET, dtype=bool) if stance is None else np.array(stance, dtype=bool)
        self.min_normal_force = self.vector[CONTACTS.slice("f_min")]
        self.max_normal_force = self.vector[CONTACTS.slice("f_max")]
        self.force_bounds = self.vector[CONTACTS.span("f_min", "f_max")]
        """Both bounds as one view (minimum then maximum), for a scheduler that writes them at once."""
        self._stance_packed = self.vector[CONTACTS.slice("stance")]
        self.min_normal_force[:] = DEFAULT_MIN_NORMAL_FORCE if min_normal_force is None else min_normal_force
        self.max_normal_force[:] = np.inf if max_normal_force is None else max_normal_force

    def packed(self) -> np.ndarray:
        """:attr:`vector` with the stance flags written in (as 1.0 / 0.0)."""
        self._stance_packed[:] = self.stance
        return self.vector
