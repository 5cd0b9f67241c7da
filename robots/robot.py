"""The Robot wrapper: one MJCF file read by MuJoCo and by Pinocchio, with name maps between them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from .errors import UnknownNameError, require_positive
from .state import StateMap

MODEL_DIR = Path(__file__).resolve().parent / "models"
ROBOTS = {"dogbot_arm": MODEL_DIR / "dogbot_arm.xml"}
"""Known robot models by name (DogBot V4 by React Robotics, CC-BY 4.0, with the paper's arm)."""

LEGS = ("fl", "fr", "bl", "br")
"""Leg order used everywhere (front-left, front-right, back-left, back-right; front is +y)."""
LEG_JOINTS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("roll", "pitch", "knee"))
ARM_JOINTS = (
    "shoulder_adduction",
    "shoulder_flexion",
    "humerus_rotation",
    "elbow_flexion",
    "wrist_rotation",
    "wrist_flexion",
)
FOOT_FRAMES = tuple(f"{leg}_foot" for leg in LEGS)
TRAY_FRAME = "tray_top"
OBJECT_FRAME = "object_com"
ROOT_JOINT = "root"


@dataclass(frozen=True)
class RobotLimits:
    """Per actuated joint, in Pinocchio's order: position range, speed and torque bounds."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class Robot:
    """DogBot V4 + arm + tray, loaded once from the MJCF into MuJoCo and Pinocchio.

    Attributes: ``mj_model`` (robot-only MuJoCo model), ``model``/``data`` (Pinocchio, free-flyer
    root named ``root``), ``joint_names`` (actuated joints in Pinocchio's order), ``limits``,
    ``frame_ids`` (feet, tray top and ``object_com``), ``mass`` (total robot mass, kg).

    The model is complete once built: ``object_com`` is the frame {B} at the CoM of a cube of side
    ``object_side`` resting centred on the tray (the tray contact frame shifted by side / 2 along its
    normal). The object is not part of the robot's dynamics; {B} is rigidly attached to the tray so
    that its Jacobian maps v to the twist the object has while it does not slide. Nothing changes
    the model afterwards.
    """

    def __init__(self, name: str = "dogbot_arm", object_side: float = 0.08) -> None:
        if name not in ROBOTS:
            raise UnknownNameError("robot", name, sorted(ROBOTS))
        self.name = name
        self.object_side = require_positive("object.side", object_side)
        self.mjcf_path = ROBOTS[name]
        self.mj_model = mujoco.MjModel.from_xml_path(str(self.mjcf_path))
        self.model = pin.buildModelFromMJCF(str(self.mjcf_path))
        if self.model.names[1] != ROOT_JOINT or self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise RuntimeError(f"{self.mjcf_path}: the first joint must be the free joint {ROOT_JOINT!r}")
        self.joint_names = tuple(self.model.names[i] for i in range(2, self.model.njoints))
        self.nv = self.model.nv
        self.nq = self.model.nq
        self.nj = self.nv - 6
        self.leg_joint_index = np.array([self.joint_names.index(j) for j in LEG_JOINTS])
        self.leg_of_joint = np.array([LEGS.index(j.split("_")[0]) if j in LEG_JOINTS else -1 for j in self.joint_names])
        """Per actuated joint (Pinocchio's order), the index of its leg in LEGS, -1 for the arm."""
        self.arm_joint_index = np.array([self.joint_names.index(j) for j in ARM_JOINTS])
        self.frame_ids = {f: self._frame_id(f) for f in FOOT_FRAMES + (TRAY_FRAME,)}
        self.limits = self._read_limits()
        self.model.lowerPositionLimit[7:] = self.limits.lower
        self.model.upperPositionLimit[7:] = self.limits.upper
        self.model.velocityLimit[6:] = self.limits.velocity
        self.model.effortLimit[6:] = self.limits.effort
        self.frame_ids[OBJECT_FRAME] = self._add_object_frame(self.object_side)
        self.data = self.model.createData()
        self.mass = float(pin.computeTotalMass(self.model))
        self.dof_parent = self._dof_parents()
        """Per velocity dof, its parent dof in the kinematic tree (-1 for the root): parent < child."""

    def _dof_parents(self) -> np.ndarray:
        m = self.model
        parent = np.full(m.nv, -1, dtype=int)
        for j in range(1, m.njoints):
            jm = m.joints[j]
            pj = m.parents[j]
            first = -1 if pj == 0 else m.joints[pj].idx_v + m.joints[pj].nv - 1
            for k in range(jm.nv):
                parent[jm.idx_v + k] = first if k == 0 else jm.idx_v + k - 1
        return parent

    def support(self, frame: str) -> np.ndarray:
        """The velocity dofs that move ``frame`` (a boolean mask over nv): its Jacobian's nonzero columns."""
        m = self.model
        joint = m.frames[self.frame_ids[frame]].parentJoint
        mask = np.zeros(m.nv, dtype=bool)
        k = m.joints[joint].idx_v + m.joints[joint].nv - 1 if joint > 0 else -1
        while k >= 0:
            mask[k] = True
            k = self.dof_parent[k]
        return mask

    def mass_matrix_pattern(self) -> np.ndarray:
        """Where the joint-space mass matrix can be nonzero: between a dof and its ancestors."""
        anc = np.eye(self.nv, dtype=bool)
        for k in range(self.nv):
            i = self.dof_parent[k]
            while i >= 0:
                anc[k, i] = True
                i = self.dof_parent[i]
        return anc | anc.T

    def _frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise UnknownNameError("frame", name, [f.name for f in self.model.frames])
        return int(self.model.getFrameId(name))

    def _read_limits(self) -> RobotLimits:
        m = self.mj_model
        lo, hi, vel, eff = (np.empty(self.nj) for _ in range(4))
        for k, jn in enumerate(self.joint_names):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, jn)
            lo[k], hi[k] = m.jnt_range[jid]
            aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, jn)
            if aid < 0 or m.actuator_trnid[aid, 0] != jid:
                raise RuntimeError(f"{self.mjcf_path}: joint {jn!r} needs a torque actuator of the same name")
            eff[k] = m.actuator_ctrlrange[aid, 1] * m.actuator_gear[aid, 0]
            nid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, f"velocity_limit:{jn}")
            if nid < 0:
                raise RuntimeError(f"{self.mjcf_path}: missing custom numeric 'velocity_limit:{jn}'")
            vel[k] = m.numeric_data[m.numeric_adr[nid]]
        return RobotLimits(lo, hi, vel, eff)

    def _add_object_frame(self, side: float) -> int:
        tray = self.model.frames[self.frame_ids[TRAY_FRAME]]
        placement = tray.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, side / 2.0]))
        frame = pin.Frame(OBJECT_FRAME, tray.parentJoint, self.frame_ids[TRAY_FRAME], placement, pin.FrameType.OP_FRAME)
        return int(self.model.addFrame(frame))

    def state_map(self, mj_model: mujoco.MjModel) -> StateMap:
        """Index maps from a MuJoCo model containing this robot (e.g. a scene) to Pinocchio's order."""
        root = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, ROOT_JOINT)
        if root < 0:
            raise UnknownNameError("joint", ROOT_JOINT, [mj_model.joint(i).name for i in range(mj_model.njnt)])
        qpos_idx = list(range(mj_model.jnt_qposadr[root], mj_model.jnt_qposadr[root] + 7))
        qvel_idx = list(range(mj_model.jnt_dofadr[root], mj_model.jnt_dofadr[root] + 6))
        ctrl_idx = []
        for jn in self.joint_names:
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, jn)
            qpos_idx.append(mj_model.jnt_qposadr[jid])
            qvel_idx.append(mj_model.jnt_dofadr[jid])
            ctrl_idx.append(mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, jn))
        return StateMap(np.array(qpos_idx), np.array(qvel_idx), np.array(ctrl_idx))
