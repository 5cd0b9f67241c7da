"""``waiter robot check``: a description and its model, checked before a first run, one line per problem.

Checked: the description parses; every joint, frame, geom, body and site it names is in the model;
MuJoCo and Pinocchio read the model to the same mass and mass matrix; every actuated joint has a
torque and a speed limit; the start configuration exists (the arm reaches the object's start with
the tray level, within its joints' ranges); no part of the robot stands above the object's top at
the start (the course's lintel is laid from the object's height: :func:`robots.course.course_for`);
and the standing posture is statically feasible: ground forces inside the feet's friction cones
(the controller's ground friction) and joint torques within their limits carry the robot and the
object (a linear feasibility problem).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from .description import RobotDescription, find_description, load_description
from .errors import WaiterError
from .state import dense_mass_matrix

STATIC_FRICTION = 0.3
"""The friction coefficient of the standing check: the controller's default ground friction."""
STATIC_OBJECT_MASS = 0.4
"""The heaviest object of the paper's grid (kg), on the tray in the standing check."""


def check_robot(source: str | Path | RobotDescription) -> tuple[RobotDescription | None, list[str]]:
    """The description (or None) and the list of problems found (empty: ready to run)."""
    try:
        if isinstance(source, RobotDescription):
            desc = source
        elif str(source).endswith(".toml") or Path(str(source)).is_file():
            desc = load_description(source)
        else:
            desc = find_description(str(source))
    except WaiterError as exc:
        return None, [str(exc)]
    problems: list[str] = []
    try:
        mj = mujoco.MjModel.from_xml_path(str(desc.model))
        pm = pin.buildModelFromMJCF(str(desc.model))
    except Exception as exc:  # noqa: BLE001 - any reader's complaint is the problem to report
        return desc, [f"{desc.model}: MuJoCo or Pinocchio cannot read the model: {exc}"]
    names = {
        mujoco.mjtObj.mjOBJ_JOINT: ["joint", [desc.root_joint, *desc.leg_joints, *desc.arm.joints]],
        mujoco.mjtObj.mjOBJ_GEOM: ["geom", [*desc.foot_geoms, desc.tray.geom]],
        mujoco.mjtObj.mjOBJ_BODY: ["body", [desc.trunk, desc.tray.body]],
        mujoco.mjtObj.mjOBJ_SITE: ["site", [desc.tray.site]],
    }
    for kind, (label, wanted) in names.items():
        for n in wanted:
            if mujoco.mj_name2id(mj, kind, n) < 0:
                problems.append(f"{desc.model.name}: no {label} named {n!r} (named in {desc.source or desc.name})")
    for f in desc.foot_frames:
        if not pm.existFrame(f):
            problems.append(f"{desc.model.name}: no frame named {f!r} (a leg's foot_frame: an MJCF site or body)")
    actuated = [pm.names[i] for i in range(2, pm.njoints)]
    declared = set(desc.leg_joints) | set(desc.arm.joints)
    for j in actuated:
        if j not in declared:
            problems.append(f"{desc.model.name}: joint {j!r} is neither a leg's nor the arm's (lock it on import, or list it)")
        aid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_ACTUATOR, j)
        if aid < 0 or not mj.actuator_ctrlrange[aid, 1] > 0:
            problems.append(f"{desc.model.name}: joint {j!r} has no torque motor with a ctrlrange (its torque limit)")
        nid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_NUMERIC, f"velocity_limit:{j}")
        if nid < 0 or not mj.numeric_data[mj.numeric_adr[nid]] > 0:
            problems.append(f"{desc.model.name}: joint {j!r} has no speed limit (custom numeric 'velocity_limit:{j}')")
    if abs(pin.computeTotalMass(pm) - float(np.sum(mj.body_mass))) > 1e-9 * max(1.0, float(np.sum(mj.body_mass))):
        problems.append(f"{desc.model.name}: MuJoCo's mass {np.sum(mj.body_mass):.9g} kg and Pinocchio's "
                        f"{pin.computeTotalMass(pm):.9g} kg differ")
    if problems:
        return desc, problems
    from .robot import Robot
    from .start import start_configuration

    try:
        robot = Robot(description=desc)
        q = start_configuration(robot)
    except (WaiterError, RuntimeError) as exc:
        return desc, problems + [f"start: {exc}"]
    problems += _agreement(robot, q)
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    for i in np.flatnonzero((q[7:] < lo - 1e-9) | (q[7:] > hi + 1e-9)):
        problems.append(f"start: joint {robot.joint_names[i]!r} at {q[7 + i]:.3f} rad is outside its range [{lo[i]:.3f}, {hi[i]:.3f}]")
    high = highest_part_above_object(robot, q)
    if high is not None:
        problems.append(f"start: the robot's {high[0]!r} reaches {high[1]:.3f} m, above the object's top at {high[2]:.3f} m: "
                        "it would hit the course's lintel, laid from the object's height (raise the tray's mount or choose "
                        "another arm.start)")
    margin = static_margin(robot, q)
    if margin is None:
        problems.append(f"standing: no ground forces inside friction cones of mu = {STATIC_FRICTION} with joint torques within their "
                        f"limits carry the robot and a {STATIC_OBJECT_MASS} kg object in the standing posture")
    return desc, problems


def _agreement(robot, q: np.ndarray) -> list[str]:
    """MuJoCo's and Pinocchio's mass matrices at the start (the single-model rule)."""
    m = robot.mj_model
    d = mujoco.MjData(m)
    smap = robot.state_map(m)
    smap.to_mujoco(q, np.zeros(robot.nv), d.qpos, d.qvel)
    mujoco.mj_forward(m, d)
    M = dense_mass_matrix(m, d)
    T = smap.velocity_transform(d.qpos)
    Mp = pin.crba(robot.model, robot.model.createData(), q)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    err = float(np.max(np.abs(Mp - T.T @ M[np.ix_(smap.qvel_index, smap.qvel_index)] @ T)))
    return [] if err < 1e-8 else [f"model: MuJoCo's and Pinocchio's mass matrices differ by {err:.2e} at the start"]


def highest_part_above_object(robot, q: np.ndarray, object_side: float | None = None):
    """(body, its top z, the object's top z) when a part of the robot other than the tray stands
    above the object's top at configuration q; else None."""
    m = robot.mj_model
    d = mujoco.MjData(m)
    robot.state_map(m).to_mujoco(q, np.zeros(robot.nv), d.qpos, d.qvel)
    mujoco.mj_forward(m, d)
    side = robot.object_side if object_side is None else object_side
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, robot.description.tray.site)
    top_obj = float(d.site_xpos[site][2]) + side
    tray = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, robot.description.tray.body)
    best = None
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == tray:
            continue
        R = d.geom_xmat[g].reshape(3, 3)
        top = float(d.geom_xpos[g][2] + R[2] @ m.geom_aabb[g, :3] + np.abs(R[2]) @ m.geom_aabb[g, 3:])
        if top > top_obj and (best is None or top > best[1]):
            best = (m.body(m.geom_bodyid[g]).name, top, top_obj)
    return best


def trailing_reach(robot, q: np.ndarray, height: float, direction: np.ndarray) -> tuple[float, str] | None:
    """(distance, body): how far behind the object's CoM, against the horizontal unit ``direction``
    of travel, the robot reaches with a part that stands higher than ``height`` at configuration q
    and lies (in part) outside the tray's footprint; None when every such part is under the tray.

    Parts under the tray and below its top pass under a lintel whenever the tray does; the others
    (an elbow, a shoulder behind the tray) pass it later, so the course's object path keeps the object
    under the lintel until they have passed (:func:`planners.object_path.allowed_height`)."""
    m = robot.mj_model
    d = mujoco.MjData(m)
    robot.state_map(m).to_mujoco(q, np.zeros(robot.nv), d.qpos, d.qvel)
    mujoco.mj_forward(m, d)
    tray = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, robot.description.tray.body)
    tray_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.description.tray.geom)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, robot.description.tray.site)
    u = np.array([direction[0], direction[1], 0.0]) / np.linalg.norm(direction[:2])
    centre = d.site_xpos[site]

    def extent(g: int) -> tuple[float, float, float]:
        """(top z, the nearest and the farthest distance behind the tray's centre) of geom g's box."""
        R = d.geom_xmat[g].reshape(3, 3)
        c = d.geom_xpos[g] + R @ m.geom_aabb[g, :3]
        h = np.abs(R) @ m.geom_aabb[g, 3:]
        behind, half = float(-(c - centre) @ u), float(np.abs(u) @ h)
        return float(c[2] + h[2]), behind - half, behind + half

    tray_far = extent(tray_geom)[2]
    best = None
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == tray:
            continue
        top, _, far = extent(g)
        if top > height and far > tray_far and (best is None or far > best[0]):
            best = (far, m.body(m.geom_bodyid[g]).name)
    return best


def static_margin(robot, q: np.ndarray) -> float | None:
    """The largest t such that forces with normal components >= t carry the robot and the object
    standing at q, inside friction pyramids of mu = STATIC_FRICTION and with torques within limits;
    None when no forces do (an LP)."""
    from scipy.optimize import linprog

    m, d = robot.model, robot.model.createData()
    g = pin.computeGeneralizedGravity(m, d, q).copy()
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    J_obj = pin.getFrameJacobian(m, d, robot.frame_ids["object_com"], pin.LOCAL_WORLD_ALIGNED)[:3]
    g += J_obj.T @ np.array([0.0, 0.0, 9.81 * STATIC_OBJECT_MASS])
    Js = [pin.getFrameJacobian(m, d, robot.frame_ids[f], pin.LOCAL_WORLD_ALIGNED)[:3] for f in robot.foot_frames]
    JT = np.hstack([J.T for J in Js])  # nv x 12
    n = JT.shape[1]
    # variables: f (12), t; maximise t
    A_eq = np.hstack([JT[:6], np.zeros((6, 1))])
    b_eq = g[:6]
    rows, rhs = [], []
    mu = STATIC_FRICTION / np.sqrt(2.0)  # the inner pyramid of the cone
    for i in range(4):
        for axis in (0, 1):
            for sgn in (1.0, -1.0):
                r = np.zeros(n + 1)
                r[3 * i + axis], r[3 * i + 2] = sgn, -mu
                rows.append(r)
                rhs.append(0.0)
        r = np.zeros(n + 1)
        r[3 * i + 2], r[n] = -1.0, 1.0  # t <= f_z
        rows.append(r)
        rhs.append(0.0)
    tau_lim = robot.limits.effort
    for sgn in (1.0, -1.0):  # tau = g_j - J_j' f within +-limit
        rows += [np.concatenate([-sgn * JT[6 + k], [0.0]]) for k in range(robot.nj)]
        rhs += list(tau_lim - sgn * g[6:])
    c = np.zeros(n + 1)
    c[n] = -1.0
    res = linprog(c, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] * n + [(None, None)], method="highs")
    if not res.success or res.x[n] < 0:
        return None
    return float(res.x[n])
