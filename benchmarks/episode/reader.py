"""Reading the simulator: the robot's state in Pinocchio's conventions, foot and wall contacts, and
the tray/object contact forces (:func:`tray_contact_forces`, for the run log)."""

from __future__ import annotations

import ctypes
from pathlib import Path

import mujoco
import numpy as np

from robots.scenes import Scene
from wbc.estimate import StateEstimate

SOURCE = Path(__file__).with_name("sim_io.c")
SLOT_SIZE, NORMAL_Z = 4, 3
"""A foot contact sensor's slot: 4 values, the contact normal's z the fourth."""
MUJOCO_FUNCTIONS = ("mju_quat2Mat", "mju_mulMatTVec3", "mj_step1", "mj_step2", "mj_step")
"""The functions of MuJoCo's shared library that sim_io.c calls (by address)."""
MUJOCO_ERROR_HOOK = "mju_user_error"
"""MuJoCo's legacy error hook, which sim_io.c sets for the length of a call (its address, with the functions')."""


class ReaderArgs(ctypes.Structure):
    """``wbc_reader`` of sim_io.c: the arrays' addresses and the layout, made once."""

    _fields_ = [(name, ctypes.c_void_p) for name in ("qpos", "qvel", "sensordata", "q", "v", "contact", "gather_q", "gather_v", "quat")] \
        + [(name, ctypes.c_long) for name in ("nq", "nv", "touch_start", "feet", "slots", "slot_size", "normal_z", "wall_start", "wall_size")] \
        + [("quat2mat", ctypes.c_void_p), ("mulmattvec3", ctypes.c_void_p)]


_COMPILED: tuple | None = None


def compiled_sim_io() -> tuple[ctypes.CDLL, dict[str, int]] | None:
    """sim_io.c compiled (once, cached) and the addresses of the MuJoCo functions it calls
    (:data:`MUJOCO_FUNCTIONS`, from the shared library the Python bindings load) and of the error
    hook it sets (:data:`MUJOCO_ERROR_HOOK`), or None without a
    C compiler, a usable cache or MuJoCo's shared library (the reader and the stepper then use
    numpy and the bindings)."""
    global _COMPILED
    if _COMPILED is None:
        from wbc.codegen import optional_source

        step = (ctypes.c_int, [ctypes.c_void_p, ctypes.c_long])
        lib = optional_source(SOURCE, {"wbc_read_state": (ctypes.c_int, [ctypes.c_void_p]), "wbc_prepare": step, "wbc_advance": step})
        if lib is None:
            return None
        try:
            found = sorted(Path(mujoco.__file__).parent.glob("libmujoco.so*")) + sorted(Path(mujoco.__file__).parent.glob("libmujoco*.dylib"))
            mj = ctypes.CDLL(str(found[0]))
            functions = {name: ctypes.cast(getattr(mj, name), ctypes.c_void_p).value for name in MUJOCO_FUNCTIONS}
            functions[MUJOCO_ERROR_HOOK] = ctypes.addressof(ctypes.c_void_p.in_dll(mj, MUJOCO_ERROR_HOOK))
        except (OSError, IndexError, AttributeError):
            return None
        _COMPILED = (lib, functions)
    return _COMPILED


class SimReader:
    """Reads the simulator's state into preallocated arrays (MuJoCo -> Pinocchio and log terms):
    in one compiled call over the arrays' addresses when a C compiler is there (sim_io.c), else
    in numpy (the same values)."""

    def __init__(self, scene: Scene, compiled: bool = True) -> None:
        self.scene = scene
        d = scene.data
        self.smap = scene.robot.state_map(scene.model)
        self._qpos, self._qvel = d.qpos, d.qvel  # MjData's arrays are fixed buffers: views stay valid
        self._normal_z = d.sensordata[scene.touch_sensors].reshape(4, -1, SLOT_SIZE)[:, :, NORMAL_Z]
        self._nz = np.zeros(self._normal_z.shape)
        self._wall_found = d.sensordata[scene.wall_sensors]
        self.wall = False
        compiled_io = compiled_sim_io() if compiled else None
        self._lib, self._mujoco = (compiled_io[0], compiled_io[1]) if compiled_io else (None, {})
        self.compiled = self._lib is not None
        """Whether :meth:`read` is the compiled call (else numpy)."""
        self._bound: tuple | None = None

    def bound(self, est: StateEstimate) -> tuple[ctypes.Structure, tuple]:
        """The compiled reader's arguments for ``est``'s arrays and the index arrays they point at
        (whoever keeps the arguments keeps those too); made again for another estimate."""
        b = self._bound
        if b is None or not (b[0] is est.q and b[1] is est.v and b[2] is est.foot_contact):
            b = self._bind(est)
        return b[3], b[4]

    def _bind(self, est: StateEstimate) -> tuple:
        sm, d, touch, wall = self.smap, self.scene.data, self.scene.touch_sensors, self.scene.wall_sensors
        for a, dtype in ((est.q, np.float64), (est.v, np.float64), (est.foot_contact, np.bool_)):
            if a.dtype != dtype or not a.flags.c_contiguous:
                raise ValueError("SimReader: the estimate's q, v and foot_contact must be contiguous float64, float64, bool")
        keep = (np.ascontiguousarray(sm.gather_q, dtype=np.int64), np.ascontiguousarray(sm.qvel_index, dtype=np.int64),
                np.ascontiguousarray(sm.qpos_index[3:7], dtype=np.int64))
        addr = lambda a: a.ctypes.data  # noqa: E731
        args = ReaderArgs(addr(d.qpos), addr(d.qvel), addr(d.sensordata), addr(est.q), addr(est.v), addr(est.foot_contact),
                       *(addr(a) for a in keep), sm.nq, sm.nv, touch.start, self._normal_z.shape[0], self._normal_z.shape[1],
                       SLOT_SIZE, NORMAL_Z, wall.start, wall.stop - wall.start, self._mujoco["mju_quat2Mat"],
                       self._mujoco["mju_mulMatTVec3"])
        self._bound = (est.q, est.v, est.foot_contact, args, keep)
        return self._bound

    def read(self, est: StateEstimate) -> None:
        """The robot's (q, v) and the simulator's foot contacts into ``est``; the wall flag into :attr:`wall`.

        A foot touches down on a contact with the floor or a block whose normal is within 45 degrees
        of vertical (bumping into a block's side is not a touchdown); both come from MuJoCo's contact
        sensors of the scene, evaluated with this step's collision detection.
        """
        if self._lib is not None:
            self.wall = bool(self._lib.wbc_read_state(ctypes.byref(self.bound(est)[0])))
            return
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
