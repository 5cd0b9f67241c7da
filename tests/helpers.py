"""Shared helpers of the test-suite (real scenes, real controller, real solvers)."""

from __future__ import annotations

import numpy as np

from benchmarks.config import load_config
from benchmarks.scenario import run_episode
from robots import ObjectSpec, Robot, build_scene
from robots.state import matrix_to_quat_wxyz
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.references import References


def stand(overrides=(), duration: float = 5.0, **kwargs) -> dict:
    """Run the stand scene (VM evaluation: no compilation in tests) and return summary + log."""
    cfg = load_config(None, ["scenario.name=stand", f"scenario.duration={duration}", "controller.codegen=vm", *overrides])
    return run_episode(cfg, keep_log=True, **kwargs)


def controller_at_start(config: ControllerConfig | None = None, obj: ObjectSpec | None = None):
    """A controller, its scene and references holding the start pose, evaluated at the start state."""
    robot = Robot()
    obj = obj or ObjectSpec()
    scene = build_scene("stand", obj, robot=robot)
    ctrl = WholeBodyController(robot, config or ControllerConfig(codegen="vm"), obj)
    smap = robot.state_map(scene.model)
    q, v = np.zeros(robot.nq), np.zeros(robot.nv)
    smap.to_pinocchio(scene.data.qpos, scene.data.qvel, q, v)
    ctrl.terms.update(q, v)
    t = ctrl.terms
    refs = References()
    refs.com_pos[:] = t.com
    refs.base_quat[:] = matrix_to_quat_wxyz(t.R_base)
    refs.obj_pos[:] = t.p_obj
    refs.obj_quat[:] = matrix_to_quat_wxyz(t.R_obj)
    refs.foot_pos[:] = t.p_feet.T
    return ctrl, scene, q, v, refs
