"""The robot's start configuration: the legs in the description's standing posture, feet on the
ground, the base at the description's position and heading, and the arm placed (by a small
inverse-kinematics solve of its three ``ik_joints``) so that a cube of side d rests level on the tray
with its CoM at the description's object start (the paper's p_i = (0, -0.7, 0.8) for DogBot)."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from .robot import OBJECT_FRAME, Robot

START_PENETRATION = 5e-4


def start_configuration(robot: Robot, object_pos=None) -> np.ndarray:
    """Pinocchio configuration q (nq,) of the start: base upright at the description's ``base_xy``
    and ``base_yaw``, feet spheres 0.5 mm into z = 0, arm solved so the object's CoM frame {B} (of
    the robot's object side) is at ``object_pos`` (default: the description's) with the tray level;
    the base then moves along x so that {B} is at the object's x."""
    desc = robot.description
    q = pin.neutral(robot.model)
    joints = np.zeros(robot.nj)
    for leg in desc.legs:
        for j, v in zip(leg.joints, leg.standing):
            joints[robot.joint_names.index(j)] = v
    joints[robot.arm_joint_index] = desc.arm.start
    q[7:] = joints
    q[0:2] = desc.start.base_xy
    if desc.start.base_yaw:
        q[3:7] = [0.0, 0.0, np.sin(desc.start.base_yaw / 2.0), np.cos(desc.start.base_yaw / 2.0)]
    q[2] = 0.0
    # feet start 0.5 mm into the floor, so the contacts exist from the first step (a foot in the air
    # at t = 0 would be whipped by the stance torques)
    q[2] = -_lowest_foot_point(robot, q) - START_PENETRATION
    fid = robot.frame_ids[OBJECT_FRAME]
    target = np.asarray(desc.start.object if object_pos is None else object_pos, dtype=float)
    arm = np.array([robot.joint_names.index(j) for j in desc.arm.ik_joints]) + 7
    data = robot.model.createData()

    def residual(x: np.ndarray) -> np.ndarray:
        qq = q.copy()
        qq[arm] = x
        pin.framesForwardKinematics(robot.model, data, qq)
        M = data.oMf[fid]
        return np.concatenate([M.translation[1:] - target[1:], M.rotation[:2, 2]])

    sol = least_squares(residual, q[arm], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    lo, hi = robot.model.lowerPositionLimit[arm], robot.model.upperPositionLimit[arm]
    if np.any(sol.x < lo) or np.any(sol.x > hi):  # the nearest solution leaves the joints' ranges: solve within them
        margin = 1e-3 * (hi - lo)
        x0 = np.clip(q[arm], lo + margin, hi - margin)
        sol = least_squares(residual, x0, bounds=(lo + margin, hi - margin), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if np.max(np.abs(sol.fun)) > 1e-9:
        raise RuntimeError(f"arm start: cannot place the object at {[round(float(x), 6) for x in target]} with the tray level "
                           f"(the best the arm's ik_joints reach leaves {float(np.max(np.abs(sol.fun))):.3f}: m of position or sine of tilt)")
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
    for name in robot.description.foot_geoms:
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)
        z.append(d.geom_xpos[gid, 2] - m.geom_size[gid, 0])
    return float(min(z))
