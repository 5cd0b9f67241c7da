"""The robot's start configuration: legs as in the paper's code, feet on the ground, and the arm
placed (by a small inverse-kinematics solve) so that a cube of side d rests level on the tray with
its CoM at p_i = (0, -0.7, 0.8)."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from .robot import OBJECT_FRAME, Robot

# Legs (roll, pitch, knee): the reference start joints, averaged and made left/right symmetric
# (left pitch/knee axes are -x/+x, right ones mirrored, so the same posture has opposite signs).
_LEFT = (0.0, -0.845, -1.626)
_RIGHT = (0.0, 0.845, 1.626)
START_LEGS = {"fl": _LEFT, "bl": _LEFT, "fr": _RIGHT, "br": _RIGHT}
START_ARM = (0.0, -0.4, 0.0, 0.4, 0.0, 0.0)
START_PENETRATION = 5e-4


def start_configuration(robot: Robot, object_pos=(0.0, -0.7, 0.8)) -> np.ndarray:
    """Pinocchio configuration q (nq,) of the start: base upright at x = y = 0, feet spheres
    0.5 mm into z = 0, arm solved so the object's CoM frame {B} (of the robot's object side) is at
    ``object_pos`` with the tray level."""
    q = pin.neutral(robot.model)
    joints = np.zeros(robot.nj)
    for leg, vals in START_LEGS.items():
        for j, v in zip(("roll", "pitch", "knee"), vals):
            joints[robot.joint_names.index(f"{leg}_{j}")] = v
    joints[robot.arm_joint_index] = START_ARM
    q[7:] = joints
    q[2] = 0.0
    # feet start 0.5 mm into the floor, so the contacts exist from the first step (a foot in the air
    # at t = 0 would be whipped by the stance torques)
    q[2] = -_lowest_foot_point(robot, q) - START_PENETRATION
    fid = robot.frame_ids[OBJECT_FRAME]
    target = np.asarray(object_pos, dtype=float)
    arm = robot.arm_joint_index[[1, 3, 5]] + 7  # shoulder_flexion, elbow_flexion, wrist_flexion
    data = robot.model.createData()

    def residual(x: np.ndarray) -> np.ndarray:
        qq = q.copy()
        qq[arm] = x
        pin.framesForwardKinematics(robot.model, data, qq)
        M = data.oMf[fid]
        return np.concatenate([M.translation[1:] - target[1:], M.rotation[:2, 2]])

    sol = least_squares(residual, q[arm], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if np.max(np.abs(sol.fun)) > 1e-9:
        raise RuntimeError(f"arm start: cannot place the object at {tuple(target)} (residual {sol.fun})")
    q[arm] = sol.x
    q[0] = target[0] - (_frame_position(robot, q, OBJECT_FRAME)[0] - q[0])
    return q


def _frame_position(robot: Robot, q: np.ndarray, frame: str) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.model.getFrameId(frame)].translation.copy()


def _lowest_foot_point(robot: Robot, q: np.ndarray) -> float:
    """Lowest z of the foot spheres (MuJoCo geometry) at configuration q."""
    m = robot.mj_model
    d = mujoco.MjData(m)
    smap = robot.state_map(m)
    smap.to_mujoco(q, np.zeros(robot.nv), d.qpos, d.qvel)
    mujoco.mj_kinematics(m, d)
    z = []
    for leg in START_LEGS:
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot")
        z.append(d.geom_xpos[gid, 2] - m.geom_size[gid, 0])
    return float(min(z))
