"""The episode layer: hooks see every tick with this tick's state, one stop rule for the loop and the
status, and a controller of one's own driven through the same loop and metrics."""

import numpy as np
import pytest

from benchmarks.config import load_config
from benchmarks.episode import Episode, TickInfo, run_episode
from benchmarks.episode.loop import STOP_CHECK_TICKS
from benchmarks.episode.stop import failure_events, tilt_angle
from wbc.controller import ControlOutput

VM = ["controller.codegen=vm"]


class StateWitness:
    """A hook recording, per tick, the tick index and whether the estimate and planner see this tick's state."""

    def __init__(self) -> None:
        self.ticks, self.same_state, self.terms_fresh, self.planner_state = [], [], [], []

    def start(self, episode) -> None:
        self.episode = episode
        self.robot = episode.robot
        from wbc.robot_terms import RobotTerms

        self.reference = RobotTerms(episode.robot)

    def __call__(self, info: TickInfo) -> None:
        self.ticks.append(info.k)
        est = info.estimate
        # the estimate is the simulator's state of this tick (no perturbations configured)
        q, v = np.zeros_like(est.q), np.zeros_like(est.v)
        self.episode.reader.smap.to_pinocchio(info.data.qpos, info.data.qvel, q, v)
        self.same_state.append(np.allclose(q, est.q, atol=1e-12) and np.allclose(v, est.v, atol=1e-12))
        # and its robot terms are those of that state, computed independently
        self.reference.update(q, v)
        self.terms_fresh.append(np.allclose(self.reference.com, est.com, atol=1e-9)
                                and np.allclose(self.reference.p_feet, est.terms.p_feet, atol=1e-9))
        self.planner_state.append(info.t == pytest.approx(info.k * 1e-3))


def test_a_hook_sees_every_tick_with_this_ticks_state():
    witness = StateWitness()
    s = run_episode(load_config(None, ["scenario.name=walk", "scenario.duration=0.8", *VM]), hooks=[witness])
    n = round(s["sim_time_s"] / 1e-3)
    assert witness.ticks == list(range(n))
    assert all(witness.same_state) and all(witness.terms_fresh) and all(witness.planner_state)


class PDStand:
    """A tiny controller of one's own: joint PD about the start posture plus gravity and Coriolis
    compensation from the loop's robot terms; ``kick`` = (joint, start, end, torque) replaces one
    joint's torque for a while."""

    name = "pd_stand"

    def __init__(self, robot, kp=100.0, kd=5.0, kick=None) -> None:
        self.kp, self.kd, self.kick = kp, kd, kick
        self.robot = robot
        self.out = ControlOutput(np.zeros(robot.nj))

    def reset(self, estimate) -> None:
        self.q0 = estimate.q[7:].copy()

    def step(self, estimate, refs, contact) -> ControlOutput:
        t = estimate.terms
        tau = t.h[6:] + self.kp * (self.q0 - estimate.q[7:]) - self.kd * estimate.v[6:]
        if self.kick is not None and self.kick[1] <= estimate.t < self.kick[2]:
            tau[self.kick[0]] = self.kick[3]
        np.clip(tau, -self.robot.limits.effort, self.robot.limits.effort, out=self.out.tau)
        return self.out


def _run_with(controller_factory, overrides, seconds):
    from robots import Robot

    cfg = load_config(None, ["scenario.name=stand", f"scenario.duration={seconds}", *VM, *overrides])
    ep = Episode(cfg, controller=controller_factory(Robot()))
    return ep, ep.run(keep_log=True)


def test_a_controller_of_ones_own_runs_the_stand_scene_through_the_same_metrics():
    ep, s = _run_with(lambda robot: PDStand(robot), [], 1.0)
    assert s["controller"]["name"] == "pd_stand" and s["sim_time_s"] == pytest.approx(1.0)  # not stopped
    assert not s["fell"] and not s["dropped"] and s["base_min_height_m"] > 0.35
    # a joint PD holds the tray far less steadily than the QP; whatever it does, the status follows the slip
    assert s["status"] == ("slip" if s["slip_max_m"] > 0.005 else "success")
    assert s["peak_joint_speed"] > 0 and s["tick_us"]["median"] > 0
    assert np.isnan(s["R"])  # R is defined from a QP's tray forces: this controller has none
    assert 0 < s["R_sim"] < 0.375  # measured from the simulator whatever the controller; 0.37 is a level tray's


def _stop_and_status_agree(ep, s, event: str) -> None:
    log = s.log
    assert s["stopped_early"] and s["stop_reason"] == event
    from benchmarks.episode.metrics import object_in_tray

    ev = failure_events(object_in_tray(log), log["base_pos"][:, 2], tilt_angle(log["base_quat_wxyz"]),
                        log["wall_contact"], ep.scene.obj.side, "stand")
    first = int(np.argmax(ev[event]))
    assert ev[event].any() and len(log["t"]) - 1 - first < STOP_CHECK_TICKS  # stopped within one check of it
    assert s["dropped" if event == "drop" else "fell"]
    assert len(log["t"]) < ep.n_ticks


def test_the_loop_stops_on_a_fall_as_the_status_defines_it():
    """No torques at all: the robot collapses; the loop stops at the fall the status names."""
    class Limp(PDStand):
        def step(self, estimate, refs, contact):
            self.out.tau[:] = 0.0
            return self.out

    ep, s = _run_with(lambda robot: Limp(robot), [], 3.0)
    assert s["status"] in ("fall", "drop")
    _stop_and_status_agree(ep, s, "fall")


def test_the_loop_stops_on_a_drop_as_the_status_defines_it():
    """The robot stands (joint PD) and a wrist torque flips the tray: the object leaves it."""
    def flipper(robot):
        wrist = robot.joint_names.index("wrist_flexion")
        return PDStand(robot, kick=(wrist, 0.2, 0.6, 60.0))

    ep, s = _run_with(flipper, [], 3.0)
    assert not s["fell"]
    _stop_and_status_agree(ep, s, "drop")


def test_the_compiled_step_tests_each_state_for_the_stop_events_as_numpy_does():
    """The stepper's compiled call tests each state it reads for the stop events (sim_io.c): over an
    episode that falls and one that drops, its bits are numpy's stop_events of the same log rows
    (with their event among them), and an episode on the Python path (the bindings, numpy's look
    at the rows) stops at the same tick for the same reason."""
    from robots import Robot
    from benchmarks.episode.reader import SimReader
    from benchmarks.episode.stepper import SimStepper
    from benchmarks.episode.stop import STOP_EVENTS

    class Limp(PDStand):
        def step(self, estimate, refs, contact):
            self.out.tau[:] = 0.0
            return self.out

    def flipper(robot):
        return PDStand(robot, kick=(robot.joint_names.index("wrist_flexion"), 0.2, 0.6, 60.0))

    cfg = load_config(None, ["scenario.name=stand", "scenario.duration=3.0", *VM])
    for factory, event in ((Limp, "fall"), (flipper, "drop")):
        ends = []
        for compiled in (True, False):
            ep = Episode(cfg, controller=factory(Robot()))
            if not compiled:
                ep.reader = SimReader(ep.scene, compiled=False)
                ep.stepper = SimStepper(ep.reader, ep.log, ep.estimate, ep.substeps, compiled=False, stop=ep.stop)
            assert ep.stepper.compiled is compiled
            s = ep.run()
            ends.append((ep.log.n, s["stop_reason"]))
            if compiled:
                n = ep.log.n
                bits = ep.stepper.stop_bits(0, n)
                numpy_bits = SimStepper(ep.reader, ep.log, ep.estimate, ep.substeps, compiled=False, stop=ep.stop).stop_bits(0, n)
                assert np.array_equal(bits, numpy_bits)
                mask = 1 << STOP_EVENTS.index(event)
                assert not bits[0] and (bits[n - STOP_CHECK_TICKS : n] & mask).any()
        assert ends[0] == ends[1] and ends[0][1] == event and ends[0][0] < 3000


def test_the_run_log_rows_are_the_arrays_each_tick_handed_back_whether_or_not_they_stay_the_same():
    """The stepper's call copies a tick's rows of the arrays the planner and the controller hand back
    while they stay the same arrays; a controller that hands back new arrays (here from tick 50 on, a
    new output each tick) has its rows written from those, and every row is the torque it returned."""
    from robots import Robot

    class Fresh(PDStand):
        def __init__(self, robot) -> None:
            super().__init__(robot)
            self.given: list[np.ndarray] = []

        def step(self, estimate, refs, contact):
            out = super().step(estimate, refs, contact)
            if estimate.t >= 0.05 - 1e-9:
                out = ControlOutput(out.tau.copy())
            self.given.append(out.tau.copy())
            return out

    cfg = load_config(None, ["scenario.name=stand", "scenario.duration=0.2", *VM])
    ep = Episode(cfg, controller=Fresh(Robot()))
    assert ep.stepper.compiled
    ep.run(keep_log=True)
    assert ep._bound is False and ep.stepper.out.n_control == 0  # bound at the first tick, let go at tick 50
    given = np.array(ep.controller.given)
    assert given.shape[0] == ep.log.n == 200 and np.ptp(given[:, 0]) > 0
    assert np.array_equal(ep.log.data["tau"][: ep.log.n], given)
    q = ep.log.data["q"][: ep.log.n]
    assert np.array_equal(q[:, 7:], ep.log.data["qpos"][: ep.log.n, ep.reader.smap.qpos_index[7:]])


def test_the_loop_breakdown_times_every_part_once_per_tick_within_the_loop_wall_time():
    """`waiter phases`: each part of the tick timed once a tick (the simulator's step and the
    stepper's rows once per step, mj_step1 and the read once per state: the first tick's and one per
    step), every time non-negative, the parts together inside the loop's wall time; the episode is
    the one `waiter run` runs (the same log as without the timers)."""
    from benchmarks.measure.loop_phases import PARTS, measure, table

    cfg = load_config(None, ["scenario.name=stand", "scenario.duration=0.3"])
    out = measure(cfg)
    n, parts = out["ticks"], out["parts"]
    assert n == 300 and out["status"] == "success" and set(parts) == set(PARTS)
    for name in ("mj_step2 + substeps", "estimate (noise + robot terms)", "planner", "controller.step", "run log row", "stop rule"):
        assert parts[name].size == n, name
    for name in ("mj_step1", "state read", "stepper: log rows + call"):
        assert parts[name].size == n + 1, name
    assert all(np.all(parts[name] > -1e-6) for name in PARTS)
    assert parts["pushes + hooks"].size == 0  # no push configured, no hook
    assert sum(float(x.sum()) for x in parts.values()) < out["wall_s"]
    assert parts["controller.step"].sum() > parts["run log row"].sum()
    assert "| controller.step |" in table(out)
    plain = run_episode(cfg, keep_log=True).log
    assert all(np.array_equal(plain[k], out["log"][k]) for k in ("tau", "qp_status", "object_pos", "feet_pos"))
