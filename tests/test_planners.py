"""Planners: the trot schedule, swing splines, object references against the wall, the CoM reference."""

import numpy as np
import pytest

from planners.gait import TrotScheduler
from planners.object_path import allowed_height, plan_object_path
from planners.ocp import OCPTrajectory
from planners.swing import SwingTimes, swing_reference, swing_table, swing_trajectory
from robots import ParameterError, UnknownNameError, paper_course
from robots.course import Course

DT = 0.001


def run_schedule(sched: TrotScheduler, T: float, contact_fn):
    out = []
    for k in range(int(T / DT)):
        t = k * DT
        c = sched.update(t, contact_fn(t, sched))
        out.append((t, c.stance.copy(), c.min_normal_force.copy(), c.max_normal_force.copy()))
    return out


def test_trot_timing_nominal():
    sched = TrotScheduler(start_s=0.0)
    rows = run_schedule(sched, 2.0, lambda t, s: np.zeros(4, bool))  # no touchdown: nominal lengths
    stance = np.array([r[1] for r in rows])
    swinging = ~stance.all(axis=1)
    # swing intervals: pair (fl, br) then (fr, bl), alternating
    edges = np.flatnonzero(np.diff(swinging.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1
    lengths = (ends - starts[: ends.size]) * DT
    # no touchdown seen: every swing is extended to swing + max extension
    assert np.allclose(lengths, 0.115 + 0.06, atol=2 * DT)
    first, second = stance[starts[0]], stance[starts[1]]
    assert list(~first) == [True, False, False, True] and list(~second) == [False, True, True, False]
    assert sched.late_touchdowns >= 2


def test_trot_cycle_and_early_touchdown():
    def contact(t, s):
        c = np.ones(4, bool)
        if s.swing_pair is not None:
            elapsed = t - s.swing_start
            c[list(s.swing_pair)] = elapsed >= 0.08  # touches down after 80 ms (nominal 115 ms)
        return c

    sched = TrotScheduler(start_s=0.0)
    rows = run_schedule(sched, 2.12, contact)
    stance = np.array([r[1] for r in rows])
    swinging = ~stance.all(axis=1)
    edges = np.flatnonzero(np.diff(swinging.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1
    assert np.allclose((ends - starts[: ends.size]) * DT, 0.08, atol=2 * DT)
    assert sched.early_touchdowns == 2 * ends.size  # counted per foot
    # four-leg stance phases last 0.15 s
    assert np.allclose((starts[1:] - ends[: starts.size - 1]) * DT, 0.15, atol=2 * DT)


def test_trot_with_nominal_touchdown_has_the_paper_cycle():
    def contact(t, s):
        c = np.ones(4, bool)
        if s.swing_pair is not None:
            c[list(s.swing_pair)] = t - s.swing_start >= 0.115 - 1e-9
        return c

    sched = TrotScheduler(start_s=0.0)
    rows = run_schedule(sched, 3.0, contact)
    swinging = ~np.array([r[1] for r in rows]).all(axis=1)
    starts = np.flatnonzero(np.diff(swinging.astype(int)) == 1) + 1
    assert np.allclose(np.diff(starts[::2]) * DT, 0.53, atol=3 * DT)  # 2 x (0.15 + 0.115)


def test_normal_force_ramps():
    sched = TrotScheduler(start_s=0.0)
    rows = run_schedule(sched, 0.6, lambda t, s: np.ones(4, bool) if s.swing_pair is None or t - s.swing_start > 0.1 else np.array([1, 1, 1, 1], bool) & ~np.isin(np.arange(4), s.swing_pair))
    fmin = np.array([r[2] for r in rows])
    fmax = np.array([r[3] for r in rows])
    stance = np.array([r[1] for r in rows])
    assert np.all(fmin <= fmax + 1e-12)
    assert np.all(np.abs(np.diff(fmin, axis=0)) <= 2.0 / 0.02 * DT + 1e-9)  # 2 N over 20 ms
    # before the first lift-off the swinging pair is unloaded to f_min
    k = np.argmax(~stance[:, 0])
    assert fmax[k - 1, 0] < 10.0 and fmax[k - 1, 1] == np.inf


def test_swing_spline_is_continuous_and_reaches_its_height():
    start, end, h, T = np.array([0.1, 0.2, 0.0]), np.array([0.1, 0.12, 0.0]), 0.05, 0.115
    ts = np.linspace(0, T, 2001)
    pos, vel, acc = swing_trajectory(start, end, h, T, ts)
    one = swing_reference(start, end, h, T, ts[700])
    assert np.allclose(one[0], pos[700]) and np.allclose(one[1], vel[700]) and np.allclose(one[2], acc[700])
    assert pos[0] == pytest.approx(start) and pos[-1] == pytest.approx(end)
    assert np.abs(vel[0]).max() < 1e-12 and np.abs(vel[-1]).max() < 1e-9
    assert pos[:, 2].max() == pytest.approx(h, abs=1e-6)
    assert np.argmax(pos[:, 2]) == pytest.approx(1000, abs=2)  # apex at half the swing
    # C1: velocity continuous (finite differences match), acceleration bounded
    fd = np.gradient(pos, ts, axis=0)
    assert np.max(np.abs(fd - vel)[5:-5]) < 1e-2
    # late touchdown: it keeps descending
    p_late, v_late, _ = swing_reference(start, end, h, T, T + 0.02)
    assert p_late[2] < end[2] and v_late[2] < 0


def test_a_swing_from_shared_sample_times_is_the_same_swing():
    """The walking planner makes a swing's time-only parts once (SwingTimes) and each swing's start
    from them: every sample, before the start, in both halves and past the end (a late touchdown),
    is the one computed on its own, to the bit."""
    rng = np.random.default_rng(3)
    T, ts = 0.115, np.arange(-3, 180) * DT
    times = SwingTimes(T, ts)
    for _ in range(50):
        start, end = rng.normal(size=3) * 0.2, rng.normal(size=3) * 0.2
        alone = swing_trajectory(start, end, 0.05, T, ts.copy())
        shared = swing_trajectory(start, end, 0.05, T, ts, times=times)
        assert all(np.array_equal(a, b) for a, b in zip(alone, shared))
    other = swing_trajectory(start, end, 0.05, 0.1, ts, times=times)  # another length: not the shared times
    assert np.array_equal(other[0], swing_trajectory(start, end, 0.05, 0.1, ts.copy())[0])


def test_the_compiled_swing_tables_are_numpys_to_the_bit():
    """swing_table.c against numpy on the same sample times (before the start, both halves, past the
    end): two feet at a time, 200 random swings, every position, velocity and acceleration the same
    to the bit (numpy's operations in numpy's order, no fused multiply-add)."""
    from planners.swing import swing_tables

    rng = np.random.default_rng(5)
    for T, ts in ((0.115, np.arange(-3, 180) * DT), (0.1, np.arange(0, 160) * DT), (0.2, np.arange(-5, 150) * DT)):
        fast, slow = SwingTimes(T, ts), SwingTimes(T, ts, compiled=False)
        assert fast.compiled and not slow.compiled
        for _ in range(200):
            starts, ends = rng.normal(size=(2, 3)) * 0.3, rng.normal(size=(2, 3)) * 0.3
            height, descent = rng.uniform(0.02, 0.1), rng.uniform(0.1, 0.3)
            a = swing_tables(starts, ends, height, T, ts, descent, times=fast)
            b = swing_tables(starts, ends, height, T, ts, descent, times=slow)
            assert a.shape == b.shape == (2, ts.size, 3, 3) and np.array_equal(a, b)
        assert np.ptp(a[:, :, 2, 2]) > 0 and (a[:, :, 1, 2] == -descent).any() == (ts.max() > T)


def test_a_swing_at_unsorted_times_is_the_same_swing_sample_by_sample():
    """Sorted sample times pick the swing's parts (before, lift, lowering, late) as runs of samples;
    the same times in any order give every sample its value to the bit."""
    rng = np.random.default_rng(4)
    T, ts = 0.115, np.arange(-3, 180) * DT
    order = rng.permutation(ts.size)
    start, end = np.array([0.1, 0.2, 0.02]), np.array([0.15, 0.12, -0.01])
    tab = swing_table(start, end, 0.05, T, ts)
    assert isinstance(SwingTimes(T, ts).up, slice) and not isinstance(SwingTimes(T, ts[order]).up, slice)
    assert np.array_equal(swing_table(start, end, 0.05, T, ts[order]), tab[order])
    assert np.array_equal(np.stack(swing_trajectory(start, end, 0.05, T, ts), axis=1), tab)


def test_one_time_sample_of_the_object_reference_is_the_vectorised_one():
    """``sample_one`` (a swing start's one time, in scalar arithmetic) gives sample_at's values to
    the bit: before the start, on both ramps, cruising, after the end, and at the branch points."""
    traj = plan_object_path("paper", paper_course(), 0.08, 0.15)
    law = traj.law
    ts = np.concatenate([np.linspace(-0.5, traj.duration + 0.5, 3001),
                         [law.t0, law.t0 + law.Tr, law.t0 + law.Tr + law.cruise, law.t0 + 2 * law.Tr + law.cruise]])
    for t in ts:
        assert all(np.array_equal(a, b) for a, b in zip(traj.sample_at([t]), traj.sample_one(t)))


def test_one_time_sample_of_an_optimised_trajectory_is_its_own_sample():
    """A trajectory with a sampler of its own (the OCP's piecewise cubics) answers ``sample_one``
    with that sampler: what a walking planner's swing start asks of ``planner.name = ocp``."""
    rng = np.random.default_rng(5)
    traj = OCPTrajectory(0.5, 0.1, rng.normal(size=(31, 15)), rng.normal(size=(30, 5)), {"planning_time_s": 0.0})
    for t in (0.0, 0.5, 0.73, 2.0, 3.5, 4.0):
        assert all(np.array_equal(a, b) for a, b in zip(traj.sample_at([t]), traj.sample_one(t)))


def test_the_compiled_band_is_numpys_to_the_bit():
    """relax_band.c against numpy's descent: the course's bands of the paper's three object sides
    (20,000 iterations, as planned), and random walls, start heights and gains (3,000); every point
    the same to the bit."""
    from planners.object_path import _relax_band, _relax_band_compiled

    cases = []
    course = paper_course()
    for side in (0.06, 0.08, 0.1):
        s = np.linspace(0.0, abs(course.object_goal[1] - course.object_start[1]), 81)
        y = course.object_start[1] - s
        cases.append((allowed_height(course, y, side, 0.02, y_pad=float(s[1] - s[0])), float(course.object_start[2]),
                      20000, 0.08, 1e-5, 4.0, 300.0))
    rng = np.random.default_rng(3)
    for _ in range(6):
        zmax = np.full(int(rng.integers(5, 120)), np.inf)
        first = int(rng.integers(1, zmax.size - 2))
        zmax[first:first + int(rng.integers(1, 30))] = rng.uniform(0.5, 0.95)
        cases.append((zmax, rng.uniform(0.7, 1.0), 3000, rng.uniform(0.03, 0.1), rng.uniform(1e-6, 1e-4), rng.uniform(1, 8),
                      rng.uniform(50, 500)))
    for zmax, z_nom, iters, rho0, eta, k_att, k_smooth in cases:
        fast = _relax_band_compiled(zmax, z_nom, iters, rho0, eta, k_att, k_smooth)
        slow = _relax_band(zmax, z_nom, iters, rho0, eta, k_att, k_smooth)
        assert fast is not None and np.array_equal(fast, slow)
    assert np.ptp(fast) > 0.01  # the wall moved the band


@pytest.mark.parametrize("planner", ["paper", "quintic"])
@pytest.mark.parametrize("side", [0.06, 0.1])
def test_object_reference_clears_the_wall_and_stays_under_g(planner, side):
    course = paper_course()
    traj = plan_object_path(planner, course, side, 0.15)
    t, p, v, a = traj.sample(0.002)
    zmax = allowed_height(course, p[:, 1], side, 0.02)
    assert np.all(p[:, 2] <= zmax + 1e-9)  # object's top >= 2 cm under the lintel in the wall's span
    assert np.all(a[:, 2] < 9.81)
    assert p[0] == pytest.approx(course.object_start) and p[-1] == pytest.approx(course.object_goal, abs=1e-9)
    assert p[:, 2].min() < 0.65 - 0.02 - side / 2 + 1e-9  # it dips
    # velocity and acceleration are the derivatives of the position
    assert np.max(np.abs(np.gradient(p, t, axis=0) - v)[5:-5]) < 2e-3


def test_the_dip_follows_the_lintel():
    lows = [plan_object_path("paper", paper_course(h), 0.08, 0.15).sample(0.01)[1][:, 2].min() for h in (0.65, 0.6)]
    assert lows[1] < lows[0] - 0.04
    flat = plan_object_path("paper", Course(), 0.08, 0.15).sample(0.01)[1]
    assert np.allclose(flat[:, 2], 0.8)


def test_bad_planner_inputs():
    with pytest.raises(UnknownNameError, match="planner.name 'rrt'"):
        plan_object_path("rrt", paper_course(), 0.08, 0.15)
    with pytest.raises(ParameterError, match="planner.speed"):
        plan_object_path("paper", paper_course(), 0.08, 0.0)


def test_one_foot_of_the_pair_lands_early():
    """A foot that touches down early (a block) goes back to stance while its partner still swings."""
    def contact(t, s):
        c = np.ones(4, bool)
        if s.swing_pair is not None:
            e = t - s.swing_start
            c[s.swing_pair[0]] = e >= 0.08
            c[s.swing_pair[1]] = e >= 0.115
        return c

    sched = TrotScheduler(start_s=0.0)
    rows = run_schedule(sched, 0.4, contact)
    stance = np.array([r[1] for r in rows])
    k0 = np.argmax(~stance[:, 0])  # fl lifts at the first swing
    assert not stance[k0 + 70, 0] and not stance[k0 + 70, 3]
    assert stance[k0 + 90, 0] and not stance[k0 + 90, 3]  # fl down at 80 ms, br still up
    assert stance[k0 + 120].all()


def test_time_law_and_trajectories_are_vectorised_consistently():
    """sample_at (vectorised, what the walking planner tabulates) equals one-time evaluation."""
    traj = plan_object_path("quintic", paper_course(), 0.08, 0.15)
    ts = np.linspace(0.0, traj.duration + 1.0, 37)
    P, V, A = traj.sample_at(ts)
    for k in (0, 5, 20, 36):
        p, v, a = traj(ts[k])
        assert np.allclose(p, P[k]) and np.allclose(v, V[k]) and np.allclose(a, A[k])
    assert np.allclose(P[-1], paper_course().object_goal) and np.allclose(V[-1], 0.0)
