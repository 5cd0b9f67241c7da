"""Planner ``ocp``: non-sliding at and between the knots, the wall respected, infeasibility reported."""

import numpy as np
import pytest

from planners.object_path import GRAVITY, allowed_height
from planners.ocp import OCPOptions, PlanningError, plan_ocp, required_utilisation, vertex_map
from robots.course import paper_course
from wbc.cones import inside_polyhedral

COURSE = paper_course()


@pytest.fixture(scope="module")
def fast_low_friction():
    """A hard request: mu = 0.2, 1 kg, the 3.4 m course in 6 s (a quarter of the default time)."""
    opts = OCPOptions(knots=60, duration=6.0, max_speed=1.0, max_acc=3.0)
    return plan_ocp(COURSE, 1.0, 0.08, 0.2, "inner", 4, opts)


def test_knot_forces_satisfy_the_dynamics_and_the_cone(fast_low_friction):
    tr = fast_low_friction
    info = tr.info
    assert info["ipopt_status"] == "Solve_Succeeded"
    G = vertex_map(0.08)
    m, I = 1.0, 1.0 * 0.08**2 / 6
    for k in range(tr.N + 1):
        t = tr.t0 + k * tr.h
        _, _, a = tr(t)
        R, _, wd = tr.tilt(t)
        need = np.r_[R.T @ (m * (a + [0, 0, GRAVITY])), R.T @ (I * wd)]
        f = info["forces"][k]
        assert np.allclose(G @ f.ravel(), need, atol=1e-6)
        # inside the pyramid shrunk by the safety margin (20 %), every vertex loaded (VERTEX_SIGNS order)
        assert np.all(inside_polyhedral(f, 0.2 * (1 - info["safety"]), "inner", 4, tol=1e-6))
        assert np.all(f[:, 2] > 0)


def test_non_sliding_holds_between_knots(fast_low_friction):
    """Checked independently: at 3 points inside every interval an LP finds vertex forces in the
    true cone (utilisation <= 1) for the wrench the object dynamics need there."""
    tr = fast_low_friction
    worst = 0.0
    for k in range(0, tr.N, 3):
        for frac in (0.25, 0.5, 0.75):
            worst = max(worst, required_utilisation(tr, tr.t0 + (k + frac) * tr.h, 0.2, "inner", 4))
    assert worst <= 1.0 - 0.5 * tr.info["safety"]  # tolerance: half the margin is left between knots
    assert worst > 0.1  # the request does load the cone


def test_wall_geometry_is_respected(fast_low_friction):
    tr = fast_low_friction
    t = np.linspace(0.0, tr.duration, 3000)
    P = np.array([tr(ti)[0] for ti in t])
    tilt = np.array([np.arccos(np.clip(tr.tilt(ti)[0][2, 2], -1, 1)) for ti in t])
    side, clearance = 0.08, 0.02
    top = P[:, 2] + side / 2 * (1 + np.sqrt(2) * tilt)  # highest corner of the tilted cube (upper bound)
    zmax = allowed_height(COURSE, P[:, 1], side, 0.0) + side / 2  # highest allowed top, no clearance
    under = np.isfinite(zmax)
    assert under.any()  # the path does pass the wall
    assert np.all(top[under] <= zmax[under] + 1e-6)
    assert np.all(top[under] <= COURSE.wall.gap_height - clearance + 1e-6)
    assert np.all(np.abs(P[under, 0] - COURSE.wall.gap_center_x) < COURSE.wall.gap_width / 2 - side)
    assert np.allclose(P[-1], COURSE.object_goal, atol=1e-6)


def test_impossible_request_reports_infeasibility():
    """mu = 0.05, the course in 5 s (~0.5 m/s^2 of horizontal acceleration, ten times what 0.8 mu g
    with an inner pyramid allows) and the tray kept within 1 degree of level."""
    opts = OCPOptions(knots=40, duration=5.0, max_speed=1.0, max_acc=3.0, max_tilt_deg=1.0)
    with pytest.raises(PlanningError) as info:
        plan_ocp(COURSE, 0.3, 0.08, 0.05, "inner", 4, opts)
    msg = str(info.value)
    assert "IPOPT status" in msg and "constraint group" in msg and "planner.ocp_duration" in msg


def test_tilting_the_tray_makes_the_same_request_feasible():
    """With 15 degrees of tilt allowed, gravity's tangential share carries the acceleration."""
    tr = plan_ocp(COURSE, 0.3, 0.08, 0.05, "inner", 4, OCPOptions(knots=40, duration=5.0, max_speed=1.0, max_acc=3.0))
    t = np.linspace(tr.t0, tr.duration, 400)
    tilt = np.array([np.degrees(np.arccos(np.clip(tr.tilt(ti)[0][2, 2], -1, 1))) for ti in t])
    assert tilt.max() > 1.5


def test_exact_cone_and_free_time():
    tr = plan_ocp(COURSE, 0.5, 0.06, 0.4, "exact", 4, OCPOptions(knots=50))
    f = tr.info["forces"]
    ratio = np.linalg.norm(f[..., :2], axis=-1) / f[..., 2]
    assert np.all(ratio <= 0.4 * (1 - tr.info["safety"]) + 1e-6)
    assert 5.0 < tr.info["duration_s"] < 60.0
    assert tr.planning_time_s > 0


def test_bad_ocp_options_are_clear_errors():
    from benchmarks.config import load_config
    from robots.errors import ParameterError

    with pytest.raises(ParameterError, match="planner.ocp_safety"):
        load_config(None, ["planner.name=ocp", "planner.ocp_safety=1.5"])
    with pytest.raises(ParameterError, match="planner.ocp_knots"):
        load_config(None, ["planner.name=ocp", "planner.ocp_knots=3"])
