"""The QP's solution against the rigid-body dynamics, the Python API with a user term, and errors."""

import numpy as np
import pinocchio as pin
import pytest

from helpers import controller_at_start, stand
from robots import ObjectSpec, Robot, WaiterError
from robots.errors import ParameterError, UnknownNameError
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
import casadi as ca

from wbc.tasks import PostureTask, QPTerm


@pytest.mark.parametrize("stance", [[True] * 4, [False, True, True, False]])
def test_torques_accelerations_forces_satisfy_the_full_dynamics(stance):
    ctrl, scene, q, v, refs = controller_at_start()
    refs.foot_pos[~np.asarray(stance)] += [0.0, -0.02, 0.03]
    v = np.random.default_rng(3).normal(scale=0.05, size=v.size)  # a moving state: Coriolis terms matter
    out = ctrl.step(q, v, refs, ctrl.contact_state(stance))
    assert out.success
    x = out.solution.x
    robot = ctrl.robot
    vdot = x[: robot.nv]
    # independent check with Pinocchio's RNEA: tau_full = M vdot + h - J_st^T F_gr + J_c^T F_c
    data = robot.model.createData()
    rnea = pin.rnea(robot.model, data, q, v, vdot)
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    gen = np.zeros(robot.nv)
    for i, fid in enumerate(ctrl.terms.foot_ids):
        J = pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        gen += J.T @ out.ground_forces[i]
    R, p = data.oMf[ctrl.terms.obj_id].rotation, data.oMf[ctrl.terms.obj_id].translation
    for vert, f in zip(ctrl.terms.vertices_B, out.tray_forces):
        # the robot feels -F_c at each tray point (world force -R f)
        point = pin.SE3(R, p + R @ vert)
        J = _point_jacobian(robot, data, ctrl.terms.obj_id, point.translation)
        gen -= J.T @ (R @ f)
    residual = rnea - gen
    assert np.max(np.abs(residual[:6])) < 1e-6  # (9): nothing acts on the base but contacts
    assert np.max(np.abs(residual[6:] - out.tau)) < 1e-6  # the torques are the actuated rows
    # swinging feet carry no force, stance feet at least the minimum normal force
    st = np.asarray(stance)
    assert np.all(np.abs(out.ground_forces[~st]) < 1e-9)
    assert np.all(out.ground_forces[st, 2] >= 2.0 - 1e-6)


def _point_jacobian(robot, data, frame_id, point_world):
    """World-aligned linear Jacobian of a point rigidly attached to the frame's parent joint."""
    frame = robot.model.frames[frame_id]
    joint = frame.parentJoint
    oMi = data.oMi[joint]
    local = oMi.actInv(pin.SE3(np.eye(3), point_world)).translation
    J = pin.getFrameJacobian(robot.model, data, joint, pin.SE3(np.eye(3), local), pin.LOCAL_WORLD_ALIGNED)
    return J[:3]


def test_standing_vertical_forces_carry_robot_and_object():
    ctrl, scene, q, v, refs = controller_at_start(obj=ObjectSpec(mass=0.4))
    out = ctrl.step(q, v, refs, ctrl.contact_state())
    assert out.ground_forces[:, 2].sum() == pytest.approx(9.81 * (ctrl.robot.mass + 0.4), rel=1e-3)
    assert out.tray_forces[:, 2].sum() == pytest.approx(9.81 * 0.4, rel=1e-3)


class UnloadFeet(QPTerm):
    """A user cost defined outside the package: penalise the normal force of some feet."""

    name = "unload_feet"

    def __init__(self, feet, weight):
        self.feet, self.weight = feet, weight

    def build(self, qp, sym):
        qp.add_cost(ca.vertcat(*[sym.F_gr[2, i] for i in self.feet]), qp.param("unload_weight"))

    def setup(self, params):
        params["unload_weight"][:] = self.weight


def test_user_term_through_the_python_api():
    """A user term, added without editing the package, shifts the load off one diagonal pair (the
    split between the diagonals is the free direction of the normal forces in four-leg stance)
    while the robot keeps standing."""
    base = stand(duration=1.5)
    unloaded = stand(duration=1.5, extra_terms=[UnloadFeet([0, 3], 1e-2)])
    assert base["success"] and unloaded["success"]
    diagonal = lambda s: s["_log"]["ground_forces_qp"][500:, [0, 3], 2].sum(axis=1).mean()  # noqa: E731
    assert diagonal(unloaded) < 0.8 * diagonal(base)
    assert unloaded["slip_max_m"] < 1e-3


def test_posture_task_adds_its_weight_to_the_hessian():
    ctrl, scene, q, v, refs = controller_at_start()
    robot = ctrl.robot
    knee = robot.joint_names.index("fl_knee")
    with_term = WholeBodyController(robot, ControllerConfig(codegen="vm"), extra_terms=[PostureTask([0.0], [knee], weight=7.0)])
    for c in (ctrl, with_term):
        c.step(q, v, refs, c.contact_state())
    i = 6 + knee
    assert with_term.qp.H[i, i] - ctrl.qp.H[i, i] == pytest.approx(7.0)


def test_bad_names_and_combinations():
    robot = Robot()
    with pytest.raises(UnknownNameError, match="controller.solver 'nope'.*'daqp'"):
        WholeBodyController(robot, ControllerConfig(solver="nope", codegen="vm"))
    with pytest.raises(WaiterError, match="'daqp' cannot handle controller.cone = 'exact'.*'clarabel'"):
        WholeBodyController(robot, ControllerConfig(solver="daqp", cone="exact", codegen="vm"))
    with pytest.raises(ParameterError, match="controller.cone_edges"):
        ControllerConfig(cone_edges=2).validate()
    with pytest.raises(UnknownNameError, match="controller.cone 'round'"):
        ControllerConfig(cone="round").validate()
    with pytest.raises(UnknownNameError, match="controller.object_task"):
        ControllerConfig(object_task="magic").validate()
    with pytest.raises(UnknownNameError, match="controller.presolve 'all'.*'fixed'.*'none'"):
        ControllerConfig(presolve="all").validate()
    with pytest.raises(ParameterError, match="controller.ground_friction"):
        ControllerConfig(ground_friction=0).validate()
