"""Robot descriptions, the URDF import and the layouts: any legged manipulator, checked against
independent oracles (Pinocchio's own URDF parser; the blocks' own declarations)."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pinocchio as pin
import pytest

from benchmarks.config import load_config
from robots import Robot, load_description, shipped_robots
from robots.check import check_robot
from robots.description import DescriptionError, parse_description
from robots.urdf_import import TRAY_MASS, TRAY_SIZE, convert, import_options
from wbc.layout import Blocks
from wbc.references import CONTACTS, REFERENCES, TIME_ONLY, ContactState, References

IMPORTED = [n for n, p in shipped_robots().items() if load_description(p).imports]


def _urdf_model(desc):
    """Pinocchio's own reading of the URDF, with the description's locked joints removed and the tray's
    inertia added where the import puts it: the oracle of the import."""
    urdf, opts = import_options(desc)
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    if opts.lock:
        q = pin.neutral(model)
        for name, value in opts.lock.items():
            q[model.joints[model.getJointId(name)].idx_q] = value
        model = pin.buildReducedModel(model, [model.getJointId(n) for n in opts.lock], q)
    frame = model.frames[model.getFrameId(opts.tray_link)]
    hx, hy, hz = (s / 2.0 for s in TRAY_SIZE)
    m = TRAY_MASS
    inertia = pin.Inertia(m, np.zeros(3), np.diag([m / 3 * (hy**2 + hz**2), m / 3 * (hx**2 + hz**2), m / 3 * (hx**2 + hy**2)]))
    placement = frame.placement * pin.SE3(pin.rpy.rpyToMatrix(np.array(opts.tray_rpy)), np.array(opts.tray_pos))
    model.appendBodyToJoint(frame.parentJoint, inertia, placement)
    return model


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _same_text_and_numbers(a: str, b: str, rel: float = 1e-12) -> bool:
    """The same text with the same numbers to ``rel`` or 1e-12 (an inertia's rotation and the
    offsets derived from it differ in their last digits between builds of numpy and Pinocchio)."""
    if _NUMBER.split(a) != _NUMBER.split(b):
        return False
    x, y = _NUMBER.findall(a), _NUMBER.findall(b)
    return len(x) == len(y) and all(math.isclose(float(u), float(v), rel_tol=rel, abs_tol=1e-12) for u, v in zip(x, y))


@pytest.mark.parametrize("name", IMPORTED)
def test_imported_mjcf_matches_pinocchio_urdf_model(name, tmp_path):
    pytest.importorskip("cmeel")
    desc = load_description(shipped_robots()[name])
    try:
        urdf, opts = import_options(desc)
    except Exception as exc:  # noqa: BLE001
        pytest.skip(f"example-robot-data is not installed ({exc})")
    path = tmp_path / f"{name}.xml"
    path.write_text(convert(urdf, opts))
    assert _same_text_and_numbers(path.read_text(), desc.model.read_text()), "the shipped MJCF is not what the import writes today"
    mj = pin.buildModelFromMJCF(str(path))
    ref = _urdf_model(desc)
    assert pin.computeTotalMass(mj) == pytest.approx(pin.computeTotalMass(ref), abs=1e-12)
    names = [mj.names[i] for i in range(2, mj.njoints)]
    vi = list(range(6)) + [ref.joints[ref.getJointId(n)].idx_v for n in names]
    qi = list(range(7)) + [ref.joints[ref.getJointId(n)].idx_q for n in names]
    dm, dr = mj.createData(), ref.createData()
    rng = np.random.default_rng(3)
    worst = np.zeros(3)
    for _ in range(5):
        qr = pin.randomConfiguration(ref, -np.ones(ref.nq), np.ones(ref.nq))
        vr = rng.normal(size=ref.nv)
        qm, vm = qr[qi], vr[vi]
        M1, M2 = pin.crba(mj, dm, qm), pin.crba(ref, dr, qr)
        M1, M2 = np.triu(M1) + np.triu(M1, 1).T, np.triu(M2) + np.triu(M2, 1).T
        worst[0] = max(worst[0], np.abs(M1 - M2[np.ix_(vi, vi)]).max())
        worst[1] = max(worst[1], np.abs(pin.nonLinearEffects(mj, dm, qm, vm) - pin.nonLinearEffects(ref, dr, qr, vr)[vi]).max())
        for model, data, q in ((mj, dm, qm), (ref, dr, qr)):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
        for foot in desc.foot_frames:
            J1 = pin.getFrameJacobian(mj, dm, mj.getFrameId(foot), pin.LOCAL_WORLD_ALIGNED)
            J2 = pin.getFrameJacobian(ref, dr, ref.getFrameId(foot), pin.LOCAL_WORLD_ALIGNED)
            worst[2] = max(worst[2], np.abs(J1 - J2[:, vi]).max())
    assert np.all(worst < 1e-10), f"mass matrix, bias forces, foot Jacobians differ by {worst}"


def test_layouts_come_from_one_table():
    refs = References()
    views = {"com_ref": refs.com_pos, "base_quat_ref": refs.base_quat, "base_w_ref": refs.base_omega, "obj_ref": refs.obj_pos,
             "obj_quat_ref": refs.obj_quat, "obj_w_ref": refs.obj_omega, "foot_pos_ref": refs.foot_pos,
             "foot_vel_ref": refs.foot_vel, "foot_acc_ref": refs.foot_acc}
    assert set(views) == set(REFERENCES), "a reference block without its view in References (or a view of no block)"
    for name, view in views.items():
        assert np.shares_memory(view, refs.vector[REFERENCES.slice(name)]), name
    assert TIME_ONLY == REFERENCES.span("com_ref", "obj_w_ref")
    c = ContactState()
    assert np.shares_memory(c.min_normal_force, c.vector[CONTACTS.slice("f_min")])
    assert np.shares_memory(c.force_bounds, c.vector[CONTACTS.span("f_min", "f_max")])
    b = Blocks({"a": (3, 2), "b": (4, 1)})
    v = np.arange(b.size, dtype=float)
    assert b.matrix(v, "a").tolist() == [[0, 3], [1, 4], [2, 5]] and b.columns(v, "a").tolist() == [[0, 1, 2], [3, 4, 5]]
    assert v[b.column("a", 1)].tolist() == [3, 4, 5] and v[b.slice("b")].tolist() == [6, 7, 8, 9]


def test_controller_parameters_are_laid_out_as_the_tables(robot):
    from wbc.config import ControllerConfig
    from wbc.controller import WholeBodyController

    ctrl = WholeBodyController(robot, ControllerConfig(codegen="vm", terms="numeric", tick="staged"))
    refs = References()
    refs.vector[:] = np.arange(refs.vector.size)
    ctrl._p_refs[:] = refs.vector
    assert np.array_equal(ctrl.params["foot_pos_ref"], refs.foot_pos.T)  # a parameter block reads the same numbers
    assert np.array_equal(ctrl.params["obj_ref"][:, 0], refs.obj_pos)
    assert ctrl.describe()["gain_scale"] == {"mass": 1.0, "inertia": 1.0}  # the defaults are DogBot's


BROKEN = {
    "a missing frame": ("foot_frame", "no_such_frame", "no frame named 'no_such_frame'"),
    "a missing joint": ("joints", ["fl_roll", "fl_pitch", "fl_kneee"], "no joint named 'fl_kneee'"),
    "three legs": ("legs", None, "has 3 entries: expected exactly 4"),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_check_names_each_problem(case, tmp_path):
    import tomllib

    src = shipped_robots()["dogbot_arm"]
    raw = tomllib.loads(src.read_text())
    key, value, message = BROKEN[case]
    if key == "legs":
        raw["legs"] = raw["legs"][:3]
    else:
        raw["legs"][0][key] = value
    raw["model"] = str(src.parent / raw["model"])
    desc_path = tmp_path / "broken.toml"
    from benchmarks.config import _toml_value

    lines = [f"{k} = {_toml_value(v)}" for k, v in raw.items() if not isinstance(v, (dict, list)) or k == "x"]
    for leg in raw["legs"]:
        lines += ["[[legs]]"] + [f"{k} = {_toml_value(v)}" for k, v in leg.items()]
    for sec in ("arm", "tray", "start"):
        lines += [f"[{sec}]"] + [f"{k} = {_toml_value(v)}" for k, v in raw[sec].items()]
    desc_path.write_text("\n".join(lines) + "\n")
    _, problems = check_robot(desc_path)
    assert problems and any(message in p for p in problems), problems


def test_shipped_robots_pass_the_check_or_say_why():
    for name in shipped_robots():
        desc, problems = check_robot(name)
        assert desc is not None
        assert problems == [], (name, problems)


def test_description_errors_name_the_key(tmp_path):
    with pytest.raises(DescriptionError, match=r"arm.ik_joints names 'nope'"):
        parse_description({"name": "x", "model": "dogbot_arm.xml", "legs": [
            {"name": f"l{i}", "joints": [f"a{i}", f"b{i}", f"c{i}"], "foot_frame": "f", "foot_geom": "g", "standing": [0, 0, 0]}
            for i in range(4)], "arm": {"joints": ["j1", "j2", "j3"], "start": [0, 0, 0], "ik_joints": ["j1", "j2", "nope"]}})
    with pytest.raises(DescriptionError, match="unknown key colour"):
        parse_description({"name": "x", "model": "dogbot_arm.xml", "colour": "red"})


def test_the_robot_is_a_config_key_and_stays_out_of_dogbot_run_ids():
    base = load_config(None)
    assert base.robot.name == "dogbot_arm"
    other = load_config(None, ["robot.name=b1_z1"])
    assert other.digest() != base.digest()
    d = base.to_dict()
    del d["robot"]
    from benchmarks.config import config_digest

    assert base.digest() == config_digest(d)  # the default robot is not part of the id


def test_course_rule_and_up_front_refusal():
    from robots import WaiterError, build_scene
    from robots.course import OBJECT_GOAL, course_for

    dog = course_for((0.0, -0.7, 0.8))
    assert dog.wall.gap_height == 0.65 and dog.wall.height == 0.75 and dog.object_goal == OBJECT_GOAL
    b1 = Robot("b1_z1")
    assert b1.description.lintel_height == pytest.approx(1.05)
    high = course_for(b1.description.start.object)
    assert high.wall.gap_height == pytest.approx(1.05) and high.wall.height == pytest.approx(1.15)
    ak = Robot("anymal_kinova").description  # the Jaco2 with its elbow up: above the object's top
    elbow_up = dataclasses.replace(ak, arm=dataclasses.replace(ak.arm, start=(4.71238898038469, 3.07, 0.45, 0.0, 1.99, 0.0)),
                                   start=dataclasses.replace(ak.start, object=(0.0, -0.7, 1.0)))
    with pytest.raises(WaiterError, match="cannot pass the course's lintel: its 'j2s6s200_link_3'"):
        build_scene("course", robot=Robot(description=elbow_up))
    _, problems = check_robot(elbow_up)
    assert len(problems) == 1 and "above the object's top" in problems[0]


def test_the_object_stays_under_the_lintel_until_the_arm_has_passed():
    """B1 + Z1 carries its elbow 0.45 m behind the tray, higher than the lintel: the planned object
    path keeps the object down until that elbow is clear of the wall; DogBot's higher parts are under
    its tray, so its course (and its path) are the paper's."""
    from planners.object_path import plan_object_path
    from robots import build_scene
    from robots.check import trailing_reach
    from robots.object import ObjectSpec

    dog = build_scene("course", ObjectSpec(side=0.06), robot=Robot("dogbot_arm", 0.06))
    assert dog.course.trail == 0.0
    sc = build_scene("course", robot=Robot("b1_z1"))
    reach = trailing_reach(sc.robot, sc.q_start, sc.course.wall.gap_height - 0.02, np.array([0.0, -1.0]))
    assert reach[1] == "link02" and sc.course.trail == pytest.approx(reach[0], abs=1e-6) and reach[0] > 0.4
    lo, _ = sc.course.wall.y_range
    for name in ("paper", "quintic"):
        t, p, _, _ = plan_object_path(name, sc.course, 0.08, 0.15).sample(0.01)
        top = p[:, 2] + 0.04
        clear_of_wall = p[:, 1] + sc.course.trail < lo  # the elbow has passed the wall
        assert np.all(top[~clear_of_wall & (p[:, 1] < lo)] < sc.course.wall.gap_height), name
        assert top[-1] > sc.course.wall.gap_height  # and the object comes back up after it


@pytest.mark.slow
@pytest.mark.parametrize("name", ["b1_z1", "anymal_kinova"])
def test_another_robot_walks_the_course_carrying_the_object(name):
    """The same controller, planner and harness on another legged manipulator: the paper's course
    (blocks, the wall laid from the robot's object height), the default object, to the goal."""
    from benchmarks.episode.loop import run_episode

    cfg = load_config(None, [f"robot.name={name}"])
    r = run_episode(cfg)
    assert r["status"] == "success", r["stop_reason"]
    assert not r["wall_contact"] and not r["fell"]
    assert r["slip_max_m"] < 2e-3 and r["object_goal_error_m"] < 0.01 and r["qp_failures"] == 0
    assert r["controller"]["gain_scale"]["mass"] == pytest.approx(Robot(name).mass / 25.26)


@pytest.mark.parametrize("name", IMPORTED)
def test_symbolic_terms_of_imported_robots_equal_pinocchio(name):
    import warnings

    from wbc.robot_terms import TERM_BLOCKS, RobotTerms, TermVector
    from wbc.robot_terms_symbolic import build_terms_function

    robot = Robot(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # adam's note on Euler angles of 90-degree body frames
        f, _ = build_terms_function(robot)
    num, sym = RobotTerms(robot), TermVector(robot.nv)
    rng = np.random.default_rng(1)
    lo, hi = np.r_[-np.ones(7), robot.limits.lower], np.r_[np.ones(7), robot.limits.upper]
    for _ in range(3):
        q, v = pin.randomConfiguration(robot.model, lo, hi), rng.normal(size=robot.nv)
        num.update(q, v)
        sym.vector[:] = np.asarray(f(q, v)).ravel()
        for block in TERM_BLOCKS:
            a, b = np.asarray(getattr(sym, block)), np.asarray(getattr(num, block))
            if block == "M":
                a, b = np.triu(a), np.triu(b)
            assert np.allclose(a, b, rtol=0, atol=1e-8), block


@pytest.mark.parametrize("name", IMPORTED)
def test_a_bare_urdf_drafts_the_description_its_author_wrote(tmp_path, name):
    """`waiter robot import URDF --tray-link L`: the legs (order, joints, feet), the arm and the locked
    joints read from the URDF's tree are those of the hand-written shipped description; the draft's
    MJCF loads, and the check names what is left to fill in (the start)."""
    import subprocess
    import sys

    shipped = Robot(name).description
    res = subprocess.run([sys.executable, "-m", "benchmarks", "robot", "import", shipped.imports["urdf"],
                          "--tray-link", shipped.imports["tray_link"], "--out", str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    (draft_path,) = tmp_path.glob("*.toml")
    draft = load_description(draft_path)
    assert [(leg.joints, leg.foot_frame, leg.foot_geom) for leg in draft.legs] == \
        [(leg.joints, leg.foot_frame, leg.foot_geom) for leg in shipped.legs]
    assert draft.arm.joints == shipped.arm.joints
    assert draft.imports.get("lock", {}) == shipped.imports.get("lock", {})
    assert draft.imports["urdf"] == shipped.imports["urdf"] and draft.model.is_file()
    _, problems = check_robot(draft_path)
    assert len(problems) == 1 and problems[0].startswith("start: arm start: cannot place the object"), problems
    again = subprocess.run([sys.executable, "-m", "benchmarks", "robot", "import", shipped.imports["urdf"],
                            "--tray-link", shipped.imports["tray_link"], "--out", str(tmp_path)], capture_output=True, text=True)
    assert again.returncode == 2 and "exists" in again.stderr  # an edited draft is never overwritten
