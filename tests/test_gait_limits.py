"""The trot's timing against the joint speed limits: the estimate, the fitted timing, the refusal."""

import numpy as np
import pytest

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
