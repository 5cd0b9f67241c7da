"""The metrics function on synthetic logs with known R, T, S, slip and status."""

import numpy as np
import pytest

from benchmarks.episode.metrics import compute_metrics, inverse_robustness


def synthetic_log(n=1000, dt=0.001, mu=0.7, alpha=0.2, offset=0.01, acc=2.0, scenario="course"):
    t = np.arange(n) * dt
    f = np.array([np.sin(alpha), 0.0, np.cos(alpha)]) * 0.75
    goal = np.array([0.0, -4.1, 0.8])
    obj = np.tile(goal, (n, 1))
    tray = obj - [0.0, 0.0, 0.04]
    return {
        "t": t, "dt": dt, "mu": mu, "side": 0.08, "mass": 0.3, "scenario": scenario, "object_goal": goal,
        "tray_forces_qp": np.tile(f, (n, 4, 1)),
        "tray_forces_sim": np.concatenate([np.tile(f, (n, 3, 1)), np.zeros((n, 5, 3))], axis=1),
        "object_pos": obj, "object_pos_ref": obj + [offset, 0.0, 0.0],
        "object_acc": np.tile([acc, 0, 0, 0, 0, 0], (n, 1)),
        "tray_pos": tray, "tray_quat_wxyz": np.tile([1.0, 0, 0, 0], (n, 1)),
        "base_pos": np.tile([0.0, -3.4, 0.42], (n, 1)), "base_quat_wxyz": np.tile([1.0, 0, 0, 0], (n, 1)),
        "qp_status": np.zeros(n, np.int8), "wall_contact": np.zeros(n, bool), "joint_vel": np.full((n, 18), 1.5),
    }


def test_known_R_T_S():
    mu, alpha = 0.7, 0.2
    m = compute_metrics(synthetic_log(mu=mu, alpha=alpha))
    theta = np.arctan(mu)
    assert m["R"] == pytest.approx(theta**2 - alpha**2)  # 1/H with four equal forces at angle alpha
    assert m["R_sim"] == pytest.approx(theta**2 - alpha**2)  # lambda = the 3 contacts present
    assert m["T"] == pytest.approx(0.01)
    assert m["S"] == pytest.approx(0.5)  # t_f / int ||V_dot|| dt with ||V_dot|| = 2
    assert m["slip_max_m"] == pytest.approx(0.0)
    assert m["status"] == "success" and m["success"]
    assert m["peak_joint_speed"] == pytest.approx(1.5)


def test_forces_outside_the_cone_have_no_margin():
    f = np.array([[[0.8, 0.0, 1.0]] * 4])  # tan(alpha) = 0.8 > mu = 0.7
    assert inverse_robustness(f, 0.7, 4.0)[0] == 0.0


def test_a_run_with_a_failed_tick_that_carries_the_object_is_a_success():
    log = synthetic_log()
    log["qp_status"] = log["qp_status"].copy()
    log["qp_status"][300] = 1  # one tick of held torques
    m = compute_metrics(log)
    assert m["status"] == "success" and m["success"] and m["qp_failures"] == 1


def test_a_controller_the_stop_rule_ended_is_controller_stopped_not_a_timeout():
    log = synthetic_log()
    log["object_pos"] = log["object_pos"] + [0.0, 0.2, 0.0]  # short of the goal, as a stopped run is
    log["tray_pos"] = log["tray_pos"] + [0.0, 0.2, 0.0]
    log["qp_status"] = np.ones_like(log["qp_status"])
    log["stop_reason"] = "controller_stopped: 100 failed QP ticks in a row"
    m = compute_metrics(log)
    assert m["status"] == "controller_stopped" and m["qp_failures"] == log["qp_status"].size
    assert m["failure_time_s"] == pytest.approx(log["t"][-1])


def test_status_names_the_first_failure():
    log = synthetic_log()
    log["object_pos"] = log["object_pos"].copy()
    log["object_pos"][600:, 1] += 0.01  # slides 1 cm on the tray at t = 0.6 s
    log["qp_status"] = log["qp_status"].copy()
    log["qp_status"][800] = 1
    m = compute_metrics(log)
    assert m["status"] == "slip" and m["failure_time_s"] == pytest.approx(0.6)
    assert m["slip_max_m"] == pytest.approx(0.01)
    log["qp_status"][100] = 1  # an earlier failed tick is counted, not an outcome
    m = compute_metrics(log)
    assert m["status"] == "slip" and m["qp_failures"] == 2 and m["status_rule"] == "outcome"
    far = synthetic_log()
    far["object_pos"] = far["object_pos"] + [0.0, 0.2, 0.0]
    far["tray_pos"] = far["tray_pos"] + [0.0, 0.2, 0.0]
    assert compute_metrics(far)["status"] == "timeout"
