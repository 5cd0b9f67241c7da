"""What the planners hand to the controller each tick: references and the contact schedule."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _z3() -> np.ndarray:
    return np.zeros(3)


@dataclass
class References:
    """Desired motion in {W}: CoM, base orientation, object {B}, and the feet (used when swinging).

    Quaternions are wxyz. Angular velocities and accelerations are world-frame vectors.
    """

    com_pos: np.ndarray = field(default_factory=_z3)
    com_vel: np.ndarray = field(default_factory=_z3)
    com_acc: np.ndarray = field(default_factory=_z3)
    base_quat: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    base_omega: np.ndarray = field(default_factory=_z3)
    base_omega_dot: np.ndarray = field(default_factory=_z3)
    obj_pos: np.ndarray = field(default_factory=_z3)
    obj_vel: np.ndarray = field(default_factory=_z3)
    obj_acc: np.ndarray = field(default_factory=_z3)
    obj_quat: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    obj_omega: np.ndarray = field(default_factory=_z3)
    obj_omega_dot: np.ndarray = field(default_factory=_z3)
    foot_pos: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))
    foot_vel: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))
    foot_acc: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))


@dataclass
class ContactState:
    """Per foot (fl, fr, bl, br): in stance or not, and the normal force bounds (N) in stance.

    The scheduler ramps ``max_normal_force`` down before a lift-off and up after a touchdown, so the
    load moves between the feet without a jump in the torques.
    """

    stance: np.ndarray = field(default_factory=lambda: np.ones(4, dtype=bool))
    min_normal_force: np.ndarray = field(default_factory=lambda: np.full(4, 2.0))
    max_normal_force: np.ndarray = field(default_factory=lambda: np.full(4, np.inf))
