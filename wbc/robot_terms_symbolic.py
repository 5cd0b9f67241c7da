"""Robot terms of the QP as CasADi expressions of Pinocchio's state (q, v): ``controller.terms = "symbolic"``.

The same blocks as :mod:`wbc.robot_terms` (:data:`~wbc.robot_terms.TERM_BLOCKS`, same frames, same
conventions), built symbolically once by one of two libraries:

- ``pinocchio.casadi`` when it is importable (e.g. a conda-forge Pinocchio): the numeric path's
  calls, made on Pinocchio's CasADi-scalar model;
- otherwise ``adam-robotics[casadi]`` (PyPI), reading the same MuJoCo model
  (``KinDynComputations.from_mujoco_model``) with the body-fixed velocity representation, which
  is Pinocchio's free-flyer convention (base twist in the base frame).

The two libraries differ from Pinocchio in state conventions; :func:`adam_state` converts in one
place: Pinocchio's q = [p_W; quaternion (x, y, z, w); joints] becomes adam's 4 x 4 base transform
and joint vector, and v = [v_B; omega_B; q_dot] is adam's body-fixed base velocity as it is. Only
the centroidal momentum matrix is taken in adam's mixed representation (base velocity
[p_dot_W; omega_W]), with v mapped by :func:`mixed_base_velocity`.

adam knows bodies (links), not Pinocchio's operational frames (the foot contact points, the tray
top, the object CoM frame {B}); those are a link plus a constant offset read from the Pinocchio
model built from the same file, and the offset is applied here: LOCAL Jacobians and spatial
accelerations move with the adjoint of the offset, the feet's world-aligned point Jacobians and
classical accelerations are formed from the link's LOCAL quantities.
"""

from __future__ import annotations

import hashlib
import importlib.util
import logging
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin

from robots import OBJECT_FRAME, Robot

from .codegen import BufferedFunction, indexed_library, resolve_mode
from .robot_terms import TERM_BLOCKS, TermVector
from .symbolic import quat_wxyz_to_matrix

log = logging.getLogger(__name__)

BACKENDS = ("pinocchio.casadi", "adam")


def available_backend() -> str:
    """The symbolic library used: ``pinocchio.casadi`` when importable, else ``adam``."""
    if _has_pinocchio_casadi():
        return "pinocchio.casadi"
    if not has_symbolic_library():
        raise ImportError("controller.terms = 'symbolic' needs pinocchio.casadi or adam-robotics[casadi] "
                          "(pip install 'adam-robotics[casadi]')")
    return "adam"


def has_symbolic_library() -> bool:
    """Whether pinocchio.casadi or adam can build the symbolic terms here."""
    return _has_pinocchio_casadi() or importlib.util.find_spec("adam") is not None


def _has_pinocchio_casadi() -> bool:
    try:
        return importlib.util.find_spec("pinocchio.casadi") is not None
    except ImportError:
        return False


def describe_backend(name: str) -> str:
    """The backend as the run summary states it (says why adam was chosen)."""
    return name if name == "pinocchio.casadi" else "adam (pinocchio.casadi is not importable)"


def _skew(r: ca.SX | np.ndarray) -> ca.SX:
    return ca.vertcat(ca.horzcat(0, -r[2], r[1]), ca.horzcat(r[2], 0, -r[0]), ca.horzcat(-r[1], r[0], 0))


def base_rotation(q: ca.SX) -> ca.SX:
    """The base rotation matrix of Pinocchio's q (quaternion stored as x, y, z, w in q[3:7])."""
    return quat_wxyz_to_matrix(ca.vertcat(q[6], q[3], q[4], q[5]))


def adam_state(q: ca.SX, v: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """Pinocchio (q, v) -> adam's (base transform w_H_B, joint positions, base velocity, joint velocities).

    Pinocchio stores the base quaternion as (x, y, z, w); the base velocity is body-fixed in both.
    """
    R = base_rotation(q)
    H = ca.vertcat(ca.horzcat(R, q[:3]), ca.horzcat(0, 0, 0, 1))
    return H, q[7:], v[:6], v[6:]


def mixed_base_velocity(R_base: ca.SX, v: ca.SX) -> ca.SX:
    """Body-fixed v = [v_B; omega_B; q_dot] -> mixed [R v_B; R omega_B; q_dot]."""
    return ca.vertcat(ca.mtimes(R_base, v[:3]), ca.mtimes(R_base, v[3:6]), v[6:])


def frame_offsets(robot: Robot) -> dict[str, tuple[str, pin.SE3]]:
    """For the feet and {B}: (the body the frame is fixed to, the frame's pose in that body)."""
    m = robot.model
    out = {}
    for name in robot.foot_frames + (OBJECT_FRAME,):
        frame = m.frames[robot.frame_ids[name]]
        body = frame
        while body.type != pin.FrameType.BODY:
            body = m.frames[body.parentFrame]
        out[name] = (body.name, body.placement.inverse() * frame.placement)
    return out


def _adam_blocks(robot: Robot, q: ca.SX, v: ca.SX) -> dict[str, ca.SX]:
    from adam.casadi import KinDynComputations
    from adam.core.constants import Representations

    gravity = np.concatenate([robot.model.gravity.linear, np.zeros(3)])
    kd = KinDynComputations.from_mujoco_model(robot.mj_model, joints_name_list=list(robot.joint_names), gravity=gravity)
    H, s, vb, ds = adam_state(q, v)
    R_base = H[:3, :3]
    kd.set_frame_velocity_representation(Representations.MIXED_REPRESENTATION)
    A_g = kd.centroidal_momentum_matrix(H, s)  # momentum about the CoM, world-aligned
    kd.set_frame_velocity_representation(Representations.BODY_FIXED_REPRESENTATION)
    out = {"M": kd.mass_matrix(H, s), "h": kd.bias_force(H, s, vb, ds)}
    # a rigid rotation about the CoM has no linear part in mixed coordinates' angular momentum row:
    # h_ang = A_g[3:, 3:6] omega_W, so that block is the composite inertia about the CoM (ccrba's Ig)
    out["I_com"] = A_g[3:6, 3:6]
    out["com"] = kd.CoM_position(H, s)
    out["vcom"] = ca.mtimes(A_g[:3, :], mixed_base_velocity(R_base, v)) / kd.get_total_mass()

    def link(name):
        T = kd.forward_kinematics(name, H, s)
        J = kd.jacobian(name, H, s)  # LOCAL (body-fixed) 6 x nv
        drift = ca.mtimes(kd.jacobian_dot(name, H, s, vb, ds), v)  # LOCAL spatial acceleration at a = 0
        return T[:3, :3], T[:3, 3], J, drift

    J_feet, drift_feet, p_feet, v_feet = [], [], [], []
    offsets = frame_offsets(robot)
    for foot in robot.foot_frames:
        body, off = offsets[foot]
        R, p, J, drift = link(body)
        r = off.translation
        J_point = ca.mtimes(R, J[:3, :] - ca.mtimes(_skew(r), J[3:, :]))
        V = ca.mtimes(J, v)
        w, v_r = V[3:], V[:3] + ca.cross(V[3:], ca.DM(r))
        a_r = drift[:3] + ca.cross(drift[3:], ca.DM(r))
        J_feet.append(J_point)
        drift_feet.append(ca.mtimes(R, a_r + ca.cross(w, v_r)))  # classical acceleration of the point
        p_feet.append(p + ca.mtimes(R, ca.DM(r)))
        v_feet.append(ca.mtimes(J_point, v))
    out.update(J_feet=ca.vertcat(*J_feet), drift_feet=ca.vertcat(*drift_feet),
               p_feet=ca.horzcat(*p_feet), v_feet=ca.horzcat(*v_feet))
    body, off = offsets[OBJECT_FRAME]
    R, p, J, drift = link(body)
    Ad_inv = ca.DM(off.inverse().action)  # LOCAL twists and spatial accelerations of the body -> {B}
    out["J_obj"] = ca.mtimes(Ad_inv, J)
    out["drift_obj"] = ca.mtimes(Ad_inv, drift)
    out["V_obj"] = ca.mtimes(out["J_obj"], v)
    out["R_obj"] = ca.mtimes(R, ca.DM(off.rotation))
    out["p_obj"] = p + ca.mtimes(R, ca.DM(off.translation))
    return out


def _pinocchio_casadi_blocks(robot: Robot, q: ca.SX, v: ca.SX) -> dict[str, ca.SX]:
    """The numeric path's Pinocchio calls on the CasADi-scalar model (pinocchio.casadi)."""
    import pinocchio.casadi as cpin

    model = cpin.Model(robot.model)
    data = model.createData()
    LWA, LOCAL = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED, pin.ReferenceFrame.LOCAL
    out = {}
    cpin.crba(model, data, q)
    out["M"] = data.M
    out["h"] = cpin.nonLinearEffects(model, data, q, v)
    cpin.ccrba(model, data, q, v)
    out["com"], out["vcom"], out["I_com"] = data.com[0], data.vcom[0], data.Ig.inertia
    cpin.computeJointJacobians(model, data, q)
    cpin.forwardKinematics(model, data, q, v, ca.SX.zeros(robot.nv))
    cpin.updateFramePlacements(model, data)
    J_feet, drift_feet, p_feet, v_feet = [], [], [], []
    for foot in robot.foot_frames:
        fid = robot.frame_ids[foot]
        J_feet.append(cpin.getFrameJacobian(model, data, fid, LWA)[:3, :])
        drift_feet.append(cpin.getFrameClassicalAcceleration(model, data, fid, LWA).linear)
        p_feet.append(data.oMf[fid].translation)
        v_feet.append(cpin.getFrameVelocity(model, data, fid, LWA).linear)
    out.update(J_feet=ca.vertcat(*J_feet), drift_feet=ca.vertcat(*drift_feet),
               p_feet=ca.horzcat(*p_feet), v_feet=ca.horzcat(*v_feet))
    o = robot.frame_ids[OBJECT_FRAME]
    out["J_obj"] = cpin.getFrameJacobian(model, data, o, LOCAL)
    out["drift_obj"] = cpin.getFrameAcceleration(model, data, o, LOCAL).vector
    out["V_obj"] = cpin.getFrameVelocity(model, data, o, LOCAL).vector
    out["R_obj"], out["p_obj"] = data.oMf[o].rotation, data.oMf[o].translation
    return out


def mass_matrix_rate(M: ca.SX, q: ca.SX, v: ca.SX) -> ca.SX:
    """dM/dt v for the mass matrix expression M(q): the directional derivative of M(q) w along the
    joint rates (w = v held fixed). In the body-fixed base velocity M depends on the joints only,
    so the base's part of q (position, quaternion) moves nothing."""
    w = ca.SX.sym("w", v.numel())
    q_dot = ca.vertcat(ca.SX.zeros(7), v[6:])
    Mdot_w = ca.jtimes(ca.mtimes(M, w), q, q_dot)
    return ca.substitute(Mdot_w, w, v)


_BUILT: dict[str, ca.Function] = {}
"""The terms functions built in this process, by :func:`model_key` (a campaign's warmed worker
server builds them once; every run forked from it finds them here)."""


def model_key(robot: Robot, backend: str) -> str:
    """What a terms function depends on: the Pinocchio model as built (joints, inertias, frames, the
    object frame of this object side, gravity), the model file adam reads, the description's frame
    and joint names, and the backend."""
    h = hashlib.sha256(robot.model.saveToString().encode())
    h.update(Path(robot.mjcf_path).read_bytes())
    h.update(repr((robot.joint_names, robot.foot_frames, robot.tray_frame, backend)).encode())
    return h.hexdigest()


def build_terms_function(robot: Robot, backend: str | None = None) -> tuple[ca.Function, str]:
    """``robot_terms(q, v) -> terms``: the blocks of TERM_BLOCKS, each column-major, concatenated in
    order; built once per :func:`model_key` in a process (CasADi functions are immutable)."""
    backend = backend or available_backend()
    if backend not in BACKENDS:
        raise ValueError(f"symbolic backend {backend!r} is not one of {BACKENDS}")
    key = model_key(robot, backend)
    if key not in _BUILT:
        _BUILT[key] = _terms_function(robot, backend)
    return _BUILT[key], backend


def _terms_function(robot: Robot, backend: str) -> ca.Function:
    q, v = ca.SX.sym("q", robot.nq), ca.SX.sym("v", robot.nv)
    blocks = (_pinocchio_casadi_blocks if backend == "pinocchio.casadi" else _adam_blocks)(robot, q, v)
    R_base = base_rotation(q)
    blocks.update(R_base=R_base, omega_base=ca.mtimes(R_base, v[3:6]), v=v, q_j=q[7:], v_j=v[6:],
                  Mdot_v=mass_matrix_rate(ca.SX(blocks["M"]), q, v))
    terms = ca.vertcat(*[ca.vec(ca.SX(blocks[name])) for name in TERM_BLOCKS])
    return ca.Function("robot_terms", [q, v], [ca.densify(ca.cse(terms))], ["q", "v"], ["terms"])


_GRAPH_SOURCES = ("robot_terms_symbolic.py", "robot_terms.py", "symbolic.py")
"""The modules whose code makes the terms' expression graph (the blocks, their order, the state maps)."""


def terms_index(robot: Robot, backend: str) -> str:
    """What the compiled terms function is built from, for the compile cache's index
    (:func:`~wbc.codegen.indexed_library`): :func:`model_key`, the code of the modules that make the
    graph, and the versions of CasADi, NumPy, MuJoCo (adam reads the model MuJoCo compiles from the
    file that :func:`model_key` hashes) and the backend library."""
    from importlib.metadata import PackageNotFoundError, version

    import mujoco

    h = hashlib.sha256(model_key(robot, backend).encode())
    for name in _GRAPH_SOURCES:
        h.update(Path(__file__).with_name(name).read_bytes())
    try:
        library = version("adam-robotics") if backend == "adam" else pin.__version__
    except PackageNotFoundError:
        library = "?"
    h.update(repr((ca.__version__, np.__version__, mujoco.__version__, library)).encode())
    return h.hexdigest()


class SymbolicRobotTerms(TermVector):
    """The terms from a compiled CasADi function of (q, v): the same blocks and :attr:`vector` layout
    as :class:`~wbc.robot_terms.RobotTerms`; the function writes straight into :attr:`vector`.

    A start that finds this robot's optimised library in the compile cache's index
    (:func:`terms_index`) loads it without building the expression graph (about a second of
    adam's symbolic algorithms); :attr:`function` builds the graph when it is asked for."""

    mode = "symbolic"

    def __init__(self, robot: Robot, codegen: str = "auto") -> None:
        super().__init__(robot.nv)
        self.robot = robot
        self._backend_name = available_backend()
        self.backend = describe_backend(self._backend_name)
        self._function: ca.Function | None = None
        log.info("symbolic robot terms from %s", self.backend)
        index = terms_index(robot, self._backend_name)
        library = indexed_library("robot_terms", index) if resolve_mode(codegen) == "jit" else None
        try:
            self.compiled = None if library is None else BufferedFunction.from_library(
                library, "robot_terms", outputs=[self.vector], cannot_fail=True)
        except RuntimeError:  # recorded but unloadable: built and compiled as on a first start
            self.compiled = None
        if self.compiled is None:
            self.compiled = BufferedFunction(self.function, codegen, outputs=[self.vector], background=True, index=index)
        self._q, self._v = self.compiled.inputs

    @property
    def function(self) -> ca.Function:
        """``robot_terms(q, v) -> terms``, the symbolic function (:func:`build_terms_function`)."""
        if self._function is None:
            self._function = build_terms_function(self.robot, self._backend_name)[0]
        return self._function

    @property
    def compile_time_s(self) -> float:
        """Seconds the compiled function took to build (it compiles in the background: the first
        :meth:`update` waits for it)."""
        self.compiled.wait()
        return self.compiled.compile_time_s

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate all terms at (q, v) into :attr:`vector`."""
        self._q[:] = q
        self._v[:] = v
        self.compiled()
