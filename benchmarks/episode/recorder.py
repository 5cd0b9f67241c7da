"""The run log: one row per control tick, written into preallocated arrays and saved as a compressed ``.npz``.

Arrays (T ticks): ``t`` (s); ``object_pos``, ``object_pos_ref`` (m, {W}); ``object_quat_wxyz``;
``object_vel``, ``object_acc`` (6-D twist [v; w] and its derivative, world-aligned); ``tray_pos``,
``tray_quat_wxyz`` (the tray contact frame); ``base_pos``, ``base_quat_wxyz``; ``base_vel`` (the
measured base twist [v; w] in the base frame, Pinocchio's v[:6]); ``com_pos``, ``com_pos_ref``;
``tray_forces_qp`` (T x 4 x 3, the QP's tray-on-object forces at the cube's bottom vertices in
:data:`robots.object.VERTEX_SIGNS` order, tray frame); ``ground_forces_qp`` (T x 4 x 3, {W});
``tray_wrench_sim`` (T x 6, net contact wrench [f; tau about the object's CoM] of the tray on the
object in the simulator, tray frame); ``tray_forces_sim`` and ``tray_points_sim`` (T x 8 x 3, the
simulator's tray/object contact forces and points, tray frame, zero-padded; ``tray_contacts_sim``
their count; all three from the tick's last simulation step, read after it from MuJoCo's contact
sensor); ``stance`` and
``foot_contact`` (T x 4 bool: commanded stance, simulator contact, feet in the order ``leg_names``);
``feet_pos`` (T x 4 x 3); ``joint_pos``, ``joint_vel``, ``tau`` (T x n, Pinocchio joint order:
``joint_names``); ``wall_contact`` (T bool); ``observer_base_force`` (T x 3, the observer's estimate of
an external force at the trunk, {W}); timings in microseconds: ``tick_us`` (reading the state to
writing the actuator command) and its stages ``estimate_us`` (state reading and robot terms),
``plan_us``, ``control_us`` (the controller's step), ``solve_us`` (the controller's solve stage, inside
``control_us``); ``qp_status`` (0 = solved, 1 = failed). Scalars: ``mu``, ``mass``, ``side``, ``dt``,
``object_goal`` (3), ``scenario``, ``config_json``, ``joint_names``, ``leg_names`` (the description's
leg order of every per-foot array).

Per tick the recorder copies a few contiguous blocks (the simulator's qpos, qvel, the measured
state, the references, the controller's outputs); :meth:`RunLog.arrays` derives the arrays above
from them at the end. The simulator's blocks (:attr:`RunLog.state_rows` before a step,
:attr:`RunLog.step_rows` after it) are (log array, MjData view) pairs: :mod:`.stepper` copies them
in its compiled call, or row by row in numpy.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import mujoco
import numpy as np

from robots.state import matrices_to_quat_wxyz, quat_wxyz_to_matrices

from wbc.references import N_FEET, REFERENCES, TIME_ONLY

from ..atomic import atomic_open

FLOAT64_KEYS = ("t", "object_goal")
TIMINGS = ("tick", "estimate", "plan", "control", "solve")
"""The timed spans of a tick (``<name>_us`` arrays); ``tick`` holds the others but ``solve``,
which is part of ``control``."""


class RunLog:
    """Preallocated rows for up to ``n`` ticks of ``scene``; :meth:`arrays` trims to the ticks written."""

    def __init__(self, n: int, scene, nq: int, nv: int) -> None:
        m = scene.model
        self.n = 0
        self.scene = scene
        nj = nv - 6
        shapes = {
            "t": (), "qpos": (m.nq,), "qvel": (m.nv,), "q": (nq,), "v": (nv,), "tray_pos": (3,), "tray_mat": (9,),
            "com_pos": (3,), "feet_pos": (N_FEET, 3), "refs": (TIME_ONLY.stop - TIME_ONLY.start,), "tray_forces_qp": (4, 3),
            "ground_forces_qp": (N_FEET, 3),
            "tau": (nj,), "observer_base_force": (3,), "object_qacc": (6,), "object_mat": (9,),
            "tray_sensor": (m.sensor_dim[_sensor_id(m, "tray_contact")],), "tray_pos_after": (3,), "tray_mat_after": (9,),
            "object_pos_after": (3,), **{f"{k}_us": () for k in TIMINGS},
        }
        self.data = {k: np.zeros((n, *s)) for k, s in shapes.items()}
        for k in ("stance", "foot_contact"):
            self.data[k] = np.zeros((n, 4), dtype=bool)
        self.data["wall_contact"] = np.zeros(n, dtype=bool)
        self.data["qp_status"] = np.zeros(n, dtype=np.int8)
        D = self.data
        d = scene.data
        ts, ob, ov = scene.tray_site, scene.object_body, scene.object_qvel
        self.state_rows = ((D["qpos"], d.qpos), (D["qvel"], d.qvel), (D["tray_pos"], d.site_xpos[ts]),
                           (D["tray_mat"], d.site_xmat[ts]))
        """The simulator's state at a tick (after ``mj_step1``): (log array, MjData view) pairs."""
        self.step_rows = ((D["object_qacc"], d.qacc[ov : ov + 6]), (D["object_mat"], d.xmat[ob]),
                          (D["tray_sensor"], d.sensordata[scene.tray_sensor]), (D["tray_pos_after"], d.site_xpos[ts]),
                          (D["tray_mat_after"], d.site_xmat[ts]), (D["object_pos_after"], d.xpos[ob]))
        """The step just taken (after the tick's last substep): the object's acceleration with the
        orientation it was computed at, the tray contact sensor's forces with the tray's and the
        object's poses they were computed at."""
        self._t, self._q, self._v, self._com, self._feet = D["t"], D["q"], D["v"], D["com_pos"], D["feet_pos"]
        self._refs, self._tray_f, self._ground_f, self._tau = D["refs"], D["tray_forces_qp"], D["ground_forces_qp"], D["tau"]
        self._obs, self._stance, self._contact, self._wall = D["observer_base_force"], D["stance"], D["foot_contact"], D["wall_contact"]
        self._status = D["qp_status"]
        self._times = [D[f"{k}_us"] for k in TIMINGS]

    def record_state(self, i: int) -> None:
        """Row ``i`` of :attr:`state_rows` (the simulator's state at tick ``i``, before it steps)."""
        for dst, src in self.state_rows:
            dst[i] = src

    def control_rows(self, est, refs, contact, out) -> list[tuple[np.ndarray, np.ndarray]]:
        """(log array, source) pairs of this tick's measured state, references and controller output:
        what :meth:`record` copies into row i (the stepper copies them itself when it can)."""
        rows = [(self._q, est.q), (self._v, est.v), (self._com, est.terms.com), (self._feet, est.terms.feet),
                (self._refs, refs.vector[TIME_ONLY]), (self._tau, out.tau), (self._stance, contact.stance),
                (self._contact, est.foot_contact)]
        rows += [(dst, src) for dst, src in ((self._tray_f, out.tray_forces), (self._ground_f, out.ground_forces),
                                             (self._obs, out.base_force_estimate)) if src is not None]
        return rows

    def record(self, i: int, t: float, est, refs, contact, out, wall: bool, times_s) -> None:
        """Row ``i``: this tick's measured state, references and controller output (the simulator's
        state of the row: :meth:`record_state`)."""
        for dst, src in self.control_rows(est, refs, contact, out):
            dst[i] = src
        self._record_times(i, t, out, wall, times_s)

    def _record_times(self, i: int, t: float, out, wall: bool, times_s) -> None:
        """Row ``i``'s time, wall flag, QP status and timings (:meth:`record` without the
        :meth:`control_rows`)."""
        self._t[i] = t
        self._wall[i] = wall
        self._status[i] = not out.success
        for arr, v in zip(self._times, times_s):
            arr[i] = v * 1e6
        self.n = i + 1

    record_times = _record_times  # public name; record calls the private one, so a wrapper of one does not see the other's calls

    def after_step(self, i: int) -> None:
        """Row ``i`` of :attr:`step_rows` (the step just taken)."""
        for dst, src in self.step_rows:
            dst[i] = src

    def rows(self, name: str, start: int, stop: int) -> np.ndarray:
        return self.data[name][start:stop]

    def arrays(self) -> dict:
        """The documented arrays of the rows written so far (see the module doc)."""
        n, sc, D = self.n, self.scene, self.data
        oq, ov = sc.object_qpos, sc.object_qvel
        bq = sc.base_qpos
        qpos, qvel = D["qpos"][:n], D["qvel"][:n]
        R_obj = quat_wxyz_to_matrices(qpos[:, oq + 3 : oq + 7]) if n else np.zeros((0, 3, 3))
        out = {
            "t": D["t"][:n],
            "object_pos": qpos[:, oq : oq + 3], "object_quat_wxyz": qpos[:, oq + 3 : oq + 7],
            "object_vel": np.concatenate([qvel[:, ov : ov + 3], np.einsum("tij,tj->ti", R_obj, qvel[:, ov + 3 : ov + 6])], axis=1),
            "object_acc": np.concatenate([D["object_qacc"][:n, :3],
                                          np.einsum("tij,tj->ti", D["object_mat"][:n].reshape(-1, 3, 3), D["object_qacc"][:n, 3:])], axis=1),
            "object_pos_ref": D["refs"][:n, REFERENCES.column("obj_ref", 0)],
            "tray_pos": D["tray_pos"][:n], "tray_quat_wxyz": matrices_to_quat_wxyz(D["tray_mat"][:n]),
            "base_pos": qpos[:, bq : bq + 3], "base_quat_wxyz": qpos[:, bq + 3 : bq + 7],
            "base_vel": D["v"][:n, :6], "com_pos": D["com_pos"][:n], "com_pos_ref": D["refs"][:n, REFERENCES.column("com_ref", 0)],
            "joint_pos": D["q"][:n, 7:], "joint_vel": D["v"][:n, 6:],
        }
        from .reader import tray_contact_forces

        forces, points, wrench, count = tray_contact_forces(
            D["tray_sensor"][:n].reshape(n, -1, 13), D["tray_mat_after"][:n].reshape(-1, 3, 3), D["tray_pos_after"][:n],
            D["object_pos_after"][:n])
        out.update(tray_forces_sim=forces, tray_points_sim=points, tray_wrench_sim=wrench, tray_contacts_sim=count)
        for k in ("tray_forces_qp", "ground_forces_qp", "stance", "foot_contact", "feet_pos", "tau", "wall_contact",
                  "observer_base_force", "qp_status", *(f"{k}_us" for k in TIMINGS)):
            out[k] = D[k][:n]
        return out


def _sensor_id(m: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)


def save_log(log: dict, path: str | Path) -> Path:
    """Write a log dict as a compressed ``.npz`` at exactly ``path`` (atomically: beside it, then
    renamed); per-tick float arrays are stored as float32 (7 significant digits: 0.1 um on
    positions, far below every metric's resolution), ``t`` as float64."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = {}
    for k, v in log.items():
        a = np.asarray(v)
        out[k] = a.astype(np.float32) if a.dtype == np.float64 and a.ndim >= 1 and k not in FLOAT64_KEYS else a
    with atomic_open(path, "wb") as fh:  # a file object: numpy would append ".npz" to a name without it
        np.savez_compressed(fh, **out)
    return path


def load_log(path: str | Path) -> dict:
    """Read a log written by :func:`save_log` (scalars come back as 0-d arrays or Python values); a
    file that is not one raises :class:`~robots.errors.WaiterError` naming it."""
    from robots.errors import WaiterError

    expected = "expected the .npz archive that `waiter run --log` writes"
    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except FileNotFoundError:
        raise WaiterError(f"run log {str(path)!r} does not exist") from None
    except OSError as exc:
        raise WaiterError(f"run log {str(path)!r} cannot be read ({exc.strerror})") from None
    if head != b"PK\x03\x04":  # every .npz is a zip archive
        raise WaiterError(f"{str(path)!r} is not a run log ({expected}; it starts with {head!r})")
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise WaiterError(f"{str(path)!r} is not a readable run log ({expected}): {type(exc).__name__}: {exc}") from None
    if "t" not in out:
        raise WaiterError(f"{str(path)!r} is an .npz archive but not a run log (no 't' array; it has {sorted(out)[:5]})")
    for k, v in list(out.items()):
        if v.ndim == 0:
            out[k] = v.item()
    return out


def log_frame(log: dict):
    """A run log as a pandas DataFrame, one row per tick, with named columns: vectors split per
    component (``object_pos.x``, ``tray_forces_qp.v2.z``, ``tau.fl_knee``, ``stance.fr``, ...); the
    scalars are in ``frame.attrs``. Units as in the module doc (SI, microseconds for ``*_us``)."""
    import pandas as pd

    joints = [str(j) for j in log.get("joint_names", [])]
    feet = tuple(str(f) for f in log.get("leg_names", [f"leg{i}" for i in range(4)]))
    cols: dict[str, np.ndarray] = {}
    attrs: dict = {}
    for key, val in log.items():
        a = np.asarray(val)
        if a.ndim == 0 or key in ("object_goal", "joint_names", "leg_names"):
            attrs[key] = a.tolist()
            continue
        if a.ndim == 1:
            cols[key] = a
            continue
        flat = a.reshape(a.shape[0], -1)
        names = _component_names(key, a.shape[1:], joints, feet)
        for j, name in enumerate(names):
            cols[name] = flat[:, j]
    frame = pd.DataFrame(cols)
    frame.attrs.update(attrs)
    return frame


def _component_names(key: str, shape: tuple, joints: list[str], feet: tuple) -> list[str]:
    xyz = ("x", "y", "z")
    if len(shape) == 2 and shape[1] == 3:
        rows = feet if key in ("ground_forces_qp", "feet_pos") else (
            [f"v{i}" for i in range(shape[0])] if key == "tray_forces_qp" else [f"c{i}" for i in range(shape[0])])
        return [f"{key}.{r}.{c}" for r in rows for c in xyz]
    n = shape[0]
    if key in ("stance", "foot_contact"):
        return [f"{key}.{f}" for f in feet]
    if key in ("joint_pos", "joint_vel", "tau") and len(joints) == n:
        return [f"{key}.{j}" for j in joints]
    if key.endswith("quat_wxyz"):
        return [f"{key}.{c}" for c in "wxyz"]
    if n == 3:
        return [f"{key}.{c}" for c in xyz]
    if n == 6:
        return [f"{key}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")] if key.endswith(("vel", "acc")) else [
            f"{key}.{c}" for c in ("fx", "fy", "fz", "tx", "ty", "tz")]
    return [f"{key}.{i}" for i in range(n)]
