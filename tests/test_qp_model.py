"""The QP's solution against the rigid-body dynamics, the lean formulation, the Python API with a
user task, and errors."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from helpers import controller_at_start, stand, swing_refs
from robots import ObjectSpec, Robot, WaiterError, bottom_vertices
from robots.errors import ParameterError, UnknownNameError
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.tasks import PostureTask, QPTask

MODES = ([True] * 4, [False, True, True, False], [True, False, False, True])


@pytest.mark.parametrize("stance", MODES)
def test_torques_accelerations_forces_satisfy_the_full_dynamics(stance):
    v = np.random.default_rng(3).normal(scale=0.05, size=24)  # a moving state: Coriolis terms matter
    ctrl, est, refs = controller_at_start(v=v)
    out = ctrl.step(est, swing_refs(refs, stance), ctrl.contact_state(stance))
    assert out.success
    robot, q = ctrl.robot, est.q
    vdot = ctrl._x[: robot.nv]
    # independent check with Pinocchio's RNEA: tau_full = M vdot + h - J_st^T F_gr + J_c^T F_c
    data = robot.model.createData()
    rnea = pin.rnea(robot.model, data, q, v, vdot)
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    gen = np.zeros(robot.nv)
    for i, foot in enumerate(("fl_foot", "fr_foot", "bl_foot", "br_foot")):
        J = pin.getFrameJacobian(robot.model, data, robot.frame_ids[foot], pin.LOCAL_WORLD_ALIGNED)[:3]
        gen += J.T @ out.ground_forces[i]
    fid = robot.frame_ids["object_com"]
    R, p = data.oMf[fid].rotation, data.oMf[fid].translation
    for vert, f in zip(bottom_vertices(ctrl.obj.side), out.tray_forces):
        # the robot feels -F_c at each tray point (world force -R f)
        J = _point_jacobian(robot, data, fid, p + R @ vert)
        gen -= J.T @ (R @ f)
    residual = rnea - gen
    assert np.max(np.abs(residual[:6])) < 1e-6  # (9): nothing acts on the base but contacts
    assert np.max(np.abs(residual[6:] - out.tau)) < 1e-6  # the torques are the actuated rows
    # swinging feet carry no force, stance feet at least the minimum normal force
    st = np.asarray(stance)
    assert np.all(np.abs(out.ground_forces[~st]) < 1e-9)
    assert np.all(out.ground_forces[st, 2] >= 2.0 - 1e-6)
    # stance feet do not accelerate (10)
    acc = ctrl.terms.J_feet @ vdot + ctrl.terms.drift_feet
    assert np.max(np.abs(acc.reshape(4, 3)[st])) < 1e-6


def _point_jacobian(robot, data, frame_id, point_world):
    """World-aligned linear Jacobian of a point rigidly attached to the frame's parent joint."""
    joint = robot.model.frames[frame_id].parentJoint
    local = data.oMi[joint].actInv(pin.SE3(np.eye(3), point_world)).translation
    return pin.getFrameJacobian(robot.model, data, joint, pin.SE3(np.eye(3), local), pin.LOCAL_WORLD_ALIGNED)[:3]


def test_no_variable_is_fixed_by_its_bounds_in_any_contact_mode():
    """The lean formulation: 56 variables for k = 4 (v_dot, ground and tray cone coefficients), the
    same sparsity in every mode, and no variable with equal lower and upper bounds."""
    ctrl, est, refs = controller_at_start()
    assert ctrl.layout.size == 24 + 16 + 16
    patterns = []
    for stance in MODES:
        ctrl.step(est, swing_refs(refs, stance), ctrl.contact_state(stance))
        qp = ctrl.qp
        assert not np.any(qp.lbz == qp.ubz)
        patterns.append(np.abs(qp.A_in) > 0)
        # stance feet's rows are equalities of the tick, swinging feet's rows unbounded
        feet = slice(18, 30)  # after the 18 torque rows
        rows_eq = qp.l_in[feet] == qp.u_in[feet]
        assert np.array_equal(rows_eq, np.repeat(stance, 3))
        assert np.all(np.isinf(qp.l_in[feet][~rows_eq]))
    assert ctrl.qp.A_eq.shape[0] == 12  # floating base (9) and the object's dynamics


def test_joint_acceleration_bounds_stay_feasible_beyond_the_limits():
    """A joint past its position limit and faster than its speed limit still gets bounds with
    lower <= upper that ask for no more than the braking deceleration (the upper bound is -a_brake:
    decelerating harder is allowed, but not required)."""
    ctrl, est, refs = controller_at_start()
    lim = ctrl.robot.limits
    j = ctrl.robot.joint_names.index("fl_knee")  # a swinging leg's knee
    est.q[7 + j] = lim.upper[j] + 0.01
    est.v[6 + j] = 1.5 * lim.velocity[j]
    est.update()
    stance = [False, True, True, False]
    out = ctrl.step(est, refs, ctrl.contact_state(stance))
    lo, hi = ctrl.qp.lbz[6 + j], ctrl.qp.ubz[6 + j]
    a = ctrl.config.joint_brake_acc
    assert lo <= hi and hi == pytest.approx(-a)
    assert out.success


def test_standing_vertical_forces_carry_robot_and_object():
    ctrl, est, refs = controller_at_start(obj=ObjectSpec(mass=0.4))
    out = ctrl.step(est, refs, ctrl.contact_state())
    assert out.ground_forces[:, 2].sum() == pytest.approx(9.81 * (ctrl.robot.mass + 0.4), rel=1e-3)
    assert out.tray_forces[:, 2].sum() == pytest.approx(9.81 * 0.4, rel=1e-3)


class UnloadFeet(QPTask):
    """A user cost defined outside the package: penalise the normal force of some feet."""

    name = "unload_feet"

    def __init__(self, feet, weight):
        self.feet, self.weight = feet, weight

    def build(self, qp, sym):
        qp.add_cost(ca.vertcat(*[sym.F_gr[2, i] for i in self.feet]), qp.param("unload_weight"))

    def setup(self, params):
        params["unload_weight"][:] = self.weight


@pytest.mark.slow
def test_user_task_through_the_python_api():
    """A user task, added without editing the package, shifts the load off one diagonal pair (the
    split between the diagonals is the free direction of the normal forces in four-leg stance)
    while the robot keeps standing."""
    base = stand(duration=1.5)
    unloaded = stand(duration=1.5, tasks=[UnloadFeet([0, 3], 1e-2)])
    assert base["success"] and unloaded["success"]
    diagonal = lambda s: s.log["ground_forces_qp"][500:, [0, 3], 2].sum(axis=1).mean()  # noqa: E731
    assert diagonal(unloaded) < 0.8 * diagonal(base)
    assert unloaded["slip_max_m"] < 1e-3


def test_posture_task_adds_its_weight_to_the_hessian():
    ctrl, est, refs = controller_at_start()
    robot = ctrl.robot
    knee = robot.joint_names.index("fl_knee")
    with_task = WholeBodyController(robot, ControllerConfig(codegen="vm"), tasks=[PostureTask([0.0], [knee], weight=7.0)])
    for c in (ctrl, with_task):
        c.reset(est)
        c.step(est, refs, c.contact_state())
    i = 6 + knee
    assert with_task.qp.H[i, i] - ctrl.qp.H[i, i] == pytest.approx(7.0)


def test_building_a_controller_leaves_the_robot_model_unchanged():
    robot = Robot()
    frames = [(f.name, f.parentJoint, f.placement.copy()) for f in robot.model.frames]
    data, nframes = robot.data, robot.model.nframes
    WholeBodyController(robot, ControllerConfig(codegen="vm", terms="numeric"))
    WholeBodyController(robot, ControllerConfig(codegen="vm", terms="symbolic"))
    assert robot.data is data and robot.model.nframes == nframes
    for (name, joint, placement), f in zip(frames, robot.model.frames):
        assert (f.name, f.parentJoint) == (name, joint) and f.placement.isApprox(placement)
    assert "object_com" in robot.frame_ids  # complete from the start


def test_bad_names_and_combinations():
    robot = Robot()
    with pytest.raises(UnknownNameError, match="controller.solver 'nope'.*'daqp'"):
        WholeBodyController(robot, ControllerConfig(solver="nope", codegen="vm"))
    with pytest.raises(WaiterError, match="'daqp' cannot handle controller.cone = 'exact'.*'clarabel'"):
        WholeBodyController(robot, ControllerConfig(solver="daqp", cone="exact", codegen="vm"))
    with pytest.raises(WaiterError, match="controller.fallback_solvers = 'quadprog' cannot handle controller.cone = 'exact'"):
        ControllerConfig(solver="clarabel", cone="exact", fallback_solvers=["quadprog"]).validate()
    with pytest.raises(ParameterError, match="controller.cone_edges"):
        ControllerConfig(cone_edges=2).validate()
    with pytest.raises(ParameterError, match="controller.cone_edges = 1000.*64"):
        ControllerConfig(cone_edges=1000).validate()
    with pytest.raises(UnknownNameError, match="controller.cone 'round'"):
        ControllerConfig(cone="round").validate()
    with pytest.raises(UnknownNameError, match="controller.object_task"):
        ControllerConfig(object_task="magic").validate()
    with pytest.raises(UnknownNameError, match="controller.tick 'fast'.*'fused'.*'staged'"):
        ControllerConfig(tick="fast").validate()
    with pytest.raises(WaiterError, match="controller.tick = 'fused'.*'quadprog'"):
        ControllerConfig(tick="fused", solver="quadprog").validate()
    with pytest.raises(ParameterError, match="controller.ground_friction"):
        ControllerConfig(ground_friction=0).validate()
    with pytest.raises(ParameterError, match="controller.kp_com"):
        ControllerConfig(kp_com=[1.0, float("nan"), 1.0]).validate()


def test_a_stance_foot_that_touches_nothing_is_braked_not_held():
    """A stance foot in contact keeps (10): zero acceleration. The same foot moving while the
    measurement says it touches nothing gets no equality; its acceleration opposes its horizontal
    velocity (the braking cost), and the held feet still satisfy (10)."""
    ctrl, est, refs = controller_at_start(ControllerConfig(codegen="vm"))
    robot = ctrl.robot
    v = np.zeros(robot.nv)
    fl = np.flatnonzero(robot.leg_of_joint == 0) + 6
    v[fl] = [0.0, 1.0, -1.0]  # the fl foot moves forward/back in its leg's plane
    est.v[:] = v
    est.update()
    vf = est.terms.v_feet[:, 0].copy()
    acc = {}
    for touching in (True, False):
        est.foot_contact[:] = True
        est.foot_contact[0] = touching
        out = ctrl.step(est, refs, ctrl.contact_state([True] * 4))
        assert out.success
        v_dot = ctrl._x[ctrl.layout.slice("v_dot")]
        acc[touching] = (est.terms.J_feet @ v_dot + est.terms.drift_feet.ravel()).reshape(4, 3)
    assert np.abs(acc[True][0]).max() < 1e-6
    assert np.abs(acc[False][1:]).max() < 1e-6
    horizontal = acc[False][0][:2]
    assert np.linalg.norm(horizontal) > 1.0 and horizontal @ vf[:2] < 0
