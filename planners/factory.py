"""The planner of a scenario, built from the ``[planner]`` section."""

from __future__ import annotations

import dataclasses

import numpy as np

from robots.scenes import Scene
from wbc.gains import gain_scale

from .base import Planner, StandPlanner
from .com_mpc import ComMPC
from .mpc_worker import ComMPCWorker
from .config import PlannerConfig
from .gait import TrotScheduler
from .gait_limits import fit_gait
from .object_path import plan_object_path
from .terrain import HeightMap, TerrainFootholds
from .walking import WalkingPlanner

PEAK_NORMAL_FORCE = 250.0
"""The scheduler's peak normal force per foot (N) on DogBot; scaled by the robot's mass (wbc.gains)."""
SETTLE_S = 2.0
"""Seconds a walking episode goes on after the planned motion ends (the object comes to rest)."""


def make_planner(cfg: PlannerConfig, scene: Scene, dt: float, object_start: np.ndarray | None = None) -> Planner:
    """The planner of ``scene``: ``stand`` holds the start; ``walk`` and ``course`` carry the object
    along the trajectory of ``cfg.name`` with the trot of ``cfg``, from ``object_start`` (the object's
    measured start, default the course's) to the course's goal. ``dt`` is the control period."""
    if scene.name == "stand":
        return StandPlanner(cfg.min_normal_force)
    course = scene.course
    if object_start is not None:
        course = dataclasses.replace(course, object_start=tuple(float(x) for x in object_start))
    o = scene.obj
    if cfg.name == "ocp":
        from .ocp import plan_ocp

        traj = plan_ocp(course, o.mass, o.side, o.friction, cfg.ocp_cone, cfg.ocp_cone_edges, cfg.ocp_options(),
                        clearance=cfg.clearance, start_delay_s=cfg.start_delay, ramp_s=cfg.ramp)
    else:
        traj = plan_object_path(cfg.name, course, o.side, cfg.speed, clearance=cfg.clearance,
                                start_delay_s=cfg.start_delay, ramp_s=cfg.ramp)
    direction = np.subtract(course.object_goal, course.object_start)
    timing = fit_gait(scene.robot, scene.q_start, direction, cfg.speed, cfg.stance_time, cfg.swing_time, cfg.step_height,
                      adapt=cfg.adapt_gait)
    gait = TrotScheduler(timing.stance_s, timing.swing_s, cfg.min_normal_force, cfg.normal_force_ramp_s, start_s=cfg.start_delay,
                         f_peak=PEAK_NORMAL_FORCE * gain_scale(scene.robot).mass)
    mpc = None
    if cfg.com == "mpc":
        mpc = (ComMPCWorker if cfg.mpc_worker else ComMPC)(scene.robot.mass, o.mass, cfg.mpc_options())
    terrain = TerrainFootholds(HeightMap(course.blocks), cfg.foothold_margin, cfg.foothold_top_margin, cfg.foothold_reach) if cfg.footholds == "terrain" else None
    planner = WalkingPlanner(traj, gait, dt, step_height=cfg.step_height, com_drop=cfg.com_drop,
                             raibert_gain=cfg.raibert_gain, settle_s=SETTLE_S, com_mpc=mpc,
                             foothold_height=cfg.foothold_height, terrain=terrain)
    planner.name = cfg.name
    planner.gait_timing = timing
    return planner
