"""MuJoCo scenes built with MjSpec around the robot-only MJCF: ``stand``, ``walk`` and ``course``.

Each scene adds a ground plane, lights, the object (a cube of side d, mass m on a free joint) resting
on the tray, and for ``course`` the paper's blocks and wall (:mod:`robots.course`). The tray/object
friction is exactly mu through an explicit contact ``<pair>`` (MuJoCo would otherwise take the larger
of the two geoms' frictions); the robot's geoms have a negligible friction so that foot/ground
contacts take the ground's or the block's value. Global options: elliptic friction cones,
impratio 10, 1 ms time step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from .course import TRAIL_MARGIN, Course, course_for
from .errors import UnknownNameError, WaiterError, require_positive
from .object import ObjectSpec
from .robot import Robot
from .start import start_configuration

SCENES = ("stand", "walk", "course")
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
    tray_site: int
    """The tray contact frame (the description's ``tray.site``)."""
    trunk_body: int
    base_qpos: int
    """Address of the robot's free joint in qpos (position, then the wxyz quaternion)."""
    touch_sensors: slice
    """sensordata of the feet's contact sensors: per foot, CONTACT_SLOTS x (found, normal x, y, z)."""
    wall_sensors: slice
    """sensordata of the wall's contact sensors (found counts); empty without a wall."""
    tray_sensor: slice
    """sensordata of the tray/object contact sensor (TRAY_CONTACT_SLOTS x 13)."""

    frozen: bool = False

    def reset(self) -> None:
        """Put the robot in its start configuration and the object at rest on the tray."""
        mujoco.mj_resetData(self.model, self.data)
        if not self.frozen:
            smap = self.robot.state_map(self.model)
            smap.to_mujoco(self.q_start, np.zeros(self.robot.nv), self.data.qpos, self.data.qvel)
        mujoco.mj_kinematics(self.model, self.data)
        R = self.data.site_xmat[self.tray_site].reshape(3, 3)
        # 0.1 mm into the tray, so the tray/object contact exists from the first step
        p = self.data.site_xpos[self.tray_site] + R @ np.array([0.0, 0.0, self.obj.side / 2.0 - OBJECT_START_PENETRATION])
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
    lintel_height: float | None = None,
    freeze_robot: bool = False,
    robot: Robot | None = None,
    walk_length: float = 0.0,
) -> Scene:
    """Build scene ``name`` with the object ``obj`` on the tray.

    ``walk_length`` (m, ``walk`` only): how far the object travels along -y; 0 keeps the course's
    start-to-goal distance.
    ``freeze_robot`` welds every robot body in its start pose (no joints, no actuators): a static
    tray for tests of the contact model. ``lintel_height`` changes the course's gap height (default:
    the robot's, :func:`robots.course.course_for`). ``robot``: any robot (default: DogBot + arm).
    """
    if name not in SCENES:
        raise UnknownNameError("scene", name, SCENES)
    obj = obj or ObjectSpec()
    require_positive("scene.ground_friction", ground_friction)
    require_positive("sim.timestep", timestep)
    robot = robot or Robot(object_side=obj.side)
    if abs(robot.object_side - obj.side) > 1e-12:
        raise WaiterError(f"the robot model was built for an object of side {robot.object_side} m, the scene's object has "
                          f"side {obj.side} m: build Robot(object_side={obj.side})")
    desc = robot.description
    course = course_for(desc.start.object, lintel_height, obstacles=name == "course")
    goal = course.object_goal
    if name == "walk" and walk_length > 0:
        goal = (course.object_start[0], course.object_start[1] - walk_length, course.object_start[2])
    course = dataclasses.replace(course, ground_friction=ground_friction, object_goal=goal)
    q0 = start_configuration(robot, course.object_start)
    if course.wall is not None:
        from .check import highest_part_above_object, trailing_reach

        high = highest_part_above_object(robot, q0, obj.side)
        if high is not None:
            raise WaiterError(f"robot {robot.name!r} cannot pass the course's lintel: its {high[0]!r} stands at {high[1]:.3f} m, "
                              f"above the object's top ({high[2]:.3f} m), and the lintel is laid {course.wall.gap_height:.3f} m "
                              "high from the object's start height; the walk scenario has no wall")
        trail = trailing_reach(robot, q0, course.wall.gap_height - TRAIL_MARGIN,
                               np.subtract(course.object_goal, course.object_start))
        if trail is not None:
            course = dataclasses.replace(course, trail=round(trail[0], 6))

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
    pair.geomname1, pair.geomname2 = desc.tray.geom, OBJECT_BODY
    pair.condim = 3
    pair.friction = [obj.friction, obj.friction, 0.005, 0.0001, 0.0001]
    pair.solref = [max(TRAY_CONTACT_TIMECONST, 2.0 * timestep), 1.0]
    excl = spec.add_exclude()
    excl.bodyname1, excl.bodyname2 = desc.tray.body, OBJECT_BODY
    _add_contact_sensors(spec, course, robot)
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
        tray_geom=gid(desc.tray.geom),
        object_geom=gid(OBJECT_BODY),
        foot_geoms=np.array([gid(g) for g in desc.foot_geoms]),
        wall_geoms=np.array(wall, dtype=int),
        block_geoms={b.name: gid(b.name) for b in course.blocks},
        tray_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, desc.tray.site),
        trunk_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, desc.trunk),
        base_qpos=int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, desc.root_joint)]),
        touch_sensors=_sensor_span(model, [f"touch_{leg}" for leg in desc.leg_names]),
        wall_sensors=_sensor_span(model, [f"touch_wall_{k}" for k in range(3)] if course.wall is not None else []),
        tray_sensor=_sensor_span(model, ["tray_contact"]),
    )
    scene.frozen = freeze_robot
    scene.reset()
    return scene


CONTACT_SLOTS = 4
"""Contacts a foot's contact sensor reports (every one is checked)."""
TRAY_CONTACT_SLOTS = 8
"""Tray/object contacts the tray sensor reports: per contact (count, force in the contact frame,
position, normal from the object to the tray, first tangent)."""


def _add_contact_sensors(spec: mujoco.MjSpec, course: Course, robot: Robot) -> None:
    """MuJoCo contact sensors: per foot, its contacts with the world's geoms (floor, blocks) and their
    normals, and per wall part whether anything touches it (both evaluated with the collision
    detection, in mj_step1); the tray/object contacts with their forces (after the constraint solve)."""
    F = mujoco.mjtConDataField
    for leg in robot.description.legs:
        s = spec.add_sensor()
        s.name, s.type = f"touch_{leg.name}", mujoco.mjtSensor.mjSENS_CONTACT
        s.objtype, s.objname = mujoco.mjtObj.mjOBJ_GEOM, leg.foot_geom
        s.reftype, s.refname = mujoco.mjtObj.mjOBJ_BODY, "world"
        s.intprm[0] = (1 << int(F.mjCONDATA_FOUND)) | (1 << int(F.mjCONDATA_NORMAL))
        s.intprm[1], s.intprm[2] = 0, CONTACT_SLOTS
    s = spec.add_sensor()  # evaluated after the constraint solve: the forces of the step just taken
    s.name, s.type = "tray_contact", mujoco.mjtSensor.mjSENS_CONTACT
    s.objtype, s.objname = mujoco.mjtObj.mjOBJ_GEOM, OBJECT_BODY
    s.reftype, s.refname = mujoco.mjtObj.mjOBJ_GEOM, robot.description.tray.geom
    s.intprm[0] = sum(1 << int(f) for f in (F.mjCONDATA_FOUND, F.mjCONDATA_FORCE, F.mjCONDATA_POS, F.mjCONDATA_NORMAL,
                                             F.mjCONDATA_TANGENT))
    s.intprm[1], s.intprm[2] = 0, TRAY_CONTACT_SLOTS
    if course.wall is not None:
        for k, name in enumerate(("wall_pillar_0", "wall_pillar_1", "wall_lintel")):
            s = spec.add_sensor()
            s.name, s.type = f"touch_wall_{k}", mujoco.mjtSensor.mjSENS_CONTACT
            s.objtype, s.objname = mujoco.mjtObj.mjOBJ_GEOM, name
            s.intprm[0] = 1 << int(F.mjCONDATA_FOUND)
            s.intprm[1], s.intprm[2] = 0, 1


def _sensor_span(model: mujoco.MjModel, names: list[str]) -> slice:
    if not names:
        return slice(0, 0)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, n) for n in names]
    adr = [int(model.sensor_adr[i]) for i in ids]
    end = adr[-1] + int(model.sensor_dim[ids[-1]])
    if end - adr[0] != sum(int(model.sensor_dim[i]) for i in ids):
        raise RuntimeError(f"sensors {names} are not contiguous in sensordata")
    return slice(adr[0], end)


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
