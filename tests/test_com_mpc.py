"""The model-predictive CoM planner: its contact forecast, the plan's physics (ZMP on the support,
total ground force in the friction pyramid, the object's load), its config and a closed-loop walk."""

import numpy as np
import pytest

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from planners.com_mpc import GRAVITY, ComMPC, ComMPCOptions
from planners.gait import TrotScheduler
from robots.errors import WaiterError

DT = 0.001
FEET = np.array([[0.3, 0.2], [0.3, -0.2], [-0.3, 0.2], [-0.3, -0.2]])  # fl, fr, bl, br (x forward)


def plan_inputs(N, stance, obj=(0.4, 0.0, 0.6), obj_acc=(0.0, 0.0, 0.0), h=0.45):
    z = np.zeros((N, 2))
    return dict(c_ref=z, v_ref=z, a_ref=z, h=np.full(N, h), obj=np.tile(obj, (N, 1)),
                obj_acc=np.tile(obj_acc, (N, 1)), feet=np.tile(FEET, (N, 1, 1)), stance=stance)


def zmp_of(mpc: ComMPC, C, A, inp):
    """The two-mass ZMP of the plan, written out independently of the planner's own code."""
    M, m, g = mpc.M, mpc.m_o, GRAVITY
    oz = g + inp["obj_acc"][:, 2:3]
    num = M * g * C - M * inp["h"][:, None] * A + m * oz * inp["obj"][:, :2] - m * inp["obj"][:, 2:3] * inp["obj_acc"][:, :2]
    return num / (M * g + m * oz)


def distance_to_segment(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return np.linalg.norm(p - (a + t * (b - a)))


def test_the_forecast_is_the_schedule_that_follows():
    """With nominal touchdowns, the swings the scheduler forecasts at any tick are the ones it then runs."""
    sched = TrotScheduler(start_s=0.2)

    def touching(t):
        c = np.ones(4, bool)
        if sched.swing_pair is not None:
            c[list(sched.swing_pair)] = t - sched.swing_start >= sched.swing_s - 1e-9
        return c

    forecasts, stance = {}, []
    for k in range(2000):
        t = k * DT
        stance.append(sched.update(t, touching(t)).stance.copy())
        if k % 97 == 0:
            forecasts[k] = sched.forecast(t, t + 0.5)
    stance = np.array(stance)
    checked = 0
    for k, swings in forecasts.items():
        predicted = np.ones((500, 4), bool)
        ts = (k + np.arange(500)) * DT
        for i, lift, land in swings:
            predicted[(ts >= lift - 1e-9) & (ts < land - 1e-9), i] = False
        actual = stance[k:k + 500]
        n = len(actual)
        assert np.mean(predicted[:n] == actual) > 0.99, k  # off by at most a tick at the edges
        checked += bool(swings)
    assert checked >= 10


def test_in_diagonal_support_the_planned_zmp_stays_on_the_diagonal():
    """A diagonal swing (fr, bl in the air for 3 knots, 0.12 s) then four-leg stance: while two feet
    are down the plan's ZMP lies on the segment between them; in four-leg stance it may lie anywhere
    in the support, and the CoM settles on its reference."""
    mpc = ComMPC(40.0, 0.5)
    N = mpc.opt.knots
    stance = np.ones((N, 4), bool)
    stance[:3, [1, 2]] = False
    inp = plan_inputs(N, stance)
    C, V, A = mpc.solve(np.array([0.02, -0.03]), np.array([0.05, 0.0]), **inp)
    Z = zmp_of(mpc, C, A, inp)
    assert max(distance_to_segment(z, FEET[0], FEET[3]) for z in Z[:3]) < 1e-3
    assert mpc.zmp_gap_max < 1e-3
    assert np.abs(A).max() > 0.1  # the CoM must move: the start (with the object ahead) is off the diagonal

    four = plan_inputs(N, np.ones((N, 4), bool))
    C, V, A = mpc.solve(np.array([0.02, -0.03]), np.zeros(2), **four)
    assert np.linalg.norm(C[-1]) < 0.6 * np.linalg.norm([0.02, -0.03])  # on its way to the reference


def test_the_total_ground_force_stays_in_the_friction_pyramid():
    """A reference that needs more horizontal force than mu allows: the plan's acceleration is cut
    to the pyramid, mu cos(pi / k) (M g + m (g + a_oz)) >= |n . (M a + m a_o)| on every face."""
    opt = ComMPCOptions(ground_friction=0.05, cone_edges=4)
    mpc = ComMPC(40.0, 1.0, opt)
    N = opt.knots
    inp = plan_inputs(N, np.ones((N, 4), bool), obj_acc=(0.3, 0.0, 0.5))
    inp["c_ref"] = np.tile([0.0, 0.2], (N, 1))  # 20 cm to the side, now: far more than 0.05 g allows
    C, V, A = mpc.solve(np.zeros(2), np.zeros(2), **inp)
    F = mpc.M * A + mpc.m_o * inp["obj_acc"][:, :2]
    Fz = mpc.M * GRAVITY + mpc.m_o * (GRAVITY + inp["obj_acc"][:, 2])
    faces = np.array([[np.cos((2 * j + 1) * np.pi / 4), np.sin((2 * j + 1) * np.pi / 4)] for j in range(4)])
    use = (F @ faces.T) / (0.05 * np.cos(np.pi / 4) * Fz[:, None])
    assert use.max() <= 1.0 + 1e-6
    assert use.max() > 0.95  # the bound is reached: the plan wants more


def test_the_object_is_a_known_load():
    """The same diagonal support, the object 40 cm ahead of the CoM: a heavier object pulls the
    combined ZMP forward, so the robot's own CoM plan differs (and keeps the ZMP on the diagonal)."""
    plans = []
    for m in (0.0, 2.0):
        mpc = ComMPC(40.0, m)
        N = mpc.opt.knots
        stance = np.ones((N, 4), bool)
        stance[:3, [1, 2]] = False
        inp = plan_inputs(N, stance, obj=(0.4, -0.1, 0.6))
        C, V, A = mpc.solve(np.zeros(2), np.zeros(2), **inp)
        assert max(distance_to_segment(z, FEET[0], FEET[3]) for z in zmp_of(mpc, C, A, inp)[:3]) < 1e-3
        plans.append(A[0])
    assert np.linalg.norm(plans[1] - plans[0]) > 0.05


@pytest.mark.parametrize("override, key", [("planner.com=centroidal", "planner.com"),
                                           ("planner.mpc_knots=1", "planner.mpc_knots"),
                                           ("planner.mpc_rate_hz=0", "planner.mpc_rate_hz"),
                                           ("planner.mpc_ground_friction=-1", "planner.mpc_ground_friction")])
def test_bad_mpc_settings_name_the_key(override, key):
    with pytest.raises(WaiterError, match=key):
        load_config(None, ["planner.com=mpc", override])


@pytest.mark.slow
def test_a_walk_with_the_mpc_planner_holds_the_object():
    """1.5 s of the walk scene with the MPC CoM reference: the object stays on the tray, the plan
    was re-solved at its rate, its ZMP stayed on the forecast support."""
    cfg = load_config(None, ["scenario.name=walk", "scenario.duration=1.5", "planner.com=mpc"])
    s = run_episode(cfg, keep_log=True)
    log = s.log
    assert s["qp_failures"] == 0 and not s["fell"] and not s["dropped"]
    assert s["slip_max_m"] < 0.003
    p = s["planner"]
    assert abs(p["mpc_calls"] - 1.5 * 50) <= 2 and p["mpc_failures"] == 0
    assert p["mpc_zmp_gap_max_m"] < 0.01
    assert log["object_pos"][-1, 1] < log["object_pos"][0, 1] - 0.015
    assert np.max(np.linalg.norm(log["object_pos"] - log["object_pos_ref"], axis=1)) < 0.01


def test_the_worker_process_returns_the_plan_the_mpc_makes_here():
    """The same inputs give the same plan, to the bit, in the worker process as in this one; requests
    are answered in order while the caller goes on; the worker ends when it is closed."""
    from planners.mpc_worker import ComMPCWorker

    opts = ComMPCOptions(knots=8)
    here, there = ComMPC(60.0, 0.3, opts), ComMPCWorker(60.0, 0.3, opts)
    N = opts.knots
    stance = np.ones((N, 4), bool)
    stance[N // 2 :, [1, 2]] = False
    inputs = [(np.array([dx, 0.0]), np.array([0.1, 0.0]), *plan_inputs(N, stance).values()) for dx in (0.0, 0.02, -0.01)]
    for inp in inputs:
        there.submit(*inp)  # all three in flight
    for inp in inputs:
        ours, theirs = here.solve(*inp), there.result()
        for a, b in zip(ours, theirs):
            assert np.array_equal(a, b)
    assert there.stats()["mpc_calls"] == 3 and there.stats()["mpc_zmp_gap_max_m"] == here.zmp_gap_max
    proc = there._proc
    there.close()
    assert proc.poll() is not None


@pytest.mark.slow
def test_the_mpc_in_a_worker_plans_from_the_state_one_period_earlier_and_is_deterministic():
    """With planner.mpc_worker the plan in force from each re-plan tick on was made from the state at
    the re-plan tick before (the first at once, the second keeps it); two runs give the same
    references; the object is held."""
    from benchmarks.episode.loop import Episode

    def run():
        ep = Episode(load_config(None, ["scenario.name=walk", "planner.com=mpc", "planner.mpc_worker=true"]))
        replans, in_force, refs = [], [], []
        for k in range(1000):
            ep.tick(k)
            pl = ep.planner
            if not replans or pl._replan_t != replans[-1]:
                replans.append(pl._replan_t)
                in_force.append(pl._plan[0])
            refs.append(pl.refs.com_pos.copy())
        ep.planner.mpc.close()
        return replans, in_force, np.array(refs), ep

    replans, in_force, refs, ep = run()
    assert len(replans) >= 45 and in_force[0] == replans[0] and in_force[1] == replans[0]
    assert in_force[2:] == replans[1:-1]  # one re-plan period late, always
    again = run()
    assert np.array_equal(refs, again[2])
    assert not ep.stop.reason and ep.planner.mpc.failures == 0
