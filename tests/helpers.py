"""Shared helpers of the test-suite (real scenes, real controller, real solvers)."""

from __future__ import annotations

import numpy as np

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from benchmarks.episode.reader import SimReader
from robots import ObjectSpec, Robot, build_scene
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.estimate import StateEstimate
from wbc.references import References

VM = ["controller.codegen=vm"]
"""Tests of settings other than the defaults evaluate in CasADi's VM: no compilation per setting."""


def stand(overrides=(), duration: float = 2.0, **kwargs) -> dict:
    """Run the stand scene (VM evaluation unless overridden) and return summary + log."""
    cfg = load_config(None, ["scenario.name=stand", f"scenario.duration={duration}", *VM, *overrides])
    return run_episode(cfg, keep_log=True, **kwargs)


def controller_at_start(config: ControllerConfig | None = None, obj: ObjectSpec | None = None, v=None):
    """A controller, its state estimate at the start state (velocity ``v``, default zero) and
    references holding the start pose."""
    obj = obj or ObjectSpec()
    robot = Robot(object_side=obj.side)
    scene = build_scene("stand", obj, robot=robot)
    ctrl = WholeBodyController(robot, config or ControllerConfig(codegen="vm"), obj)
    est = StateEstimate(robot, ctrl.terms)
    SimReader(scene).read(est)
    est.update()
    refs = References()
    refs.com_pos[:] = est.com
    refs.base_quat[:] = est.base_quat_wxyz()
    refs.obj_pos[:] = est.obj_pos
    refs.obj_quat[:] = est.obj_quat_wxyz()
    refs.foot_pos[:] = est.feet
    if v is not None:
        est.v[:] = v
        est.update()
    ctrl.reset(est)
    return ctrl, est, refs


def swing_refs(refs: References, stance) -> References:
    """The swinging feet's references moved: lift 3 cm and step 2 cm toward -y."""
    refs.foot_pos[~np.asarray(stance)] += [0.0, -0.02, 0.03]
    return refs
