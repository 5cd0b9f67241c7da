"""The trot's timing against the joint speed limits (the estimate, the fitted timing, the refusal)
and the swing feet's landing at speed."""

import numpy as np
import pytest

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from planners.gait_limits import MAX_SWING_S, MIN_STANCE_S, SPEED_MARGIN, fit_gait, peak_swing_joint_speed, step_length
from robots import ParameterError, build_scene


@pytest.fixture(scope="module")
def course():
    sc = build_scene("course")
    return sc.robot, sc.q_start, np.subtract(sc.course.object_goal, sc.course.object_start)


def test_the_step_is_the_trunks_travel_in_one_cycle():
    assert step_length(0.15, 0.15, 0.115) == pytest.approx(0.15 * 2 * 0.265)


def test_the_estimated_joint_speed_grows_with_speed_and_step_height(course):
    robot, q, d = course
    speeds = [peak_swing_joint_speed(robot, q, d, v, 0.15, 0.115, 0.05) for v in (0.05, 0.15, 0.3)]
    assert speeds[0] < speeds[1] < speeds[2]
    assert peak_swing_joint_speed(robot, q, d, 0.15, 0.15, 0.115, 0.08) > speeds[1]


def test_the_default_trot_is_kept_and_twice_the_speed_gets_a_longer_swing(course):
    """At 0.15 m/s the paper's timing stays (its swing peaks near, but under, the limit, as in the
    simulation: 5.9 of 6 rad/s); at 0.3 m/s with 8 cm steps it would need ~9 rad/s, so the swing
    lengthens and the four-leg stance shortens until the estimate is back under the margin."""
    robot, q, d = course
    limit = SPEED_MARGIN * robot.limits.velocity[robot.leg_joint_index].min()
    kept = fit_gait(robot, q, d, 0.15, 0.15, 0.115, 0.05)
    assert not kept.adapted and (kept.stance_s, kept.swing_s) == (0.15, 0.115)
    assert 0.8 * limit < kept.peak_joint_speed <= limit
    assert peak_swing_joint_speed(robot, q, d, 0.3, 0.15, 0.115, 0.08) > 1.4 * limit
    fast = fit_gait(robot, q, d, 0.3, 0.15, 0.115, 0.08)
    assert fast.adapted and fast.peak_joint_speed <= limit
    assert fast.swing_s > 0.115 and MIN_STANCE_S - 1e-9 <= fast.stance_s <= 0.15 and fast.swing_s <= MAX_SWING_S + 1e-9
    assert peak_swing_joint_speed(robot, q, d, 0.3, fast.stance_s, fast.swing_s, 0.08) == pytest.approx(fast.peak_joint_speed)


def test_a_speed_no_trot_carries_is_refused_naming_the_limit(course):
    robot, q, d = course
    with pytest.raises(ParameterError, match=r"planner.speed.*at most 0\.\d\d m/s for this trot"):
        fit_gait(robot, q, d, 0.9, 0.15, 0.115, 0.05)
    with pytest.raises(ParameterError, match="at most"):  # without adapting, 0.3 m/s is already too fast
        fit_gait(robot, q, d, 0.3, 0.15, 0.115, 0.08, adapt=False)


@pytest.mark.slow
def test_the_swing_feet_land_on_their_footholds_at_twice_the_speed():
    """A 2 m walk at 0.3 m/s: with the default swing gains (2500 / 100, critically damped at
    50 rad/s) each foot comes down within 5 mm of its foothold (median); with the public code's
    250 / 50, whose slow pole lets a foot fall behind its spline within the swing, it lands several
    times farther off (wbc/config.py, kp_swing)."""
    fast = ["scenario.name=walk", "scenario.walk_length=2.0", "planner.speed=0.3", "planner.ramp=1.0",
            "planner.step_height=0.08"]
    stiff = run_episode(load_config(None, fast))
    soft = run_episode(load_config(None, [*fast, "controller.kp_swing=250", "controller.kd_swing=50"]))
    assert stiff["success"] and soft["success"], (stiff["status"], soft["status"])
    near, far = stiff["planner"]["touchdown_error_median_m"], soft["planner"]["touchdown_error_median_m"]
    assert near < 0.005, near
    assert far > 3.0 * near, (near, far)
