"""The scenario runner: one episode of config -> scene -> (planner -> controller -> MuJoCo) -> log.

Per tick: read the simulator's state, convert it to Pinocchio's conventions, ask the planner for
references, run the controller, write the torques (this span is ``tick_us``), step MuJoCo, log.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from planners import Planner, PlannerState, StandPlanner
from planners.gait import TrotScheduler
from planners.object_path import plan_object_path
from planners.walking import WalkingPlanner
from robots import Robot, build_scene
from robots.scenes import Scene
from wbc.controller import STAGES, WholeBodyController

from .config import Config
from .metrics import compute_metrics
from .perturb import Perturbations
from .runlog import MAX_TRAY_CONTACTS, RunLog, save_log

DEFAULT_DURATION = {"stand": 5.0}
SETTLE_S = 2.0
FAILING_TICKS_STOP = 100
"""An episode stops after this many consecutive failed QPs (0.1 s at 1 kHz): the run has failed
(its status is the first failure) and an infeasible QP every tick only burns the fallbacks' time."""


def make_planner(cfg: Config, scene: Scene, object_start: np.ndarray | None = None) -> Planner:
    """The planner of the scenario: ``stand`` holds the start; ``walk`` and ``course`` carry the
    object along the trajectory of ``planner.name`` with the trot of ``[planner]``, from
    ``object_start`` (the object's measured start, default the course's) to the course's goal."""
    if cfg.scenario.name == "stand":
        return StandPlanner(cfg.controller.min_normal_force)
    pc = cfg.planner
    course = scene.course
    if object_start is not None:
        course = dataclasses.replace(course, object_start=tuple(float(x) for x in object_start))
    if pc.name == "ocp":
        from planners.ocp import plan_ocp

        o = scene.obj
        traj = plan_ocp(course, o.mass, o.side, o.friction, cfg.controller.cone, cfg.controller.cone_edges, pc.ocp_options(),
                        clearance=pc.clearance, start_delay_s=pc.start_delay, ramp_s=pc.ramp)
    else:
        traj = plan_object_path(pc.name, course, scene.obj.side, pc.speed, clearance=pc.clearance,
                                start_delay_s=pc.start_delay, ramp_s=pc.ramp)
    gait = TrotScheduler(pc.stance_time, pc.swing_time, cfg.controller.min_normal_force, cfg.controller.normal_force_ramp_s,
                         start_s=pc.start_delay)
    return WalkingPlanner(traj, gait, step_height=pc.step_height, com_drop=pc.com_drop, raibert_gain=pc.raibert_gain)


@dataclass
class SimReader:
    """Reads the simulator's state into preallocated arrays (MuJoCo -> Pinocchio and log terms)."""

    scene: Scene

    def __post_init__(self) -> None:
        sc, m = self.scene, self.scene.model
        self.smap = sc.robot.state_map(m)
        self.q = np.zeros(sc.robot.nq)
        self.v = np.zeros(sc.robot.nv)
        self.tray_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tray_top")
        self.foot_sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in ("fl", "fr", "bl", "br")]
        self.trunk = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self._is_world = m.geom_bodyid == 0
        self._is_wall = np.zeros(m.ngeom, dtype=bool)
        self._is_wall[sc.wall_geoms] = True
        self._foot_of = np.full(m.ngeom, -1)
        self._foot_of[sc.foot_geoms] = np.arange(4)
        self._f6 = np.zeros(6)
        self.quat = np.zeros(4)

    def read(self) -> None:
        d = self.scene.data
        self.smap.to_pinocchio(d.qpos, d.qvel, self.q, self.v)

    def contacts(self) -> tuple[np.ndarray, bool]:
        """Simulator foot touchdown per foot (a contact with the floor or a block whose normal is
        within 45 degrees of vertical: bumping into a block's side is not a touchdown), and whether
        anything of the robot or the object touches the wall."""
        d = self.scene.data
        touch = np.zeros(4, dtype=bool)
        if d.ncon == 0:
            return touch, False
        con = d.contact
        g1, g2 = con.geom1, con.geom2
        wall = bool(np.any(self._is_wall[g1] | self._is_wall[g2]))
        upright = np.abs(con.frame[:, 2]) >= 0.7
        f1, f2 = self._foot_of[g1], self._foot_of[g2]
        touch[f1[upright & (f1 >= 0) & self._is_world[g2]]] = True
        touch[f2[upright & (f2 >= 0) & self._is_world[g1]]] = True
        return touch, wall

    def tray_contacts(self, R_tray: np.ndarray, p_tray: np.ndarray, p_obj: np.ndarray, forces, points, wrench) -> int:
        """Fill the simulator's tray-on-object forces/points (tray frame) and the net wrench; return count."""
        sc, m, d = self.scene, self.scene.model, self.scene.data
        forces[:] = 0.0
        points[:] = 0.0
        wrench[:] = 0.0
        if d.ncon == 0:
            return 0
        con = d.contact
        g1, g2 = con.geom1, con.geom2
        idx = np.flatnonzero(((g1 == sc.tray_geom) & (g2 == sc.object_geom)) | ((g1 == sc.object_geom) & (g2 == sc.tray_geom)))
        k = idx.size
        if k == 0:
            return 0
        f = np.empty((k, 3))
        for j, i in enumerate(idx):
            mujoco.mj_contactForce(m, d, i, self._f6)
            f[j] = self._f6[:3]
        # contact frame rows are (normal, tangent1, tangent2): f_world = frame^T f_contact; MuJoCo's
        # force acts on geom2 along the normal (geom1 -> geom2), so flip it when the object is geom1
        f_world = np.einsum("kji,kj->ki", con.frame[idx].reshape(-1, 3, 3), f)
        f_world[g1[idx] == sc.object_geom] *= -1.0
        pos = con.pos[idx]
        n = min(k, MAX_TRAY_CONTACTS)
        forces[:n] = f_world[:n] @ R_tray
        points[:n] = (pos[:n] - p_tray) @ R_tray
        wrench[:3] = f_world.sum(axis=0) @ R_tray
        r = pos - p_obj
        torque = np.array([  # sum of r x f (numpy's cross costs more than the rest of this function)
            (r[:, 1] * f_world[:, 2] - r[:, 2] * f_world[:, 1]).sum(),
            (r[:, 2] * f_world[:, 0] - r[:, 0] * f_world[:, 2]).sum(),
            (r[:, 0] * f_world[:, 1] - r[:, 1] * f_world[:, 0]).sum(),
        ])
        wrench[3:] = torque @ R_tray
        return k


def run_episode(
    cfg: Config,
    *,
    log_path: str | None = None,
    progress: bool = False,
    keep_log: bool = False,
    video: str | None = None,
    view: bool = False,
    extra_terms: list | tuple = (),
    export_qps: tuple[int, str] | None = None,
) -> dict:
    """Run one episode of ``cfg`` and return its summary (the JSON contract of the design).

    ``export_qps = (N, DIR)`` saves the QPs of N ticks spread evenly over the run as qpsolvers
    ``Problem`` files ``DIR/tick<k>.npz`` (see ``benchmarks/whole_body_qps.py``).

    ``video`` renders an MP4 offscreen; ``view`` opens MuJoCo's passive viewer. Both run outside
    the timed controller tick but inside the simulation loop's wall time. ``extra_terms`` are user
    QP terms (:class:`wbc.tasks.QPTerm`) added to the controller's QP.
    """
    t_setup = time.perf_counter()
    robot = Robot()
    obj = cfg.object_spec()
    scene = build_scene(cfg.scenario.name, obj, ground_friction=cfg.sim.ground_friction, timestep=cfg.sim.timestep, robot=robot,
                        walk_length=cfg.scenario.walk_length)
    ctrl = WholeBodyController(robot, cfg.controller, obj, extra_terms)
    m, d = scene.model, scene.data
    reader = SimReader(scene)
    perturb = Perturbations(cfg.perturb, cfg.scenario.seed)
    perturb.apply_start(scene, reader.smap.qpos_index)
    reader.read()
    ctrl.terms.update(reader.q, reader.v)
    planner = make_planner(cfg, scene, ctrl.terms.p_obj)
    perturb.schedule_push(planner.duration or DEFAULT_DURATION.get(cfg.scenario.name, 5.0))
    substeps = int(round(1.0 / (cfg.sim.timestep * cfg.controller.rate_hz)))
    dt = substeps * cfg.sim.timestep
    duration = cfg.scenario.duration or (planner.duration + SETTLE_S if planner.duration else DEFAULT_DURATION.get(cfg.scenario.name, 5.0))
    n_ticks = int(round(duration / dt))
    log = RunLog(n_ticks, robot.nj)
    L = log.data
    reader.read()
    terms = ctrl.terms
    terms.update(reader.q, reader.v)
    state = _planner_state(0.0, reader, terms, scene)
    planner.reset(state)
    push = np.asarray(cfg.sim.push_force, float)
    push_end = cfg.sim.push_start + cfg.sim.push_duration
    recorder = None
    if video:
        from .video import VideoRecorder

        recorder = VideoRecorder(m, video)
    viewer = None
    if view:
        from mujoco import viewer as mj_viewer

        viewer = mj_viewer.launch_passive(m, d)
    setup_s = time.perf_counter() - t_setup

    export_ticks = _export_ticks(export_qps, n_ticks)
    wall_t0 = time.perf_counter()
    last_print = wall_t0
    stop_reason = ""
    failing = 0
    for k in range(n_ticks):
        t = k * dt
        mujoco.mj_step1(m, d)  # kinematics and contacts of the current state (the log is consistent)
        tick0 = time.perf_counter()
        reader.read()
        perturb.measure(reader.q, reader.v)
        foot_contact, wall = reader.contacts()
        state = _planner_state(t, reader, terms, scene, foot_contact)
        refs, contact = planner.update(state)
        out = ctrl.step(reader.q, reader.v, refs, contact)
        d.ctrl[reader.smap.ctrl_index] = perturb.actuate(out.tau)
        tick1 = time.perf_counter()
        d.xfrc_applied[reader.trunk, :3] = (push if cfg.sim.push_start <= t < push_end else 0.0) + perturb.push(t)
        i = log.row()
        _log_row(L, i, t, scene, reader, ctrl, refs, contact, out, foot_contact, wall)
        L["tick_us"][i] = (tick1 - tick0) * 1e6
        log.commit()
        if k in export_ticks:
            _export_qp(ctrl.qp, export_qps[1], k)
        mujoco.mj_step2(m, d)
        for _ in range(substeps - 1):
            mujoco.mj_step(m, d)
        _log_tray_contacts(L, i, scene, reader)
        L["object_acc"][i, :3] = d.qacc[scene.object_qvel : scene.object_qvel + 3]
        R_obj = d.xmat[scene.object_body].reshape(3, 3)
        L["object_acc"][i, 3:] = R_obj @ d.qacc[scene.object_qvel + 3 : scene.object_qvel + 6]
        if recorder is not None:
            recorder.maybe_capture(t, d)
        if viewer is not None:
            if not viewer.is_running():
                break
            viewer.sync()
        if progress and time.perf_counter() - last_print > 1.0:
            last_print = time.perf_counter()
            print(f"\r  t = {t:6.2f} / {duration:.2f} s   realtime x{t / max(last_print - wall_t0, 1e-9):.2f}   QP failures {ctrl.failures}", end="", file=sys.stderr, flush=True)
        failing = failing + 1 if L["qp_status"][i] else 0
        if _terminal(L, i, scene) or failing >= FAILING_TICKS_STOP:
            stop_reason = "terminal"
            break
    wall_s = time.perf_counter() - wall_t0
    if recorder is not None:
        recorder.close()
    if viewer is not None:
        viewer.close()
    if progress:
        print(file=sys.stderr)
    arrays = log.arrays()
    arrays.update(
        mu=obj.friction, mass=obj.mass, side=obj.side, dt=dt, scenario=cfg.scenario.name,
        object_goal=np.asarray(_goal(scene, cfg), float), config_json=json.dumps(cfg.to_dict()),
    )
    metrics = compute_metrics(arrays)
    sim_time = log.n * dt
    summary = {
        "status": metrics["status"],
        "success": metrics["success"],
        "sim_time_s": sim_time,
        "wall_time_s": wall_s,
        "realtime_factor": sim_time / wall_s if wall_s > 0 else float("inf"),
        **{k: v for k, v in metrics.items() if k not in ("status", "success")},
        "tick_us": _stats(arrays["tick_us"], ("median", "p99", "max")),
        "latency_hist": latency_histograms(arrays),
        "solve_us": _stats(arrays["solve_us"], ("median", "p99", "max")),
        "stage_us": {s: _stats(arrays[f"{s}_us"], ("median", "p99", "max")) for s in STAGES},
        "deadline_misses": int(np.sum(arrays["tick_us"] > dt * 1e6)),
        "fallback_solves": ctrl.fallbacks,
        "setup_s": setup_s,
        "planning_s": getattr(getattr(planner, "traj", None), "planning_time_s", 0.0),
        "compile_s": ctrl.compiled.compile_time_s,
        "terms": ctrl.terms_mode,
        "terms_backend": ctrl.terms.backend,
        "terms_compile_s": ctrl.terms.compile_time_s,
        "codegen": ctrl.compiled.mode,
        "stopped_early": bool(stop_reason),
        "perturbations": perturb.describe(),
        "config": cfg.to_dict(),
    }
    if log_path:
        save_log(arrays, log_path)
    if keep_log:
        summary["_log"] = arrays
    return summary


LATENCY_BINS_US = np.geomspace(10.0, 1e5, 81)
"""Bin edges (us) of the per-run latency histograms: 20 bins per decade from 10 us to 100 ms."""


def latency_histograms(arrays: dict) -> dict:
    """Counts of the tick and per-stage latencies in :data:`LATENCY_BINS_US` (campaign plots merge them)."""
    out = {"edges_us": LATENCY_BINS_US.tolist()}
    for name in ("tick", *STAGES):
        x = np.clip(arrays[f"{name}_us"], LATENCY_BINS_US[0], LATENCY_BINS_US[-1])
        out[name] = np.histogram(x, LATENCY_BINS_US)[0].tolist()
    return out


def _export_ticks(export_qps: tuple[int, str] | None, n_ticks: int) -> set[int]:
    if not export_qps or export_qps[0] <= 0:
        return set()
    Path(export_qps[1]).mkdir(parents=True, exist_ok=True)
    return set(np.linspace(0, n_ticks - 1, export_qps[0] + 2)[1:-1].round().astype(int).tolist())


def _export_qp(qp, directory: str, tick: int) -> None:
    from wbc.solvers.qpsolvers_backend import to_qpsolvers_problem

    if qp.b_soc.size:  # exact cones are not a QP: nothing to export
        return
    to_qpsolvers_problem(qp).save(str(Path(directory) / f"tick{tick:06d}.npz"))


def _goal(scene: Scene, cfg: Config):
    return scene.course.object_goal if cfg.scenario.name != "stand" else scene.course.object_start


def _stats(x: np.ndarray, which) -> dict:
    x = np.asarray(x, float)
    if x.size == 0:
        return {w: float("nan") for w in which}
    f = {"median": np.median, "p99": lambda a: np.percentile(a, 99), "max": np.max, "mean": np.mean}
    return {w: float(f[w](x)) for w in which}


def _planner_state(t, reader: SimReader, terms, scene: Scene, foot_contact=None) -> PlannerState:
    d = scene.data
    return PlannerState(
        t=t,
        com=terms.com.copy(),
        com_vel=terms.vcom.copy(),
        base_pos=d.qpos[reader.smap.qpos_index[:3]].copy(),
        base_quat=d.qpos[reader.smap.qpos_index[3:7]].copy(),
        obj_pos=terms.p_obj.copy(),
        obj_quat=_quat(terms.R_obj),
        feet=terms.p_feet.T.copy(),
        foot_contact=np.ones(4, dtype=bool) if foot_contact is None else foot_contact,
    )


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    return q


def _log_row(L, i, t, scene: Scene, reader: SimReader, ctrl, refs, contact, out, foot_contact, wall) -> None:
    d = scene.data
    oq, ov = scene.object_qpos, scene.object_qvel
    L["t"][i] = t
    L["object_pos"][i] = d.qpos[oq : oq + 3]
    L["object_quat_wxyz"][i] = d.qpos[oq + 3 : oq + 7]
    R_obj = d.xmat[scene.object_body].reshape(3, 3)
    L["object_vel"][i, :3] = d.qvel[ov : ov + 3]
    L["object_vel"][i, 3:] = R_obj @ d.qvel[ov + 3 : ov + 6]
    L["object_pos_ref"][i] = refs.obj_pos
    L["tray_pos"][i] = d.site_xpos[reader.tray_site]
    mujoco.mju_mat2Quat(reader.quat, d.site_xmat[reader.tray_site])
    L["tray_quat_wxyz"][i] = reader.quat
    qi = reader.smap.qpos_index
    L["base_pos"][i] = d.qpos[qi[:3]]
    L["base_quat_wxyz"][i] = d.qpos[qi[3:7]]
    L["base_vel"][i] = reader.v[:6]
    L["com_pos"][i] = ctrl.terms.com
    L["com_pos_ref"][i] = refs.com_pos
    L["tray_forces_qp"][i] = out.tray_forces
    L["ground_forces_qp"][i] = out.ground_forces
    L["stance"][i] = contact.stance
    L["foot_contact"][i] = foot_contact
    L["feet_pos"][i] = ctrl.terms.p_feet.T
    L["joint_pos"][i] = reader.q[7:]
    L["joint_vel"][i] = reader.v[6:]
    L["tau"][i] = out.tau
    L["wall_contact"][i] = wall
    if ctrl.observer is not None:
        L["observer_base_force"][i] = ctrl.observer.base_force_world(ctrl.terms.R_base)
    for s in STAGES:
        L[f"{s}_us"][i] = out.timings[s] * 1e6
    L["qp_status"][i] = 0 if out.success else 1


def _log_tray_contacts(L, i: int, scene: Scene, reader: SimReader) -> None:
    """The simulator's tray/object contact forces of the tick's last step, read after it: MuJoCo
    computes the constraint forces in mj_step2, so between mj_step1 and mj_step2 ``efc_force``
    still holds the previous step's forces, indexed by the previous step's constraints."""
    d = scene.data
    L["tray_contacts_sim"][i] = reader.tray_contacts(
        d.site_xmat[reader.tray_site].reshape(3, 3), d.site_xpos[reader.tray_site], d.xpos[scene.object_body],
        L["tray_forces_sim"][i], L["tray_points_sim"][i], L["tray_wrench_sim"][i],
    )


def _terminal(L, i: int, scene: Scene) -> bool:
    """Stop early on a fall, a drop or a wall contact (and, in the loop, persistent QP failure)."""
    if L["wall_contact"][i] or L["base_pos"][i, 2] < 0.2:
        return True
    rel = L["object_pos"][i] - L["tray_pos"][i]
    return bool(np.linalg.norm(rel) > 2.0 * scene.obj.side + 0.1)
