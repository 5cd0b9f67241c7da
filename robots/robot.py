"""The Robot wrapper: one MJCF file read by MuJoCo and by Pinocchio, with name maps between them."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from .description import RobotDescription, find_description
from .errors import UnknownNameError, require_positive
from .state import StateMap

OBJECT_FRAME = "object_com"
"""The frame {B} this project adds to every robot model: the CoM of the object resting on the tray."""


@dataclass(frozen=True)
class RobotLimits:
    """Per actuated joint, in Pinocchio's order: position range, speed and torque bounds."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class Robot:
    """A legged manipulator with a tray, built from its :class:`~robots.description.RobotDescription`
    and loaded once from its MJCF into MuJoCo and Pinocchio (the one model file both read).

    ``Robot()`` is the paper's DogBot V4 + arm; ``Robot("b1_z1")`` a shipped robot by name;
    ``Robot(description=load_description(path))`` one's own.

    Attributes: ``description``, ``mj_model`` (robot-only MuJoCo model), ``model``/``data``
    (Pinocchio, the free joint first), ``joint_names`` (actuated joints in Pinocchio's order),
    ``limits``, ``frame_ids`` (feet, tray contact frame and ``object_com``), ``foot_frames``,
    ``tray_frame``, ``mass`` (total robot mass, kg).

    The model is complete once built: ``object_com`` is the frame {B} at the CoM of a cube of side
    ``object_side`` resting centred on the tray (the tray contact frame shifted by side / 2 along its
    normal). The object is not part of the robot's dynamics; {B} is rigidly attached to the tray so
    that its Jacobian maps v to the twist the object has while it does not slide. Nothing changes
    the model afterwards.
    """

    def __init__(self, name: str = "dogbot_arm", object_side: float = 0.08, *,
                 description: RobotDescription | None = None) -> None:
        self.description = desc = description or find_description(name)
        self.name = desc.name
        self.object_side = require_positive("object.side", object_side)
        self.mjcf_path = desc.model
        self.mj_model = mujoco.MjModel.from_xml_path(str(self.mjcf_path))
        self.model = pin.buildModelFromMJCF(str(self.mjcf_path))
        if self.model.names[1] != desc.root_joint or self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise RuntimeError(f"{self.mjcf_path}: the first joint must be the free joint {desc.root_joint!r}")
        self.joint_names = tuple(self.model.names[i] for i in range(2, self.model.njoints))
        self.nv = self.model.nv
        self.nq = self.model.nq
        self.nj = self.nv - 6
        self.leg_names = desc.leg_names
        self.foot_frames = desc.foot_frames
        self.tray_frame = desc.tray.site
        self.leg_joint_index = np.array([self._joint_index(j) for j in desc.leg_joints])
        leg_of = {j: i for i, leg in enumerate(desc.legs) for j in leg.joints}
        self.leg_of_joint = np.array([leg_of.get(j, -1) for j in self.joint_names])
        """Per actuated joint (Pinocchio's order), the index of its leg in the description, -1 for the arm."""
        self.arm_joint_index = np.array([self._joint_index(j) for j in desc.arm.joints])
        self.frame_ids = {f: self._frame_id(f) for f in self.foot_frames + (self.tray_frame,)}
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

    def _joint_index(self, name: str) -> int:
        if name not in self.joint_names:
            raise UnknownNameError(f"joint of {self.description.source or self.name}", name, self.joint_names)
        return self.joint_names.index(name)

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
        tray = self.model.frames[self.frame_ids[self.tray_frame]]
        placement = tray.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, side / 2.0]))
        frame = pin.Frame(OBJECT_FRAME, tray.parentJoint, self.frame_ids[self.tray_frame], placement, pin.FrameType.OP_FRAME)
        return int(self.model.addFrame(frame))

    def state_map(self, mj_model: mujoco.MjModel) -> StateMap:
        """Index maps from a MuJoCo model containing this robot (e.g. a scene) to Pinocchio's order."""
        root_joint = self.description.root_joint
        root = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, root_joint)
        if root < 0:
            raise UnknownNameError("joint", root_joint, [mj_model.joint(i).name for i in range(mj_model.njnt)])
        qpos_idx = list(range(mj_model.jnt_qposadr[root], mj_model.jnt_qposadr[root] + 7))
        qvel_idx = list(range(mj_model.jnt_dofadr[root], mj_model.jnt_dofadr[root] + 6))
        ctrl_idx = []
        for jn in self.joint_names:
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, jn)
            qpos_idx.append(mj_model.jnt_qposadr[jid])
            qvel_idx.append(mj_model.jnt_dofadr[jid])
            ctrl_idx.append(mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, jn))
        return StateMap(np.array(qpos_idx), np.array(qvel_idx), np.array(ctrl_idx))
