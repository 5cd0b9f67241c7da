"""The walking planner: object trajectory -> CoM reference (+*), trot schedule, swing feet."""

from __future__ import annotations

import numpy as np

from wbc.references import ContactState, References

from .base import Planner, PlannerState
from robots.state import matrix_to_quat_wxyz, quat_wxyz_to_matrix

from .gait import TrotScheduler
from .object_path import ObjectTrajectory
from .swing import swing_reference


class WalkingPlanner(Planner):
    """References for walking while carrying the object (paper IV-B).

    - Object: the planned trajectory (position, velocity, acceleration); the tray level with the start's
      heading, or tilted as the trajectory says (``ocp``). The CoM follows the position, not the tilt.
    - CoM: the object's reference composed with the initial object-to-CoM offset in x, y (the
      paper's "+*"; the heading is constant along this path); its height follows the object's dip
      down to at most ``com_drop`` below the start (a smooth saturation), the arm takes the rest.
    - Feet: the trot scheduler; a swing goes from the lift-off point to a foothold at the CoM
      reference of mid-stance after touchdown plus the foot's nominal offset, the start stance
      re-centred on the CoM (the arm at the -y end puts the start CoM 8 cm off the feet's centre;
      in diagonal support the CoM must be near both diagonals, the support segments, for the ZMP
      to stay on them, so the first steps move the feet under it), plus a Raibert term
      ``raibert_gain`` (v_com - v_ref) T_stance / 2; two cubic splines (lift, lower) of
      ``step_height``.
    """

    name = "walking"

    def __init__(self, trajectory: ObjectTrajectory, scheduler: TrotScheduler, step_height: float = 0.05,
                 com_drop: float = 0.05, raibert_gain: float = 0.5) -> None:
        self.traj = trajectory
        self.gait = scheduler
        self.gait.stop_s = trajectory.duration
        self.step_height, self.com_drop, self.raibert_gain = step_height, com_drop, raibert_gain
        self.refs = References()
        self.contact = ContactState()
        self._lift = np.zeros((4, 3))
        self._target = np.zeros((4, 3))
        self._active_swing: tuple | None = None

    @property
    def duration(self) -> float:
        return self.traj.duration

    def reset(self, state: PlannerState) -> None:
        self.z_obj0 = float(state.obj_pos[2])
        self.offset = state.com - state.obj_pos
        self.com_z0 = float(state.com[2])
        self.nominal = state.feet - state.feet.mean(axis=0)  # the start stance, centred on the CoM
        self.nominal[:, 2] = 0.0
        self.refs.base_quat[:] = state.base_quat
        self.refs.obj_quat[:] = state.obj_quat
        self.R_obj0 = quat_wxyz_to_matrix(state.obj_quat)
        self.refs.foot_pos[:] = state.feet
        self.foot_z0 = state.feet[:, 2].copy()

    def com_reference(self, t: float, pva=None):
        """CoM position, velocity, acceleration at t (``pva``: the object's reference at t, if known)."""
        p, v, a = pva if pva is not None else self.traj(t)
        c = p + self.offset
        cv, ca_ = v.copy(), a.copy()
        depth = self.z_obj0 - p[2]  # how far the object is below its start
        D = self.com_drop
        th = np.tanh(depth / D) if D > 0 else 0.0
        c[2] = self.com_z0 - D * th
        dth = (1.0 - th**2)  # d tanh(u)/du
        # d/dt of -D tanh(depth/D), depth_dot = -v_z
        cv[2] = dth * v[2]
        ca_[2] = dth * a[2] - 2.0 * th * dth * v[2] ** 2 / D if D > 0 else 0.0
        return c, cv, ca_

    def update(self, state: PlannerState) -> tuple[References, ContactState]:
        t = state.t
        r = self.refs
        p, v, a = self.traj(t)
        r.obj_pos[:], r.obj_vel[:], r.obj_acc[:] = p, v, a
        if self.traj.tilts:
            R, w, wd = self.traj.tilt(t)
            r.obj_quat[:] = matrix_to_quat_wxyz(R @ self.R_obj0)
            r.obj_omega[:], r.obj_omega_dot[:] = w, wd
        r.com_pos[:], r.com_vel[:], r.com_acc[:] = self.com_reference(t, (p, v, a))
        phase = self.gait.update(t, state.foot_contact)
        self.contact.stance[:] = phase.stance
        self.contact.min_normal_force[:] = phase.min_normal_force
        self.contact.max_normal_force[:] = phase.max_normal_force
        if phase.swing_pair is not None:
            if self._active_swing != (phase.swing_pair, phase.swing_start):
                self._active_swing = (phase.swing_pair, phase.swing_start)
                t_mid = phase.swing_start + self.gait.swing_s + self.gait.stance_s / 2.0
                c_mid, v_mid, _ = self.com_reference(t_mid)
                for i in phase.swing_pair:
                    self._lift[i] = state.feet[i]
                    target = c_mid + self.nominal[i]  # z replaced below
                    target[:2] += self.raibert_gain * (state.com_vel[:2] - r.com_vel[:2]) * self.gait.stance_s / 2.0
                    target[2] = state.feet[i, 2]
                    self._target[i] = target
            for i in phase.swing_pair:
                pos, vel, acc = swing_reference(self._lift[i], self._target[i], self.step_height, self.gait.swing_s, t - phase.swing_start)
                r.foot_pos[i], r.foot_vel[i], r.foot_acc[i] = pos, vel, acc
        st = phase.stance
        r.foot_pos[st] = state.feet[st]
        r.foot_vel[st] = 0.0
        r.foot_acc[st] = 0.0
        return r, self.contact
