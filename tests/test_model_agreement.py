"""MuJoCo and Pinocchio read the same MJCF and must agree on the rigid-body terms."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robots import Robot, shipped_robots
from robots.state import dense_mass_matrix

TOL = 1e-8


def random_state(robot: Robot, rng: np.random.Generator):
    q = pin.randomConfiguration(robot.model)  # joints within their limits, random base
    q[:3] = rng.uniform(-1, 1, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    v = rng.normal(size=robot.nv) * 2.0
    return q, v


@pytest.fixture(scope="module", params=sorted(shipped_robots()))
def any_robot(request):
    """Every shipped robot: the single-model rule holds for each."""
    return Robot(request.param)


@pytest.fixture(scope="module")
def states(any_robot):
    pin.seed(7)
    rng = np.random.default_rng(7)
    return [random_state(any_robot, rng) for _ in range(6)]


def mujoco_terms(robot: Robot, q, v):
    m = robot.mj_model
    d = mujoco.MjData(m)
    smap = robot.state_map(m)
    smap.to_mujoco(q, v, d.qpos, d.qvel)
    mujoco.mj_forward(m, d)
    M = dense_mass_matrix(m, d)
    return m, d, smap, M, d.qfrc_bias.copy()


def test_total_mass(robot):
    assert robot.mass == pytest.approx(float(np.sum(robot.mj_model.body_mass)), abs=1e-12)
    assert robot.mass == pytest.approx(25.26, abs=1e-9)  # 21.26 quadruped + 3 arm + 1 tray


def test_mass_matrix_and_nonlinear_effects(any_robot, states):
    robot = any_robot
    assert robot.mass == pytest.approx(float(np.sum(robot.mj_model.body_mass)), abs=1e-9)
    for q, v in states:
        m, d, smap, M_mj, h_mj = mujoco_terms(robot, q, v)
        T = smap.velocity_transform(d.qpos)
        M_pin = pin.crba(robot.model, robot.data, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        assert np.max(np.abs(M_pin - T.T @ M_mj @ T)) < TOL
        # v_mj = T v_pin  =>  h_pin = T^T (h_mj + M_mj Tdot v_pin), Tdot v = [R (omega x v_B); 0]
        Tdot_v = np.zeros(robot.nv)
        Tdot_v[:3] = T[:3, :3] @ np.cross(v[3:6], v[0:3])
        h_pin = pin.nonLinearEffects(robot.model, robot.data, q, v)
        assert np.max(np.abs(h_pin - T.T @ (h_mj + M_mj @ Tdot_v))) < TOL


def test_frame_jacobians(any_robot, states):
    robot = any_robot
    for q, v in states:
        m, d, smap, _, _ = mujoco_terms(robot, q, v)
        T = smap.velocity_transform(d.qpos)
        pin.computeJointJacobians(robot.model, robot.data, q)
        pin.updateFramePlacements(robot.model, robot.data)
        for frame in robot.foot_frames + (robot.tray_frame,):
            sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, frame)
            jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, jacp, jacr, sid)
            J = pin.getFrameJacobian(robot.model, robot.data, robot.frame_ids[frame], pin.LOCAL_WORLD_ALIGNED)
            assert np.max(np.abs(J[:3] - jacp @ T)) < TOL, frame
            assert np.max(np.abs(J[3:] - jacr @ T)) < TOL, frame
            assert np.max(np.abs(robot.data.oMf[robot.frame_ids[frame]].translation - d.site_xpos[sid])) < TOL


def test_state_conversion_round_trip(any_robot, states):
    robot = any_robot
    m = robot.mj_model
    smap = robot.state_map(m)
    qpos, qvel = np.zeros(m.nq), np.zeros(m.nv)
    q2, v2 = np.zeros(robot.nq), np.zeros(robot.nv)
    for q, v in states:
        smap.to_mujoco(q, v, qpos, qvel)
        assert np.allclose(qpos[3:7], [q[6], q[3], q[4], q[5]])  # wxyz <- xyzw
        smap.to_pinocchio(qpos, qvel, q2, v2)
        assert np.allclose(q2, q, atol=1e-14) and np.allclose(v2, v, atol=1e-12)
        # the base origin's world velocity is the same point velocity in both conventions
        d = robot.data
        pin.forwardKinematics(robot.model, d, q, v)
        v_world = pin.getVelocity(robot.model, d, 1, pin.LOCAL_WORLD_ALIGNED).linear
        assert np.allclose(v_world, qvel[0:3], atol=1e-12)


def test_limits_from_the_model(robot):
    assert np.all(robot.limits.effort == 60.0)
    assert np.all(robot.limits.velocity == 6.0)
    knee = robot.joint_names.index("fl_knee")
    assert robot.limits.lower[knee] == pytest.approx(-2.61795) and robot.limits.upper[knee] == pytest.approx(0.02)
    assert np.allclose(robot.model.effortLimit[6:], 60.0)
