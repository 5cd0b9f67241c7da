"""The run log: one row per control tick, saved as a compressed NumPy ``.npz``.

Arrays (T ticks): ``t`` (s); ``object_pos``, ``object_pos_ref`` (m, {W}); ``object_quat_wxyz``;
``object_vel``, ``object_acc`` (6-D twist [v; w] and its derivative, world-aligned); ``tray_pos``,
``tray_quat_wxyz`` (the tray contact frame); ``base_pos``, ``base_quat_wxyz``; ``base_vel`` (the
measured base twist [v; w] in the base frame, Pinocchio's v[:6]); ``com_pos``,
``com_pos_ref``; ``tray_forces_qp`` (T x 4 x 3, the QP's tray-on-object forces at the cube's bottom
vertices, tray frame); ``ground_forces_qp`` (T x 4 x 3, {W}); ``tray_wrench_sim`` (T x 6, net
contact wrench [f; tau about the object's CoM] of the tray on the object in the simulator, tray
frame); ``tray_forces_sim`` and ``tray_points_sim`` (T x 8 x 3, the simulator's tray/object contact
forces and points, tray frame, zero-padded; ``tray_contacts_sim`` their count; all three from the
tick's last simulation step, read after it); ``stance`` and
``foot_contact`` (T x 4 bool: commanded stance, simulator contact); ``feet_pos`` (T x 4 x 3);
``joint_pos``, ``joint_vel``, ``tau`` (T x n, Pinocchio joint order); ``wall_contact`` (T bool);
``observer_base_force`` (T x 3, the observer's estimate of an external force at the trunk, {W});
``tick_us``, ``terms_us``, ``build_us``, ``solve_us``, ``output_us`` (controller timings);
``qp_status`` (0 = solved, 1 = failed). Scalars: ``mu``, ``mass``, ``side``, ``dt``,
``object_goal`` (3), ``scenario``, ``config_json``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

MAX_TRAY_CONTACTS = 8
FLOAT64_KEYS = ("t", "object_goal")


class RunLog:
    """Preallocated arrays for up to ``n`` ticks; :meth:`arrays` trims to the ticks written."""

    def __init__(self, n: int, nj: int) -> None:
        self.n = 0
        shapes = {
            "t": (), "object_pos": (3,), "object_pos_ref": (3,), "object_quat_wxyz": (4,),
            "object_vel": (6,), "object_acc": (6,), "tray_pos": (3,), "tray_quat_wxyz": (4,),
            "base_pos": (3,), "base_quat_wxyz": (4,), "base_vel": (6,), "com_pos": (3,), "com_pos_ref": (3,),
            "tray_forces_qp": (4, 3), "ground_forces_qp": (4, 3), "tray_wrench_sim": (6,),
            "tray_forces_sim": (MAX_TRAY_CONTACTS, 3), "tray_points_sim": (MAX_TRAY_CONTACTS, 3),
            "tray_contacts_sim": (), "feet_pos": (4, 3), "joint_pos": (nj,), "joint_vel": (nj,), "tau": (nj,),
            "observer_base_force": (3,), "tick_us": (), "terms_us": (), "build_us": (), "solve_us": (), "output_us": (),
        }
        self.data = {k: np.zeros((n, *s)) for k, s in shapes.items()}
        for k in ("stance", "foot_contact"):
            self.data[k] = np.zeros((n, 4), dtype=bool)
        self.data["wall_contact"] = np.zeros(n, dtype=bool)
        self.data["qp_status"] = np.zeros(n, dtype=np.int8)
        self.scalars: dict = {}

    def row(self) -> int:
        """Index of the next row (call :meth:`commit` once it is filled)."""
        return self.n

    def commit(self) -> None:
        self.n += 1

    def arrays(self) -> dict:
        out = {k: v[: self.n] for k, v in self.data.items()}
        out.update(self.scalars)
        return out


def save_log(log: dict, path: str | Path) -> Path:
    """Write a log dict as a compressed ``.npz``; per-tick float arrays are stored as float32 (7
    significant digits: 0.1 um on positions, far below every metric's resolution), ``t`` as float64."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = {}
    for k, v in log.items():
        a = np.asarray(v)
        out[k] = a.astype(np.float32) if a.dtype == np.float64 and a.ndim >= 1 and k not in FLOAT64_KEYS else a
    np.savez_compressed(path, **out)
    return path


def load_log(path: str | Path) -> dict:
    """Read a log written by :func:`save_log` (scalars come back as 0-d arrays or Python values)."""
    with np.load(path, allow_pickle=False) as z:
        out = {k: z[k] for k in z.files}
    for k, v in list(out.items()):
        if v.ndim == 0:
            out[k] = v.item()
    return out
