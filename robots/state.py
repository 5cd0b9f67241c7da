"""The one place where state conventions are converted between MuJoCo and Pinocchio.

Conventions of this project:
- quaternions are stored **wxyz** (MuJoCo's order) in logs and configs; Pinocchio uses xyzw.
- MuJoCo free joint: qpos = [p_W (3), quat_wxyz (4)], qvel = [v_W (3, world frame, of the body
  origin), omega_B (3, body frame)].
- Pinocchio free flyer: q = [p_W (3), quat_xyzw (4)], v = [v_B (3), omega_B (3)], both in the
  body frame (LOCAL).
So v_mj = T(q) v_pin with T = blockdiag(R_WB, I_3, I_n): only the linear base velocity is rotated.
"""

from __future__ import annotations

import mujoco
import numpy as np


def dense_mass_matrix(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """MuJoCo's joint-space inertia M(q) (nv, nv) as a dense matrix, after ``mj_forward`` (MuJoCo 4's
    ``mj_fullM(m, d, M)``; MuJoCo 3's ``mj_fullM(m, M, d.qM)``)."""
    M = np.zeros((m.nv, m.nv))
    try:
        mujoco.mj_fullM(m, d, M)
    except TypeError:
        mujoco.mj_fullM(m, M, d.qM)
    return M


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """Reorder a quaternion (or a stack, last axis) from MuJoCo wxyz to Pinocchio xyzw."""
    return np.concatenate([q[..., 1:4], q[..., 0:1]], axis=-1)


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    """Reorder a quaternion (or a stack, last axis) from Pinocchio xyzw to MuJoCo wxyz."""
    return np.concatenate([q[..., 3:4], q[..., 0:3]], axis=-1)


def quat_wxyz_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion in wxyz order."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_wxyz_to_matrices(Q: np.ndarray) -> np.ndarray:
    """Rotation matrices (T x 3 x 3) of unit quaternions (T x 4, wxyz), vectorised."""
    Q = np.asarray(Q, float)
    Q = Q / np.linalg.norm(Q, axis=-1, keepdims=True)
    w, x, y, z = Q[..., 0], Q[..., 1], Q[..., 2], Q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def matrices_to_quat_wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (T x 4, wxyz, w >= 0) of rotation matrices (T x 3 x 3)."""
    R = np.asarray(R, float).reshape(-1, 3, 3)
    out = np.empty((R.shape[0], 4))
    for k in range(R.shape[0]):
        mujoco.mju_mat2Quat(out[k], R[k].ravel())
    out[out[:, 0] < 0] *= -1.0
    return out


def matrix_to_quat_wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (wxyz, w >= 0) of a rotation matrix (Shepperd's method)."""
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


class StateMap:
    """Index maps and conversions between a MuJoCo model that contains the robot and Pinocchio.

    ``qpos_index`` (7 + n) and ``qvel_index`` (6 + n) pick the robot's free joint and its joints,
    in Pinocchio's order, out of the MuJoCo scene's ``qpos``/``qvel``; ``ctrl_index`` (n) maps
    Pinocchio's actuated joints to MuJoCo actuators. Scenes may hold other bodies (the object)
    anywhere in the MuJoCo vectors.
    """

    def __init__(self, qpos_index: np.ndarray, qvel_index: np.ndarray, ctrl_index: np.ndarray) -> None:
        self.qpos_index = np.asarray(qpos_index, dtype=np.intp)
        self.qvel_index = np.asarray(qvel_index, dtype=np.intp)
        self.ctrl_index = np.asarray(ctrl_index, dtype=np.intp)
        self.nq = self.qpos_index.size
        self.nv = self.qvel_index.size
        # the gather that also reorders the quaternion wxyz -> xyzw
        self.gather_q = self.qpos_index[[0, 1, 2, 4, 5, 6, 3, *range(7, self.nq)]]
        self._R = np.zeros(9)
        self._lin = np.zeros(3)

    def to_pinocchio(self, qpos: np.ndarray, qvel: np.ndarray, q_out: np.ndarray, v_out: np.ndarray) -> None:
        """Write Pinocchio's (q, v) from MuJoCo's (qpos, qvel) into preallocated arrays."""
        np.take(qpos, self.gather_q, out=q_out)
        np.take(qvel, self.qvel_index, out=v_out)
        mujoco.mju_quat2Mat(self._R, qpos[self.qpos_index[3:7]])
        mujoco.mju_mulMatTVec3(self._lin, self._R, v_out[0:3])
        v_out[0:3] = self._lin

    def to_mujoco(self, q: np.ndarray, v: np.ndarray, qpos_out: np.ndarray, qvel_out: np.ndarray) -> None:
        """Write the robot's part of MuJoCo's (qpos, qvel) from Pinocchio's (q, v), in place."""
        quat_wxyz = xyzw_to_wxyz(q[3:7])
        qp = q.copy()
        qp[3:7] = quat_wxyz
        qpos_out[self.qpos_index] = qp
        vv = v.copy()
        vv[0:3] = quat_wxyz_to_matrix(quat_wxyz) @ v[0:3]
        qvel_out[self.qvel_index] = vv

    def velocity_transform(self, qpos: np.ndarray) -> np.ndarray:
        """T(q) with v_mj = T v_pin (robot block only): blockdiag(R_WB, I)."""
        T = np.eye(self.nv)
        T[0:3, 0:3] = quat_wxyz_to_matrix(qpos[self.qpos_index[3:7]])
        return T
