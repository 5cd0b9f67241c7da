"""The episode: config -> scene -> per tick (state -> estimate -> planner -> controller -> simulator) -> log.

:class:`Episode` builds everything once; :meth:`Episode.tick` is one control tick, read top to
bottom; :meth:`Episode.run` loops until the end or the stop rule, then summarises.
:func:`run_episode` is the one-call form.
"""

from __future__ import annotations

import json
import sys
import time
from typing import TYPE_CHECKING

import numpy as np

from planners import SETTLE_S, Planner, make_planner
from robots import Robot, build_scene
from wbc.controller import Controller, WholeBodyController
from wbc.estimate import StateEstimate
from wbc.robot_terms import make_robot_terms

from ..provenance import environment
from .hooks import TickHook, TickInfo
from .metrics import compute_metrics
from .perturb import Perturbations
from .reader import SimReader
from .recorder import TIMINGS, RunLog, save_log
from .stepper import SimStepper
from .stop import StopRule

if TYPE_CHECKING:  # pragma: no cover
    from ..config import Config

STAND_DURATION_S = 5.0
"""Length of the ``stand`` scenario when ``scenario.duration`` is 0."""
STOP_CHECK_TICKS = 10
"""The stop rule looks at the rows written since its last look every this many ticks."""
LATENCY_BINS_US = np.geomspace(10.0, 1e5, 81)
"""Bin edges (us) of the per-run latency histograms: 20 bins per decade from 10 us to 100 ms."""


class EpisodeResult(dict):
    """A run's summary (a dict: the JSON contract) with the run log as :attr:`log` (None unless kept).

    :meth:`log_frame` returns the log as a pandas DataFrame (see :func:`benchmarks.episode.log_frame`).
    """

    log: dict | None = None

    def log_frame(self):
        from .recorder import log_frame

        if self.log is None:
            raise ValueError("this run's log was not kept: run_episode(..., keep_log=True)")
        return log_frame(self.log)


def custom_controller(path: str, robot: Robot, cfg: "Config") -> Controller:
    """The controller ``module:factory`` names (``controller.custom``): ``factory(robot, cfg)`` returns
    an object with the :class:`~wbc.controller.Controller` protocol (``reset``, ``step``)."""
    import importlib
    import inspect

    from robots.errors import WaiterError

    module, _, name = path.partition(":")
    try:
        factory = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise WaiterError(f"controller.custom = {path!r}: cannot import it ({type(exc).__name__}: {exc}); "
                          "expected 'package.module:factory', importable here") from None
    try:
        inspect.signature(factory).bind(robot, cfg)
    except (TypeError, ValueError) as exc:
        raise WaiterError(f"controller.custom = {path!r} is not a factory(robot, cfg) ({exc}): it is not called") from None
    ctrl = factory(robot, cfg)
    if not (callable(getattr(ctrl, "reset", None)) and callable(getattr(ctrl, "step", None))):
        raise WaiterError(f"controller.custom = {path!r} returned {type(ctrl).__name__}, which has no reset() and step()")
    return ctrl


class Episode:
    """One episode of ``cfg``, built and ready to run.

    ``controller``: a :class:`~wbc.controller.Controller` to drive instead of the whole-body QP
    controller of ``cfg.controller`` (it gets the same state estimate, references and contact
    schedule, and its torques go through the same perturbations, log and metrics). ``tasks``: user
    :class:`~wbc.tasks.QPTask` pieces added to the default controller's QP. ``hooks``: per-tick hooks
    (:mod:`benchmarks.episode.hooks`).
    """

    def __init__(self, cfg: "Config", *, controller: Controller | None = None, tasks: list | tuple = (),
                 hooks: list[TickHook] | tuple = (), progress: bool = False, video: str | None = None,
                 view: bool = False) -> None:
        t_setup = time.perf_counter()
        self.cfg = cfg
        obj = cfg.object_spec()
        self.robot = robot = Robot(object_side=obj.side, description=cfg.robot.load())
        self.scene = scene = build_scene(cfg.scenario.name, obj, ground_friction=cfg.sim.ground_friction,
                                         timestep=cfg.sim.timestep, robot=robot, walk_length=cfg.scenario.walk_length)
        self.m, self.d = scene.model, scene.data
        self.estimate = StateEstimate(robot, make_robot_terms(robot, cfg.controller.terms, cfg.controller.codegen),
                                      cfg.controller.velocity_filter_hz, 1.0 / cfg.controller.rate_hz)
        if controller is None and cfg.controller.custom:
            controller = custom_controller(cfg.controller.custom, robot, cfg)
        if controller is None:
            controller = WholeBodyController(robot, cfg.controller, obj, terms=self.estimate.terms, tasks=tasks)
        self.controller = controller
        self.reader = SimReader(scene)
        self.perturb = Perturbations(cfg.perturb, cfg.scenario.seed)
        self.perturb.apply_start(scene, self.reader.smap.qpos_index)
        self.substeps = int(round(1.0 / (cfg.sim.timestep * cfg.controller.rate_hz)))
        self.dt = self.substeps * cfg.sim.timestep
        self.reader.read(self.estimate)
        self.estimate.update()
        self.planner: Planner = make_planner(cfg.planner, scene, self.dt, object_start=self.estimate.obj_pos.copy())
        self.perturb.schedule_push(self.planner.duration or STAND_DURATION_S)
        duration = cfg.scenario.duration or (self.planner.duration + SETTLE_S if self.planner.duration else STAND_DURATION_S)
        self.n_ticks = max(1, int(round(duration / self.dt)))
        self.log = RunLog(self.n_ticks, scene, robot.nq, robot.nv)
        self.stop = StopRule(obj.side, cfg.scenario.name)
        self.stepper = SimStepper(self.reader, self.log, self.estimate, self.substeps, stop=self.stop)
        self._prepared = -1  # the tick whose start the stepper has made
        self._bound: tuple | bool | None = None  # the arrays whose log rows the stepper copies (False: none)
        self._pushes = self._push_schedule()
        self.planner.reset(self.estimate)
        self.controller.reset(self.estimate)
        self.hooks = list(hooks)
        self._info = TickInfo(estimate=self.estimate, controller=self.controller, data=self.d) if self.hooks else None
        self.progress = progress
        self.recorder = None
        if video:
            from .video import VideoRecorder

            self.recorder = VideoRecorder(scene, video)
        self.viewer = None
        if view:
            from mujoco import viewer as mj_viewer

            self.viewer = mj_viewer.launch_passive(self.m, self.d)
        for h in self.hooks:
            if hasattr(h, "start"):
                h.start(self)
        self.setup_s = time.perf_counter() - t_setup

    def _push_schedule(self) -> list[tuple[int, int, np.ndarray]]:
        """(first tick, last tick + 1, force) of every push at the trunk: the configured one and the random one."""
        sim = self.cfg.sim
        pushes = [(sim.push_start, sim.push_start + sim.push_duration, np.asarray(sim.push_force, float))]
        pushes += self.perturb.pushes()
        out = []
        for start, end, force in pushes:
            if end > start and np.any(force):
                out.append((int(np.ceil(start / self.dt - 1e-9)), int(np.ceil(end / self.dt - 1e-9)), force))
        return out

    # ---------------------------------------------------------------------------------------------
    def tick(self, k: int) -> None:
        """Control tick k: read the state, update the estimate, plan, control, actuate, step, record.

        The simulator's parts are the stepper's (:mod:`.stepper`): the end of tick k (the step) and
        the start of tick k + 1 (``mj_step1``, the state read, its log row) are one call, so tick k
        begins with its state already read; ``tick_us`` and ``estimate_us`` count that read."""
        d, est, stepper = self.d, self.estimate, self.stepper
        t = k * self.dt
        if self._prepared != k:  # the first tick, or ticks not run in order
            stepper.prepare(k)
        t0 = time.perf_counter()
        self.perturb.measure(est.q, est.v)
        est.t = t
        est.update()
        t1 = time.perf_counter()
        refs, contact = self.planner.update(est)
        t2 = time.perf_counter()
        out = self.controller.step(est, refs, contact)
        d.ctrl[self.reader.smap.ctrl_index] = self.perturb.actuate(out.tau)
        t3 = time.perf_counter()
        sim = stepper.out
        read = sim.read_s
        times = (read + t3 - t0, read + t1 - t0, t2 - t1, t3 - t2, out.solve_time_s)
        bound = self._bound
        if bound and refs is bound[0] and contact is bound[1] and out is bound[2] and refs.vector is bound[3] \
                and contact.stance is bound[4] and out.tau is bound[5] and out.tray_forces is bound[6] \
                and out.ground_forces is bound[7] and out.base_force_estimate is bound[8]:
            self.log.record_times(k, t, out, sim.wall, times)  # the stepper's call copies the rest of the row
        else:
            self.log.record(k, t, est, refs, contact, out, sim.wall, times)
            self._bind_rows(refs, contact, out)
        if self._info is not None:
            info = self._info
            info.k, info.t, info.refs, info.contact, info.output = k, t, refs, contact, out
            for hook in self.hooks:
                hook(info)
        if self._pushes:
            self._apply_pushes(k)
        stepper.advance(k)
        self._prepared = k + 1

    def _bind_rows(self, refs, contact, out) -> None:
        """Let the stepper's call copy the run log's rows of this tick's arrays from the next tick on
        (its first call after this tick's row), as long as the planner and the controller hand back
        the same arrays (checked every tick); not with hooks, which run after the row is written."""
        if self._bound is None and not self.hooks and self.stepper.bind_control(
                self.log.control_rows(self.estimate, refs, contact, out)):
            self._bound = (refs, contact, out, refs.vector, contact.stance, out.tau, out.tray_forces, out.ground_forces,
                           out.base_force_estimate)
            return
        if self._bound:  # the arrays changed: their rows stay on the Python side from now on
            self.stepper.bind_control(())
        self._bound = False

    def _apply_pushes(self, k: int) -> None:
        for start, end, force in self._pushes:
            if k == start:
                self.d.xfrc_applied[self.scene.trunk_body, :3] += force
            elif k == end:
                self.d.xfrc_applied[self.scene.trunk_body, :3] -= force

    def _should_stop(self, k: int, wall: float) -> bool:
        """The stop rule on this tick's QP result, and every few ticks on the rows since the last look."""
        if self.stop.failed_tick(bool(self.log.data["qp_status"][k]), wall):
            return True
        if (k + 1) % STOP_CHECK_TICKS and k + 1 < self.n_ticks:
            return False
        return bool(self.stop.terminal(self.stepper.stop_bits(max(0, k + 1 - STOP_CHECK_TICKS), k + 1)))

    def run(self, log_path: str | None = None, keep_log: bool = False) -> EpisodeResult:
        """Run every tick (or until the stop rule), then summarise; ``log_path`` saves the run log."""
        wall_t0 = time.perf_counter()
        last_print = wall_t0
        k = -1
        interrupted = False
        try:
            for k in range(self.n_ticks):
                self.tick(k)
                now = time.perf_counter()
                if self.recorder is not None:
                    self.recorder.maybe_capture(k * self.dt, self.d)
                if self.viewer is not None:
                    if not self.viewer.is_running():
                        break
                    self.viewer.sync()
                    _pace(wall_t0, (k + 1) * self.dt)
                if self.progress and now - last_print > 1.0:
                    last_print = now
                    self._print_progress(k, now - wall_t0)
                if self._should_stop(k, now - wall_t0):
                    break
        except KeyboardInterrupt:
            interrupted = True
        wall_s = time.perf_counter() - wall_t0
        if self.recorder is not None:
            self.recorder.close()
        if self.viewer is not None:
            self.viewer.close()
        if self.progress:
            print(file=sys.stderr)
        result = self.summarise(wall_s, interrupted)
        if log_path:
            try:
                save_log(result.log, log_path)
                result["log_path"] = str(log_path)
            except OSError as exc:  # a full disk, an I/O error: the summary is still returned (and printed)
                result["log_error"] = f"{log_path}: {exc.strerror or exc}"
        if not keep_log:
            result.log = None
        for h in self.hooks:
            if hasattr(h, "finish"):
                h.finish(result)
        return result

    def _print_progress(self, k: int, elapsed: float) -> None:
        t = (k + 1) * self.dt
        fails = int(self.log.data["qp_status"][: k + 1].sum())
        print(f"\r  t = {t:6.2f} / {self.n_ticks * self.dt:.2f} s   realtime x{t / max(elapsed, 1e-9):.2f}   QP failures {fails}",
              end="", file=sys.stderr, flush=True)

    def summarise(self, wall_s: float, interrupted: bool = False) -> EpisodeResult:
        """The run's summary (the JSON contract) from its log, with the log attached."""
        cfg, obj = self.cfg, self.cfg.object_spec()
        arrays = self.log.arrays()
        arrays.update(mu=obj.friction, mass=obj.mass, side=obj.side, dt=self.dt, scenario=cfg.scenario.name,
                      object_goal=np.asarray(self.scene.course.object_goal if cfg.scenario.name != "stand"
                                             else self.scene.course.object_start, float),
                      config_json=json.dumps(cfg.to_dict()), joint_names=np.array(self.robot.joint_names),
                      leg_names=np.array(self.robot.leg_names), stop_reason=self.stop.reason)
        metrics = compute_metrics(arrays)
        if interrupted:
            metrics.update(status="interrupted", success=False)
        sim_time = self.log.n * self.dt
        describe = getattr(self.controller, "describe", None)
        summary = EpisodeResult({
            "status": metrics["status"],
            "success": metrics["success"],
            "sim_time_s": sim_time,
            "wall_time_s": wall_s,
            "realtime_factor": sim_time / wall_s if wall_s > 0 else float("inf"),
            **{k: v for k, v in metrics.items() if k not in ("status", "success")},
            "tick_us": _stats(arrays["tick_us"], ("median", "p99", "max")),
            "solve_us": _stats(arrays["solve_us"], ("median", "p99", "max")),
            "stage_us": {s: _stats(arrays[f"{s}_us"], ("median", "p99", "max")) for s in TIMINGS if s != "tick"},
            "latency_hist": latency_histograms(arrays),
            "deadline_misses": int(np.sum(arrays["tick_us"] > self.dt * 1e6)),
            "setup_s": self.setup_s,
            "planner": self.planner.describe(),
            "planning_s": self.planner.planning_time_s,
            "controller": describe() if callable(describe) else {"name": getattr(self.controller, "name", type(self.controller).__name__)},
            "terms": self.estimate.terms.mode,
            "terms_backend": self.estimate.terms.backend,
            "terms_compile_s": self.estimate.terms.compile_time_s,
            "stopped_early": bool(self.stop.reason) or interrupted,
            "stop_reason": "interrupted" if interrupted else self.stop.reason,
            "perturbations": self.perturb.describe(),
            "environment": environment(),
            "config": cfg.to_dict(),
        })
        summary.update({k: summary["controller"].get(k, v) for k, v in (("fallback_solves", 0), ("compile_s", 0.0))})
        summary.log = arrays
        return summary


def latency_histograms(arrays: dict) -> dict:
    """Counts of the tick and per-stage latencies in :data:`LATENCY_BINS_US` (campaign plots merge them)."""
    out = {"edges_us": LATENCY_BINS_US.tolist()}
    for name in TIMINGS:
        x = np.clip(arrays[f"{name}_us"], LATENCY_BINS_US[0], LATENCY_BINS_US[-1])
        out[name] = np.histogram(x, LATENCY_BINS_US)[0].tolist()
    return out


def _stats(x: np.ndarray, which) -> dict:
    x = np.asarray(x, float)
    if x.size == 0:
        return {w: float("nan") for w in which}
    f = {"median": np.median, "p99": lambda a: np.percentile(a, 99), "max": np.max, "mean": np.mean}
    return {w: float(f[w](x)) for w in which}


def _pace(wall_t0: float, sim_t: float) -> None:
    """Sleep until the wall clock catches up with the simulated time (the viewer runs in real time)."""
    ahead = sim_t - (time.perf_counter() - wall_t0)
    if ahead > 0:
        time.sleep(ahead)


def run_episode(cfg: "Config", *, log_path: str | None = None, progress: bool = False, keep_log: bool = False,
                video: str | None = None, view: bool = False, tasks: list | tuple = (), hooks: list | tuple = (),
                controller: Controller | None = None) -> EpisodeResult:
    """Run one episode of ``cfg`` and return its summary (:class:`EpisodeResult`).

    ``video`` renders an MP4 offscreen; ``view`` opens MuJoCo's passive viewer, paced to real time.
    Both run outside the timed controller tick but inside the loop's wall time. See :class:`Episode`
    for ``controller``, ``tasks`` and ``hooks``; ``keep_log`` keeps the run log as ``result.log``.
    """
    return Episode(cfg, controller=controller, tasks=tasks, hooks=hooks, progress=progress, video=video, view=view).run(
        log_path=log_path, keep_log=keep_log)

