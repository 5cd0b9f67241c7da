"""ALGLIB's QP solvers as backends (``alglib:<algorithm>``): a known QP, an infeasible one and what
the adapter returns for it, the course's own QPs against DAQP, and the controller applying an AUL
compromise under ``on_failure = "apply"``."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("xalglib")

from benchmarks.config import load_config  # noqa: E402
from benchmarks.episode import Episode, QPRecorder, run_episode  # noqa: E402
from wbc.solvers import QPData, make_solver, usable_solvers  # noqa: E402
from wbc.solvers import alglib_qp  # noqa: E402
from wbc.solvers.alglib_qp import ALGORITHMS, AlglibAdapter  # noqa: E402

NAMES = [f"alglib:{a}" for a in ALGORITHMS]


def _known_qp() -> tuple[QPData, np.ndarray]:
    """min (x0 - 1)^2 + (x1 - 2)^2 + x2^2 / 2 s.t. x0 + x1 = 1, x1 - x2 <= 0.25, 0 <= x0 <= 1, x2 >= -1
    (and a row free on both sides): without the row the optimum is (0, 1, 0), which violates it; with
    the row active, x0 = 1 - x1 and x2 = x1 - 0.25 leave f(x1) = x1^2 + (x1 - 2)^2 + (x1 - 0.25)^2 / 2,
    whose minimum is at 5 x1 = 4.25."""
    qp = QPData(H=np.diag([2.0, 2.0, 1.0]), g=np.array([-2.0, -4.0, 0.0]), A_eq=np.array([[1.0, 1.0, 0.0]]), b_eq=np.array([1.0]),
                A_in=np.array([[0.0, 1.0, -1.0], [1.0, 0.0, 1.0]]), l_in=np.array([-np.inf, -np.inf]), u_in=np.array([0.25, np.inf]),
                lbz=np.array([0.0, -np.inf, -1.0]), ubz=np.array([1.0, np.inf, np.inf]))
    x1 = 4.25 / 5.0
    return qp, np.array([1.0 - x1, x1, x1 - 0.25])


def _infeasible_qp() -> QPData:
    """x0 + x1 = 1 and x0 + x1 >= 2: no point satisfies both."""
    return QPData(H=np.eye(2), g=np.zeros(2), A_eq=np.array([[1.0, 1.0]]), b_eq=np.array([1.0]),
                  A_in=np.array([[1.0, 1.0]]), l_in=np.array([2.0]), u_in=np.array([np.inf]),
                  lbz=np.full(2, -np.inf), ubz=np.full(2, np.inf))


def test_every_alglib_algorithm_is_a_usable_solver_name():
    assert set(NAMES) <= set(usable_solvers())


@pytest.mark.parametrize("name", NAMES)
def test_alglib_solves_a_known_qp(name):
    qp, expected = _known_qp()
    sol = make_solver(name).solve(qp)
    assert sol.success and sol.solver == name
    np.testing.assert_allclose(sol.x, expected, atol=1e-5)
    assert sol.primal_residual < 1e-6


def test_the_aul_on_an_infeasible_qp_is_a_failure_with_its_compromise_point_kept():
    qp = _infeasible_qp()
    sol = make_solver("alglib:denseaul").solve(qp)
    assert not sol.success and sol.x is None
    assert sol.status.startswith("infeasible (violation")
    assert sol.relaxed_x is not None
    # the compromise sits between the two rows' levels (1 and 2) and violates them by about a half
    assert 1.0 < sol.relaxed_x.sum() < 2.0 and qp.primal_residual(sol.relaxed_x) > 0.1


@pytest.mark.parametrize("name", ["alglib:denseipm", "alglib:bleic"])
def test_the_other_alglib_algorithms_do_not_pass_an_infeasible_qp_as_solved(name):
    assert not make_solver(name).solve(_infeasible_qp()).success


def test_the_buffer_path_and_the_list_path_give_the_same_solution():
    qp, _ = _known_qp()
    direct, listed = AlglibAdapter("denseaul"), AlglibAdapter("denseaul")
    assert direct.direct, "this xalglib has no C entry points: the adapter runs on its slow list path"
    listed.direct = False
    np.testing.assert_array_equal(direct.solve(qp).x, listed.solve(qp).x)


@pytest.fixture(scope="module")
def course_qps() -> list[QPData]:
    rec = QPRecorder(every=100)
    Episode(load_config(None, ["scenario.duration=4"]), hooks=[rec]).run()
    return rec.qps


@pytest.mark.parametrize("name", NAMES)
def test_alglib_reaches_daqps_optimum_on_the_course_qps(name, course_qps):
    """The course's QPs are ill-conditioned (cond(H) ~ 1e10): solvers may end at different points
    of a nearly flat valley, so the optimal value and feasibility are compared, not x."""
    daqp, other = make_solver("daqp"), make_solver(name)
    compared = 0
    for qp in course_qps:
        a, b = daqp.solve(qp), other.solve(qp)
        if not (a.success and b.success):
            continue
        compared += 1
        fa, fb = qp.objective(a.x), qp.objective(b.x)
        assert abs(fb - fa) <= 1e-6 * (1.0 + abs(fa))
        assert b.primal_residual <= 1e-6 * qp.scale()
    assert compared >= 0.9 * len(course_qps)


INFEASIBLE_STAND = ["scenario.name=stand", "scenario.duration=0.03", "controller.solver=alglib:denseaul",
                    "planner.min_normal_force=500.0"]
"""Every QP infeasible: a stance foot must carry more than the whole robot weighs."""


def test_on_failure_apply_applies_the_aul_compromise_and_counts_the_failure():
    """With ``apply`` the AUL's compromise drives the robot (the torques change), each tick still a
    QP failure; with ``hold`` the torques stay where they started."""
    s = run_episode(load_config(None, [*INFEASIBLE_STAND, "controller.on_failure=apply"]), keep_log=True)
    assert s["qp_failures"] == len(s.log["t"])
    tau = s.log["tau"]
    assert np.abs(tau).max() > 1.0 and np.abs(np.diff(tau, axis=0)).max() > 0.0
    held = run_episode(load_config(None, [*INFEASIBLE_STAND, "controller.on_failure=hold"]), keep_log=True)
    assert held["qp_failures"] == len(held.log["t"]) and np.abs(held.log["tau"]).max() == 0.0


def test_the_aul_settings_are_stated():
    a = AlglibAdapter("denseaul")
    d = a.describe()
    assert d["rho"] == alglib_qp.AUL_RHO and d["outer_iterations"] == alglib_qp.AUL_OUTER_ITERATIONS and d["eps"] == 1e-7


def test_qp_conflicts_names_the_rows_an_infeasible_qp_violates():
    """The stand with a 500 N minimum normal force per foot (more than the robot weighs): the AUL's
    compromise violates the feet's force rows or the floating-base dynamics, and the hook says so
    for every failed tick, with the task that made each row."""
    from benchmarks.episode import QPConflicts

    hook = QPConflicts(limit=5)
    run_episode(load_config(None, [*INFEASIBLE_STAND, "controller.on_failure=apply"]), hooks=[hook])
    assert len(hook.events) == 5 and hook.events[0]["k"] == 0
    groups = {g.split()[0] for e in hook.events for g, _ in e["violated"]}
    assert groups & {"feet", "floating_base_dynamics", "friction_cones"}, groups
    assert all(v > 0 for e in hook.events for _, v in e["violated"])
