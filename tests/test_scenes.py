"""Scenes: the contact model (friction exactly mu), the course layout, input validation."""

import mujoco
import numpy as np
import pytest

from robots import (
    ObjectSpec,
    ParameterError,
    Robot,
    UnknownNameError,
    build_scene,
    quat_wxyz_to_matrix,
)

MARGIN = 0.05


def tray_slide_after(mu: float, tan_angle: float, seconds: float = 2.0) -> float:
    """In-plane displacement (m) of a cube of friction mu on a static tray tilted by atan(tan_angle).

    The robot is frozen in its start pose (tray level); tilting gravity by the angle is the same
    physics as tilting the tray.
    """
    scene = build_scene("stand", ObjectSpec(mass=0.3, friction=mu, side=0.08), freeze_robot=True)
    m, d = scene.model, scene.data
    for _ in range(200):  # settle on the level tray first
        mujoco.mj_step(m, d)
    p0 = d.qpos[scene.object_qpos : scene.object_qpos + 3].copy()
    a = np.arctan(tan_angle)
    m.opt.gravity[:] = [0.0, 9.81 * np.sin(a), -9.81 * np.cos(a)]
    for _ in range(int(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return float(np.linalg.norm((d.qpos[scene.object_qpos : scene.object_qpos + 3] - p0)[:2]))


@pytest.mark.parametrize("mu", [0.4, 0.7, 1.0])
def test_friction_is_mu(mu):
    assert tray_slide_after(mu, mu - MARGIN) < 1e-3  # stays put (sub-millimetre creep)
    assert tray_slide_after(mu, mu + MARGIN) > 0.05  # slides off


def test_tray_object_pair_uses_exactly_mu():
    scene = build_scene("stand", ObjectSpec(friction=0.4))
    m = scene.model
    assert m.npair == 1
    assert {m.pair_geom1[0], m.pair_geom2[0]} == {scene.tray_geom, scene.object_geom}
    assert m.pair_friction[0][:2] == pytest.approx([0.4, 0.4])
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.impratio >= 10
    assert m.opt.timestep == pytest.approx(1e-3)
    # feet take the ground's friction: the robot's own geoms are (nearly) frictionless
    assert np.all(m.geom_friction[scene.foot_geoms, 0] < 0.01)


@pytest.mark.parametrize("side", [0.06, 0.08, 0.1])
def test_object_starts_on_the_tray_at_p_i(side):
    scene = build_scene("stand", ObjectSpec(side=side))
    d = scene.data
    assert d.qpos[scene.object_qpos : scene.object_qpos + 3] == pytest.approx([0.0, -0.7, 0.8 - 1e-4], abs=1e-9)
    sid = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_SITE, "tray_top")
    R = d.site_xmat[sid].reshape(3, 3)
    assert R[:, 2] == pytest.approx([0, 0, 1], abs=1e-9)  # level tray
    assert d.site_xpos[sid][2] == pytest.approx(0.8 - side / 2, abs=1e-9)
    # the feet stand on the floor (sphere bottoms 0.5 mm into z = 0: in contact from the start)
    for g in scene.foot_geoms:
        assert d.geom_xpos[g][2] - scene.model.geom_size[g][0] == pytest.approx(-5e-4, abs=1e-6)
    assert d.ncon >= 5  # four feet and the tray/object contact(s)
    assert 0.40 < d.qpos[2] < 0.46


def test_course_layout():
    scene = build_scene("course")
    m, d = scene.model, scene.data
    kinds = {}
    for name, gid in scene.block_geoms.items():
        height = 2 * m.geom_size[gid][1 if m.geom_type[gid] == mujoco.mjtGeom.mjGEOM_CYLINDER else 2]
        kinds[round(height, 4)] = m.geom_friction[gid][0]
        assert d.geom_xpos[gid][2] == pytest.approx(height / 2)
        # every block lies on the robot's path (feet at |x| ~ 0.19 m, y from +0.3 to -3.7 m)
        assert -3.7 < d.geom_xpos[gid][1] < 0.0
    assert kinds == {0.015: pytest.approx(0.4), 0.035: pytest.approx(0.6), 0.02: pytest.approx(0.8)}
    # the wall: a 1 m wide, 0.65 m high gap at y = -1.642
    names = {m.geom(int(g)).name: int(g) for g in scene.wall_geoms}
    lintel = names["wall_lintel"]
    assert d.geom_xpos[lintel][2] - m.geom_size[lintel][2] == pytest.approx(0.65)
    assert d.geom_xpos[lintel][1] == pytest.approx(-1.642)
    inner = sorted(abs(d.geom_xpos[g][0]) - m.geom_size[g][0] for n, g in names.items() if "pillar" in n)
    assert inner == pytest.approx([0.5, 0.5])
    assert np.all(m.geom_friction[0, 0] == pytest.approx(1.0))  # floor
    assert scene.course.object_goal == (0.0, -4.1, 0.8)
    # nothing of the robot touches the wall at the start
    wall = set(scene.wall_geoms.tolist())
    assert not any({d.contact[i].geom1, d.contact[i].geom2} & wall for i in range(d.ncon))


def test_lintel_height_is_a_parameter():
    scene = build_scene("course", lintel_height=0.6)
    g = scene.model.geom("wall_lintel")
    assert scene.data.geom_xpos[g.id][2] - g.size[2] == pytest.approx(0.6)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(mass=0.0), "object.mass"),
        (dict(mass=-1.0), "object.mass"),
        (dict(friction=0.0), "object.friction"),
        (dict(side=-0.1), "object.side"),
        (dict(side=0.25), "object.side"),
        (dict(mass=float("nan")), "object.mass"),
    ],
)
def test_invalid_object(kwargs, name):
    with pytest.raises(ParameterError, match=name) as err:
        ObjectSpec(**kwargs)
    assert "expected" in str(err.value)


def test_unknown_names():
    with pytest.raises(UnknownNameError, match="scene 'moon'.*'course'"):
        build_scene("moon")
    with pytest.raises(UnknownNameError, match="robot.name 'spot'.*'anymal_kinova', 'b1_z1', 'dogbot_arm'"):
        Robot("spot")
    with pytest.raises(ParameterError, match="ground_friction"):
        build_scene("stand", ground_friction=-1)


def test_quaternion_helpers():
    q = np.array([np.cos(0.3), 0, 0, np.sin(0.3)])
    R = quat_wxyz_to_matrix(q)
    assert R @ [1, 0, 0] == pytest.approx([np.cos(0.6), np.sin(0.6), 0])


def test_contact_sensors_agree_with_the_contact_list():
    """The reader's foot touchdowns and wall flag (MuJoCo contact sensors) against the contact list
    itself, tick by tick over a walk onto the course's first block, with the robot held by the QP."""
    from benchmarks.config import load_config
    from benchmarks.episode import Episode, TickInfo

    checked = []

    class FromContactList:
        def start(self, episode):
            self.sc, self.reader = episode.scene, episode.reader

        def __call__(self, info: TickInfo):
            sc, d = self.sc, info.data
            touch, wall = np.zeros(4, bool), False
            for i in range(d.ncon):
                c = d.contact[i]
                g = (int(c.geom[0]), int(c.geom[1]))
                if set(g) & set(sc.wall_geoms.tolist()):
                    wall = True
                for foot, other in (g, g[::-1]):
                    if foot in sc.foot_geoms.tolist() and sc.model.geom_bodyid[other] == 0 and abs(c.frame[2]) >= 0.7:
                        touch[sc.foot_geoms.tolist().index(foot)] = True
            checked.append(np.array_equal(touch, info.estimate.foot_contact) and wall == self.reader.wall)

    ep = Episode(load_config(None, ["scenario.duration=2.5", "controller.codegen=vm"]), hooks=[FromContactList()])
    ep.run()
    assert len(checked) == ep.n_ticks and all(checked)


def test_the_compiled_reader_reads_what_the_numpy_reader_reads():
    """The reader's one compiled call (sim_io.c) against its numpy path, to the bit: (q, v) in
    Pinocchio's conventions over a walk of the course (the base turning, so the velocity's rotation
    matters), and the touchdown and wall flags on sensor values set by hand (a slot's normal at and
    below 0.7, the wall touched or not)."""
    from benchmarks.episode.reader import SimReader
    from wbc.estimate import StateEstimate

    obj = ObjectSpec()
    scene = build_scene("course", obj, robot=Robot(object_side=obj.side))
    compiled, numpy_path = SimReader(scene), SimReader(scene, compiled=False)
    assert compiled._lib is not None
    a, b = StateEstimate(scene.robot, None), StateEstimate(scene.robot, None)
    m, d = scene.model, scene.data
    rng = np.random.default_rng(0)
    touch, wall = scene.touch_sensors, scene.wall_sensors
    for k in range(300):
        d.qvel[:] += rng.normal(scale=0.05, size=d.qvel.size)  # every velocity nonzero, the base spinning
        mujoco.mj_step(m, d)
        normals = d.sensordata[touch].reshape(4, -1, 4)
        normals[..., 3] = rng.choice([0.0, 0.69999, 0.7, -0.8, 1.0], size=normals.shape[:2])
        d.sensordata[wall] = rng.choice([0.0, 0.0, 2.5], size=wall.stop - wall.start)
        compiled.read(a)
        numpy_path.read(b)
        assert np.array_equal(a.q, b.q) and np.array_equal(a.v, b.v)
        assert np.array_equal(a.foot_contact, b.foot_contact) and compiled.wall == numpy_path.wall


def test_the_compiled_step_between_ticks_is_the_python_step_to_the_bit():
    """The stepper's one call per tick (sim_io.c: the rest of MuJoCo's step, the log's rows, the next
    mj_step1 and the state read) against the bindings' calls and numpy's copies: every row of the run
    log the same over a second of the course with a push at the trunk (the pushes are applied between
    the two calls); and the log written before and after each step is the state it claims (the
    simulator's qpos of row k + 1 is where the step of tick k ended)."""
    from benchmarks.config import load_config
    from benchmarks.episode.loop import Episode
    from benchmarks.episode.reader import SimReader
    from benchmarks.episode.stepper import SimStepper

    keys = ["scenario.duration=1.0", "sim.push_start=0.3", "sim.push_duration=0.2", "sim.push_force=[40.0, 20.0, 0.0]"]
    logs = []
    for compiled in (True, False):
        ep = Episode(load_config(None, keys))
        if not compiled:
            ep.reader = SimReader(ep.scene, compiled=False)
            ep.stepper = SimStepper(ep.reader, ep.log, ep.estimate, ep.substeps, compiled=False)
        assert ep.stepper.compiled is compiled
        ends = []
        for k in range(ep.n_ticks):
            ep.tick(k)
            ends.append(ep.d.qpos.copy())
        logs.append(ep.log.arrays())
        qpos = ep.log.data["qpos"][: ep.n_ticks]
        assert np.array_equal(qpos[1:], np.array(ends[:-1]))
    a, b = logs
    assert a.keys() == b.keys()
    for key in a:
        if not key.endswith("_us"):
            assert np.array_equal(a[key], b[key]), key
    assert not np.any(a["qp_status"]) and np.ptp(a["object_acc"][:, 2]) > 0


def test_a_mujoco_error_inside_the_compiled_step_raises_as_the_bindings_raise_it():
    """An error MuJoCo reports inside the stepper's compiled call (here MuJoCo's own mju_error,
    called where the step would be) comes back as mujoco.FatalError with MuJoCo's message, and
    MuJoCo's error hook is what it was before the call."""
    import ctypes
    from pathlib import Path

    from benchmarks.config import load_config
    from benchmarks.episode.loop import Episode

    ep = Episode(load_config(None, ["scenario.duration=0.01"]))
    st = ep.stepper
    assert st.compiled
    mj = ctypes.CDLL(str(sorted(Path(mujoco.__file__).parent.glob("libmujoco.so*"))[0]))
    hook = ctypes.c_void_p.in_dll(mj, "mju_user_error")
    before = hook.value
    ep.tick(0)  # the first tick's start and end, the second's start
    assert hook.value == before
    message = ctypes.create_string_buffer(b"a deliberate MuJoCo error")
    st.out.step2 = ctypes.cast(mj.mju_error, ctypes.c_void_p).value  # called as step2(model, data): mju_error(message, ...)
    st.out.model = ctypes.addressof(message)
    with pytest.raises(mujoco.FatalError, match="a deliberate MuJoCo error"):
        ep.tick(1)
    assert hook.value == before
