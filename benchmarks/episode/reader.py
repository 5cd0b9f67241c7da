"""Reading the simulator: the robot's state in Pinocchio's conventions, foot and wall contacts, and
the tray/object contact forces (:func:`tray_contact_forces`, for the run log)."""

from __future__ import annotations

import numpy as np

from robots.scenes import Scene
from wbc.estimate import StateEstimate


class SimReader:
    """Reads the simulator's state into preallocated arrays (MuJoCo -> Pinocchio and log terms)."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        d = scene.data
        self.smap = scene.robot.state_map(scene.model)
        self._qpos, self._qvel = d.qpos, d.qvel  # MjData's arrays are fixed buffers: views stay valid
        self._normal_z = d.sensordata[scene.touch_sensors].reshape(4, -1, 4)[:, :, 3]
        self._nz = np.zeros(self._normal_z.shape)
        self._wall_found = d.sensordata[scene.wall_sensors]
        self.wall = False

    def read(self, est: StateEstimate) -> None:
        """The robot's (q, v) and the simulator's foot contacts into ``est``; the wall flag into :attr:`wall`.

        A foot touches down on a contact with the floor or a block whose normal is within 45 degrees
        of vertical (bumping into a block's side is not a touchdown); both come from MuJoCo's contact
        sensors of the scene, evaluated with this step's collision detection.
        """
        self.smap.to_pinocchio(self._qpos, self._qvel, est.q, est.v)
        np.abs(self._normal_z, out=self._nz)
        np.greater_equal(self._nz.max(axis=1), 0.7, out=est.foot_contact)  # an empty slot's normal is zero
        self.wall = bool(self._wall_found.any())


def tray_contact_forces(rows: np.ndarray, R_tray: np.ndarray, p_tray: np.ndarray, p_obj: np.ndarray):
    """The simulator's tray-on-object contacts, from the scene's tray contact sensor, for T steps at once.

    ``rows`` (T x slots x 13): the sensor's data after each step (MuJoCo evaluates it after the
    constraint solve, so these are that step's forces); ``R_tray`` (T x 3 x 3), ``p_tray`` (T x 3):
    the tray contact frame, ``p_obj`` (T x 3): the object's CoM, at that step. Returns the forces on
    the object and their points in the tray frame (T x slots x 3, zero where no contact), the net
    wrench [f; tau about the object's CoM] in the tray frame (T x 6), and the contact count (T).
    """
    count = rows[:, 0, 0].copy()
    fc, pos, nrm, t1 = rows[..., 1:4], rows[..., 4:7], rows[..., 7:10], rows[..., 10:13]
    t2 = np.cross(nrm, t1)
    # the sensor's contact frame points from the object to the tray: the force on the object is minus it
    f = -(fc[..., 0:1] * nrm + fc[..., 1:2] * t1 + fc[..., 2:3] * t2)
    present = np.arange(rows.shape[1])[None, :] < count[:, None]
    f *= present[..., None]
    forces = np.einsum("tkj,tji->tki", f, R_tray)
    points = np.einsum("tkj,tji->tki", (pos - p_tray[:, None, :]) * present[..., None], R_tray)
    torque = np.cross(pos - p_obj[:, None, :], f).sum(axis=1)
    wrench = np.concatenate([np.einsum("tj,tji->ti", f.sum(axis=1), R_tray), np.einsum("tj,tji->ti", torque, R_tray)], axis=1)
    return forces, points, wrench, count
