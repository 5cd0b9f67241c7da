"""The state estimate: what every stage of a tick reads about the robot, computed once per tick.

The episode loop owns one :class:`StateEstimate`: it writes the measured state (q, v in Pinocchio's
conventions) and the simulator's foot contacts, calls :meth:`StateEstimate.update` once (the robot
terms of this tick, :mod:`wbc.robot_terms`), then hands the same object to the planner and the
controller. Nothing downstream recomputes or keeps its own copy.
"""

from __future__ import annotations

import numpy as np

from robots import Robot

from .robot_terms import TermVector


class StateEstimate:
    """This tick's state: ``t`` (s), ``q`` (nq) and ``v`` (nv) in Pinocchio's conventions (q = [p_W;
    quaternion x, y, z, w; joints], v = [v_B; omega_B; q_dot]), ``foot_contact`` (4 booleans, touching
    the ground in the simulator) and ``terms`` (the robot terms at (q, v)). The attributes below are
    views into those arrays (no copies): they change when the next tick is written.
    """

    def __init__(self, robot: Robot, terms: TermVector, velocity_filter_hz: float = 0.0, dt: float = 1e-3) -> None:
        self.robot = robot
        self.terms = terms
        self.t = 0.0
        self.q = np.zeros(robot.nq)
        self.v = np.zeros(robot.nv)
        self.q[6] = 1.0
        self.foot_contact = np.ones(4, dtype=bool)
        # first-order low-pass of the measured velocities: v_f += a (v - v_f), a = 1 - exp(-2 pi f_c dt)
        self._alpha = 1.0 - np.exp(-2.0 * np.pi * velocity_filter_hz * dt) if velocity_filter_hz > 0 else 1.0
        self._v_filtered: np.ndarray | None = None

    def update(self) -> None:
        """Filter the measured velocities (when a cut-off is set) and evaluate the robot terms at this
        tick's (q, v)."""
        if self._alpha < 1.0:
            if self._v_filtered is None:
                self._v_filtered = self.v.copy()
            else:
                self._v_filtered += self._alpha * (self.v - self._v_filtered)
                self.v[:] = self._v_filtered
        self.terms.update(self.q, self.v)

    @property
    def com(self) -> np.ndarray:
        return self.terms.com

    @property
    def com_vel(self) -> np.ndarray:
        return self.terms.vcom

    @property
    def feet(self) -> np.ndarray:
        """Foot contact points (4 x 3, {W})."""
        return self.terms.feet

    @property
    def obj_pos(self) -> np.ndarray:
        """Position of the object frame {B} (the tray-attached estimate of the object's CoM)."""
        return self.terms.p_obj

    @property
    def base_pos(self) -> np.ndarray:
        return self.q[0:3]

    def base_quat_wxyz(self) -> np.ndarray:
        """The base orientation as a new wxyz quaternion."""
        return np.array([self.q[6], self.q[3], self.q[4], self.q[5]])

    def obj_quat_wxyz(self) -> np.ndarray:
        """The orientation of {B} as a new wxyz quaternion."""
        from robots.state import matrix_to_quat_wxyz

        return matrix_to_quat_wxyz(self.terms.R_obj)
