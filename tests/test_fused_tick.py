"""The fused tick (QP data -> DAQP -> torques in one compiled call) and the structured tick against
the staged path, their failure policy, and the compile cache."""

import numpy as np
import pytest

from benchmarks.config import load_config
from benchmarks.episode import Episode, TickInfo
from helpers import stand
from robots import Robot
from wbc.codegen import c_compiler
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.estimate import StateEstimate
from wbc.references import ContactState, References

pytestmark = pytest.mark.skipif(c_compiler() is None, reason="the fused tick needs a C compiler")


class Snapshots:
    """A hook keeping (q, v, references, contact, observer integral) at ticks covering every contact mode."""

    def __init__(self, every: int) -> None:
        self.every, self.rows = every, []

    def __call__(self, info: TickInfo) -> None:
        if info.k % self.every == 0 or not info.contact.stance.all() and info.k % 7 == 0:
            p = info.controller.params
            self.rows.append((info.estimate.q.copy(), info.estimate.v.copy(), info.refs.vector.copy(),
                              info.contact.packed().copy(), p["obs_p0"].copy(), p["obs_int"].copy()))


@pytest.fixture(scope="module")
def course_states():
    snaps = Snapshots(every=200)
    Episode(load_config(None, ["scenario.duration=3.0"]), hooks=[snaps]).run()
    modes = {tuple(r[3][:4].astype(int)) for r in snaps.rows}
    assert {(1, 1, 1, 1), (0, 1, 1, 0), (1, 0, 0, 1)} <= modes, modes  # four-leg stance and both diagonal swings
    return snaps.rows


def _controller(tick: str) -> tuple[WholeBodyController, StateEstimate]:
    robot = Robot()
    ctrl = WholeBodyController(robot, ControllerConfig(tick=tick, codegen="jit"))
    return ctrl, StateEstimate(robot, ctrl.terms)


def _apply(ctrl, est, row):
    q, v, refs_v, contact_v, p0, integral = row
    est.q[:], est.v[:] = q, v
    est.update()
    refs, contact = References(), ContactState()
    refs.vector[:] = refs_v
    contact.stance[:] = contact_v[:4] > 0.5
    contact.vector[4:] = contact_v[4:]
    ctrl.params["obs_p0"][:], ctrl.params["obs_int"][:] = p0, integral
    return ctrl.step(est, refs, contact)


@pytest.mark.parametrize("tick", ["fused", "structured"])
def test_fused_and_structured_equal_staged_on_course_states(course_states, tick):
    """Same QP data (to rounding), the same solution within DAQP's tolerance, the same torques,
    forces and observer state on states of every contact mode of the course."""
    fused, est_f = _controller(tick)
    staged, est_s = _controller("staged")
    assert fused.describe()["tick"] == tick and staged.describe()["tick"] == "staged"
    for row in course_states:
        a, b = _apply(fused, est_f, row), _apply(staged, est_s, row)
        assert a.success and b.success
        for name in ("H", "g", "A_eq", "b_eq", "A_in", "l_in", "u_in", "lbz", "ubz"):
            x, y = getattr(fused.qp, name), getattr(staged.qp, name)
            fin = np.isfinite(x)
            assert np.array_equal(fin, np.isfinite(y)), name
            assert np.allclose(x[fin], y[fin], rtol=1e-12, atol=1e-9), name
        scale = 1.0 + np.abs(staged._x).max()
        assert np.abs(fused._x - staged._x).max() < 1e-4 * scale
        assert np.allclose(a.tau, b.tau, atol=1e-3 * np.abs(b.tau).max())
        assert np.allclose(a.ground_forces, b.ground_forces, atol=1e-3 * np.abs(b.ground_forces).max())
        assert np.allclose(fused.params["obs_int"], staged.params["obs_int"], atol=1e-6)


def test_a_second_build_hits_the_compile_cache():
    first, _ = _controller("fused")
    second, _ = _controller("fused")
    assert second.compiled.mode == "jit" and second.compiled.cache_hit


@pytest.mark.slow
@pytest.mark.parametrize("tick", ["fused", "structured"])
def test_the_fallback_gets_the_ticks_qp_when_daqp_fails(tick):
    """With no regularisation on v_dot the Hessian is singular in the stance legs' accelerations:
    DAQP (inside the fused call; the structured tick's factorisation) rejects every QP, and Clarabel
    solves the same QP data, which the tick has written; the run goes on with Clarabel's solutions,
    each counted as a fallback."""
    s = stand(["controller.codegen=jit", f"controller.tick={tick}", "controller.w_acc=0.0"], duration=0.3)
    assert s["controller"]["tick"] == tick
    n = len(s.log["t"])
    assert s["fallback_solves"] == n and s["qp_failures"] == 0
    assert s["success"] and s["slip_max_m"] < 1e-3


@pytest.mark.slow
def test_a_staged_tick_applies_the_fallbacks_solution():
    """The staged tick with a main solver that fails on most of these QPs (CasADi's HiGHS plugin:
    87-90 % of the ticks, by machine): Clarabel's solution of each such tick's QP is the one
    applied, so the robot stands and holds the object. (The staged tick once overwrote a fallback's
    solution with the failed solve's missing x: NaN torques from the first fallback on, and the
    object was lost within 0.1 s.)"""
    s = stand(["controller.solver=casadi:highs"], duration=0.3)
    assert s["controller"]["tick"] == "staged"
    n = len(s.log["t"])
    assert s["fallback_solves"] > 0.5 * n
    assert s["qp_failures"] == 0
    assert np.all(np.isfinite(s.log["tau"]))
    assert s["success"] and s["slip_max_m"] < 1e-3


@pytest.mark.parametrize("tick", ["fused", "structured"])
def test_a_qp_nothing_can_solve_holds_the_torques_and_counts(tick):
    """Infeasible bounds (a stance foot's maximum normal force below its minimum): DAQP fails in the
    tick, the fallback fails on the same data, the last torques are held and both counts go up."""
    from helpers import controller_at_start

    ctrl, est, refs = controller_at_start(ControllerConfig(tick=tick, codegen="jit"))
    ok = ctrl.step(est, refs, ctrl.contact_state())
    assert ok.success
    tau = ok.tau.copy()
    bad = ctrl.contact_state()
    bad.max_normal_force[0] = 1.0  # below the 2 N minimum
    out = ctrl.step(est, refs, bad)
    assert not out.success and out.fallback
    assert ctrl.fallbacks == 1 and ctrl.failures == 1
    assert np.array_equal(out.tau, tau)
    assert ctrl.qp.u_in[-4] == pytest.approx(1.0)  # the fallback saw this tick's QP data
