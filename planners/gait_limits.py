"""What the trot can do at a commanded speed: the swing legs' joint speeds, checked before a run.

At speed ``v`` a trot with four-leg stance phases (``stance_s``) and diagonal swings (``swing_s``)
has a cycle of 2 (stance_s + swing_s), in which each foot swings once: its step is
L = 2 v (stance_s + swing_s) long, covered in ``swing_s`` by the swing profile of
:func:`planners.swing.swing_trajectory` (a quintic smoothstep forward, peak speed 15/8 L / swing_s,
and two cubics up and down by ``step_height``). Relative to the trunk, which moves on at ``v``,
the foot's velocity is v_foot - v; the leg's joints must produce it: q_dot = J_leg^-1 (v_foot - v)
with J_leg the foot point's 3 x 3 Jacobian in the leg's own joints at the start pose.

:func:`peak_swing_joint_speed` is that largest joint speed over the swing and the four legs, and
:func:`fit_gait` keeps the configured timing when it stays within the joint speed limit and
otherwise lengthens the swing and shortens the four-leg stance (the step frequency falls, the
ratio step length / swing time with it) until it does, or says that no trot of this robot carries
that speed. The estimate ignores the trunk's rotation and the legs' own motion during the step;
on the default course (0.15 m/s, 0.05 m steps) it gives 5.5 rad/s where the simulation peaks at
5.9 (the limit is 6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots import Robot
from robots.errors import ParameterError

from .swing import swing_trajectory

SPEED_MARGIN = 0.95
"""The estimate's joint speed may use this fraction of the limit (the rest is for the trunk's
sway, the Raibert correction and touchdown errors)."""
MIN_STANCE_S = 0.05
MAX_SWING_S = 0.25


@dataclass(frozen=True)
class GaitTiming:
    stance_s: float
    swing_s: float
    peak_joint_speed: float
    """Estimated largest joint speed of a swing leg (rad/s) with this timing."""
    adapted: bool


def step_length(speed: float, stance_s: float, swing_s: float) -> float:
    """Length (m) of each foot's step: the trunk's travel in one trot cycle."""
    return 2.0 * speed * (stance_s + swing_s)


def peak_swing_joint_speed(robot: Robot, q: np.ndarray, direction: np.ndarray, speed: float, stance_s: float,
                           swing_s: float, step_height: float, samples: int = 60) -> float:
    """The largest leg joint speed (rad/s) of a step at ``speed`` along ``direction`` (world, horizontal)
    with the robot at configuration ``q`` (Pinocchio's), over the swing of every leg."""
    m, d = robot.model, robot.model.createData()
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    u = np.array([direction[0], direction[1], 0.0], float)
    u /= np.linalg.norm(u)
    L = step_length(speed, stance_s, swing_s)
    ts = np.linspace(0.0, swing_s, samples)
    _, v_foot, _ = swing_trajectory(-0.5 * L * u, 0.5 * L * u, step_height, swing_s, ts)
    v_rel = v_foot - speed * u
    peak = 0.0
    for leg, frame in enumerate(robot.foot_frames):
        J = pin.getFrameJacobian(m, d, robot.frame_ids[frame], pin.LOCAL_WORLD_ALIGNED)[:3, 6:]
        cols = np.flatnonzero(robot.leg_of_joint == leg)
        qd = np.linalg.solve(J[:, cols], v_rel.T)
        peak = max(peak, float(np.abs(qd).max()))
    return peak


def fit_gait(robot: Robot, q: np.ndarray, direction: np.ndarray, speed: float, stance_s: float, swing_s: float,
             step_height: float, adapt: bool = True) -> GaitTiming:
    """The configured timing if its swing stays within ``SPEED_MARGIN`` of the leg joints' speed
    limit; else (with ``adapt``) the nearest timing that does, found by lengthening the swing (up to
    ``MAX_SWING_S``) and shortening the four-leg stance (down to ``MIN_STANCE_S``); else an error
    that names the speed and the fastest one this gait carries."""
    limit = SPEED_MARGIN * float(np.min(robot.limits.velocity[robot.leg_joint_index]))

    def peak(st, sw):
        return peak_swing_joint_speed(robot, q, direction, speed, st, sw, step_height)

    p0 = peak(stance_s, swing_s)
    if p0 <= limit:
        return GaitTiming(stance_s, swing_s, p0, False)
    if adapt:
        for sw in np.arange(swing_s, MAX_SWING_S + 1e-9, 0.005):
            for st in np.arange(stance_s, MIN_STANCE_S - 1e-9, -0.01):
                p = peak(float(st), float(sw))
                if p <= limit:
                    return GaitTiming(float(st), float(sw), p, True)
    fastest = max_speed(robot, q, direction, MIN_STANCE_S if adapt else stance_s, MAX_SWING_S if adapt else swing_s,
                        step_height, limit)
    raise ParameterError("planner.speed", speed,
                         f"at most {fastest:.2f} m/s for this trot (step height {step_height} m; the swing legs' joints "
                         f"would need {p0:.1f} rad/s with stance {stance_s} s / swing {swing_s} s, the limit with "
                         f"margin is {limit:.1f} rad/s)")


def max_speed(robot: Robot, q: np.ndarray, direction: np.ndarray, stance_s: float, swing_s: float, step_height: float,
              limit: float) -> float:
    """The fastest speed (m/s, to 0.01) whose swing stays within ``limit`` (rad/s) with this timing."""
    lo, hi = 0.0, 2.0
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak_swing_joint_speed(robot, q, direction, mid, stance_s, swing_s, step_height) <= limit else (lo, mid)
    return lo
