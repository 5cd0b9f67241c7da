"""MuJoCo scenes built with MjSpec around the robot-only MJCF: ``stand``, ``walk`` and ``course``.

Each scene adds a ground plane, lights, the object (a cube of side d, mass m on a free joint) resting
on the tray, and for ``course`` the paper's blocks and wall (:mod:`robots.course`). The tray/object
friction is exactly mu through an explicit contact ``<pair>`` (MuJoCo would otherwise take the larger
of the two geoms' frictions); the robot's geoms have a negligible friction so that foot/ground
contacts take the ground's or the block's value. Global options: elliptic friction cones,
impratio 10, 1 ms time step.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .course import Course, paper_course
from .errors import ParameterError, UnknownNameError, require_positive
from .robot import LEGS, Robot
from .start import start_configuration

SCENES = ("stand", "walk", "course")
TRAY_HALF_SIDE = 0.1
OBJECT_BODY = "object"
OBJECT_JOINT = "object_root"
OBJECT_START_PENETRATION = 1e-4
TRAY_CONTACT_TIMECONST = 0.002
"""Time constant (s) of the tray/object contact, used as max(this, 2 time steps) (MuJoCo's
stability limit). MuJoCo's default 0.02 s lets a cube rock on its corners at ~8 Hz when the tray
accelerates; at 0.005 s the residual sub-0.01-degree rocking at every footstep still "walks" the
cube across the tray at ~0.13 mm/s (3.3 mm over the default course, 5.1 mm for the 6 cm cube,
whatever mu, time step, solimp or noslip iterations); at 0.002 s that creep drops about fourfold."""

# collision bits: robot geoms have contype 2 / conaffinity 1 (no self-collision); world geoms 1 / 2;
# the object 1 / 1 (touches the world and the robot, the tray only through the explicit pair).
_WORLD_CONTYPE, _WORLD_CONAFFINITY = 1, 2


@dataclass(frozen=True)
class ObjectSpec:
    """The transported cube: mass m (kg), tray/object friction mu, side d (m)."""

    mass: float = 0.3
    friction: float = 0.7
    side: float = 0.08

    def __post_init__(self) -> None:
        require_positive("object.mass", self.mass)
        require_positive("object.friction", self.friction)
        require_positive("object.side", self.side)
        if self.side > 2 * TRAY_HALF_SIDE:
            raise ParameterError("object.side", self.side, f"a side <= {2 * TRAY_HALF_SIDE} m (the tray is 0.2 x 0.2 m)")

    @property
    def inertia(self) -> float:
        """Principal moment of inertia of the homogeneous cube, m d^2 / 6 (kg m^2)."""
        return self.mass * self.side**2 / 6.0


@dataclass
class Scene:
    """A compiled scene: MuJoCo model and data at the start state, plus what the scene is made of."""

    name: str
    model: mujoco.MjModel
    data: mujoco.MjData
    robot: Robot
    obj: ObjectSpec
    course: Course
    q_start: np.ndarray
    object_qpos: int
    object_qvel: int
    object_body: int
    tray_geom: int
    object_geom: int
    foot_geoms: np.ndarray
    wall_geoms: np.ndarray
    block_geoms: dict[str, int]

    frozen: bool = False

    def reset(self) -> None:
        """Put the robot in its start configuration and the object at rest on the tray."""
        mujoco.mj_resetData(self.model, self.data)
        if not self.frozen:
            smap = self.robot.state_map(self.model)
            smap.to_mujoco(self.q_start, np.zeros(self.robot.nv), self.data.qpos, self.data.qvel)
        mujoco.mj_kinematics(self.model, self.data)
        sid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, "tray_top")
        R = self.data.site_xmat[sid].reshape(3, 3)
        # 0.1 mm into the tray, so the tray/object contact exists from the first step
        p = self.data.site_xpos[sid] + R @ np.array([0.0, 0.0, self.obj.side / 2.0 - OBJECT_START_PENETRATION])
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R.ravel())
        self.data.qpos[self.object_qpos : self.object_qpos + 3] = p
        self.data.qpos[self.object_qpos + 3 : self.object_qpos + 7] = quat
        mujoco.mj_forward(self.model, self.data)


def build_scene(
    name: str = "stand",
    obj: ObjectSpec | None = None,
    *,
    ground_friction: float = 1.0,
    timestep: float = 0.001,
    lintel_height: float = 0.65,
    freeze_robot: bool = False,
    robot: Robot | None = None,
    walk_length: float = 0.0,
) -> Scene:
    """Build scene ``name`` with the object ``obj`` on the tray.

    ``walk_length`` (m, ``walk`` only): how far the object travels along -y; 0 keeps the course's
    start-to-goal distance.
    ``freeze_robot`` welds every robot body in its start pose (no joints, no actuators): a static
    tray for tests of the contact model. ``lintel_height`` changes the course's gap height.
    """
    if name not in SCENES:
        raise UnknownNameError("scene", name, SCENES)
    obj = obj or ObjectSpec()
    require_positive("scene.ground_friction", ground_friction)
    require_positive("sim.timestep", timestep)
    robot = robot or Robot()
    course = paper_course(lintel_height) if name == "course" else Course()
    goal = course.object_goal
    if name == "walk" and walk_length > 0:
        goal = (course.object_start[0], course.object_start[1] - walk_length, course.object_start[2])
    course = Course(course.blocks, course.wall, ground_friction, course.object_start, goal)
    q0 = start_configuration(robot, obj.side, course.object_start)

    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    spec.modelname = f"{robot.name}_{name}"
    spec.option.timestep = timestep
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    if freeze_robot:
        _freeze(spec, robot, q0)
    _add_world(spec, course)
    _add_object(spec, obj)
    pair = spec.add_pair()
    pair.geomname1, pair.geomname2 = "tray", OBJECT_BODY
    pair.condim = 3
    pair.friction = [obj.friction, obj.friction, 0.005, 0.0001, 0.0001]
    pair.solref = [max(TRAY_CONTACT_TIMECONST, 2.0 * timestep), 1.0]
    excl = spec.add_exclude()
    excl.bodyname1, excl.bodyname2 = "tray", OBJECT_BODY
    model = spec.compile()
    data = mujoco.MjData(model)

    gid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
    oj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, OBJECT_JOINT)
    wall = [i for i in range(model.ngeom) if (model.geom(i).name or "").startswith("wall")]
    scene = Scene(
        name=name,
        model=model,
        data=data,
        robot=robot,
        obj=obj,
        course=course,
        q_start=q0,
        object_qpos=int(model.jnt_qposadr[oj]),
        object_qvel=int(model.jnt_dofadr[oj]),
        object_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, OBJECT_BODY),
        tray_geom=gid("tray"),
        object_geom=gid(OBJECT_BODY),
        foot_geoms=np.array([gid(f"{leg}_foot") for leg in LEGS]),
        wall_geoms=np.array(wall, dtype=int),
        block_geoms={b.name: gid(b.name) for b in course.blocks},
    )
    scene.frozen = freeze_robot
    scene.reset()
    return scene


def _freeze(spec: mujoco.MjSpec, robot: Robot, q: np.ndarray) -> None:
    """Bake configuration q into the body offsets, then delete the robot's joints and actuators."""
    m = robot.mj_model
    d = mujoco.MjData(m)
    robot.state_map(m).to_mujoco(q, np.zeros(robot.nv), d.qpos, d.qvel)
    mujoco.mj_kinematics(m, d)
    for b in range(1, m.nbody):
        parent = m.body_parentid[b]
        Rp = d.xmat[parent].reshape(3, 3)
        rel_R = Rp.T @ d.xmat[b].reshape(3, 3)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, rel_R.ravel())
        body = spec.body(m.body(b).name)
        body.pos = Rp.T @ (d.xpos[b] - d.xpos[parent])
        body.quat = quat
    for act in list(spec.actuators):
        spec.delete(act)
    for j in list(spec.joints):
        spec.delete(j)


def _add_world(spec: mujoco.MjSpec, course: Course) -> None:
    wb = spec.worldbody
    tex = spec.add_texture()
    tex.name, tex.type, tex.builtin = "grid", mujoco.mjtTexture.mjTEXTURE_2D, mujoco.mjtBuiltin.mjBUILTIN_CHECKER
    tex.width = tex.height = 512
    tex.rgb1, tex.rgb2 = [0.82, 0.82, 0.8], [0.7, 0.7, 0.68]
    mat = spec.add_material()
    mat.name = "grid"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    mat.texrepeat = [8, 8]
    light = wb.add_light()
    light.pos, light.dir = [0, -2, 4], [0, 0.3, -1]
    light.diffuse = [0.8, 0.8, 0.8]
    floor = wb.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [6, 6, 0.05]
    floor.pos = [0, -2, 0]
    floor.material = "grid"
    _world_geom(floor, course.ground_friction)
    for b in course.blocks:
        g = wb.add_geom()
        g.name = b.name
        if b.shape == "disc":
            g.type, g.size = mujoco.mjtGeom.mjGEOM_CYLINDER, [b.size[0], b.height / 2.0, 0]
        else:
            g.type, g.size = mujoco.mjtGeom.mjGEOM_BOX, [b.size[0] / 2.0, b.size[1] / 2.0, b.height / 2.0]
        g.pos = [b.center[0], b.center[1], b.height / 2.0]
        g.rgba = {0.4: [0.2, 0.3, 0.9, 1], 0.6: [0.2, 0.7, 0.3, 1], 0.8: [0.85, 0.2, 0.2, 1]}.get(b.friction, [0.5, 0.5, 0.5, 1])
        _world_geom(g, b.friction)
    if course.wall is not None:
        w = course.wall
        pillar = w.half_length - w.gap_width / 2.0
        for k, sx in enumerate((-1.0, 1.0)):
            g = wb.add_geom()
            g.name = f"wall_pillar_{k}"
            g.type, g.size = mujoco.mjtGeom.mjGEOM_BOX, [pillar / 2.0, w.depth / 2.0, w.height / 2.0]
            g.pos = [w.gap_center_x + sx * (w.gap_width / 2.0 + pillar / 2.0), w.y_center, w.height / 2.0]
            g.rgba = [0.85, 0.8, 0.7, 1]
            _world_geom(g, 1.0)
        g = wb.add_geom()
        g.name = "wall_lintel"
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [w.gap_width / 2.0, w.depth / 2.0, (w.height - w.gap_height) / 2.0]
        g.pos = [w.gap_center_x, w.y_center, (w.height + w.gap_height) / 2.0]
        g.rgba = [0.85, 0.8, 0.7, 1]
        _world_geom(g, 1.0)


def _world_geom(g, friction: float) -> None:
    g.contype, g.conaffinity = _WORLD_CONTYPE, _WORLD_CONAFFINITY
    g.friction = [friction, 0.005, 0.0001]
    g.condim = 3


def _add_object(spec: mujoco.MjSpec, obj: ObjectSpec) -> None:
    body = spec.worldbody.add_body()
    body.name = OBJECT_BODY
    body.mass = obj.mass
    body.inertia = [obj.inertia] * 3
    body.explicitinertial = True
    j = body.add_freejoint()
    j.name = OBJECT_JOINT
    g = body.add_geom()
    g.name = OBJECT_BODY
    g.type, g.size = mujoco.mjtGeom.mjGEOM_BOX, [obj.side / 2.0] * 3
    g.rgba = [0.9, 0.1, 0.1, 1]
    g.contype, g.conaffinity = 1, 1
    g.friction = [obj.friction, 0.005, 0.0001]
    g.condim = 3
