"""Every backend on QPs of every contact mode and on QPs recorded from the closed loop."""

import numpy as np
import pytest

from helpers import controller_at_start, stand
from wbc.cones import inside_cone, inside_polyhedral
from wbc.config import ControllerConfig
from wbc.solvers import make_solver, usable_solvers

MODES = {
    "four_legs": [True, True, True, True],
    "fl_br_swing": [False, True, True, False],
    "fr_bl_swing": [True, False, False, True],
}
OBJECTIVE_RTOL = 1e-4
# HiGHS's QP method stops with ~1e-4 primal infeasibility or an unset status on part of these QPs
# (its own KKT check rejects them); when it does return a solution, that solution must agree.
FRAGILE = {"highs", "casadi:highs"}
REL_TOL = ControllerConfig().residual_tol  # what the controller accepts: 1e-6 of the QP's scale


def mode_qp(stance):
    ctrl, scene, q, v, refs = controller_at_start()
    refs.foot_pos[~np.asarray(stance)] += [0.0, -0.02, 0.03]  # swing feet: lift and step
    out = ctrl.step(q, v, refs, ctrl.contact_state(stance))
    assert out.success
    return ctrl, ctrl.qp.copy(), out


@pytest.fixture(scope="module")
def mode_qps():
    return {name: mode_qp(st) for name, st in MODES.items()}


@pytest.mark.parametrize("mode", list(MODES))
def test_every_backend_solves_every_contact_mode(mode_qps, mode):
    ctrl, qp, _ = mode_qps[mode]
    ref = make_solver("daqp").solve(qp)
    assert ref.success
    L = ctrl.layout
    for name in usable_solvers():
        sol = make_solver(name).solve(qp)
        if name in FRAGILE and not sol.success:
            continue
        assert sol.success, (name, sol.status)
        assert qp.relative_residual(sol.x) < REL_TOL, name
        assert qp.objective(sol.x) == pytest.approx(qp.objective(ref.x), rel=OBJECTIVE_RTOL, abs=1e-6), name
        lam = sol.x[L.slice("lambda_gr")].reshape(4, -1)
        swing = ~np.asarray(MODES[mode])
        assert np.all(np.abs(lam[swing]) < 1e-6), name  # no force on a swinging foot


def test_solvers_agree_on_recorded_closed_loop_qps():
    """QPs copied every 150 ticks of a standing run (with a push, so they differ)."""
    recorded, ticks = [], [0]
    import wbc.controller as C

    orig = C.WholeBodyController.step

    def recording_step(self, *a, **k):
        out = orig(self, *a, **k)
        ticks[0] += 1
        if ticks[0] % 150 == 0:
            recorded.append(self.qp.copy())
        return out

    C.WholeBodyController.step = recording_step
    try:
        stand(["sim.push_force=[0.0, 20.0, 0.0]", "sim.push_start=0.3", "sim.push_duration=0.3"], duration=1.0)
    finally:
        C.WholeBodyController.step = orig
    assert len(recorded) >= 3
    solved = {name: 0 for name in usable_solvers()}
    for qp in recorded:
        ref = make_solver("daqp").solve(qp)
        assert ref.success
        for name in usable_solvers():
            sol = make_solver(name).solve(qp)
            if not sol.success:
                continue
            solved[name] += 1
            assert qp.relative_residual(sol.x) < REL_TOL, name
            assert qp.objective(sol.x) == pytest.approx(qp.objective(ref.x), rel=OBJECTIVE_RTOL, abs=1e-6), name
    for name, count in solved.items():
        assert count == len(recorded) or name in FRAGILE, (name, count)


@pytest.mark.parametrize("cone, edges", [("inner", 4), ("inner", 6), ("outer", 4), ("exact", 4)])
def test_realised_forces_satisfy_their_cone(cone, edges):
    solver = "clarabel" if cone == "exact" else "daqp"
    mu = 0.7
    s = stand([f"controller.cone={cone}", f"controller.cone_edges={edges}", f"controller.solver={solver}",
               f"object.friction={mu}"], duration=0.5)
    f = s["_log"]["tray_forces_qp"].reshape(-1, 3)
    g = s["_log"]["ground_forces_qp"].reshape(-1, 3)
    mu_g = ControllerConfig().ground_friction
    if cone == "exact":
        assert np.all(inside_cone(f, mu, tol=1e-6)) and np.all(inside_cone(g, mu_g, tol=1e-6))
    else:
        assert np.all(inside_polyhedral(f, mu, cone, edges, tol=1e-6))
        assert np.all(inside_polyhedral(g, mu_g, cone, edges, tol=1e-6))
    if cone == "inner":  # inscribed: inside the true cone too
        assert np.all(inside_cone(f, mu, tol=1e-6))


@pytest.mark.parametrize("mode", list(MODES))
def test_fixed_variable_presolve_keeps_the_optimum(mode_qps, mode):
    """wbc.presolve drops the variables pinned by their bounds (stance slacks, swing forces, and here
    three joint-limit slacks pinned away from zero, which shifts the right-hand sides); the expanded
    solution of the smaller QP is the full QP's optimum (same objective, feasible, the fixed values kept)."""
    from wbc.presolve import FixedVariables

    _, qp, _ = mode_qps[mode]
    qp = qp.copy()
    pinned = np.flatnonzero(np.isinf(qp.lbz) & np.isinf(qp.ubz))[-3:]  # s_q: free slacks
    qp.lbz[pinned] = qp.ubz[pinned] = 0.01
    fixed = np.flatnonzero(qp.lbz == qp.ubz)
    assert fixed.size >= 15
    pre = FixedVariables()
    small = pre.reduce(qp)
    assert small.n == qp.n - fixed.size
    for name in ("daqp", "quadprog", "piqp", "clarabel"):
        if name not in usable_solvers():
            continue
        full = make_solver(name).solve(qp)
        sol = make_solver(name).solve(small)
        assert full.success and sol.success, name
        x = pre.expand(sol.x)
        assert np.array_equal(x[fixed], qp.lbz[fixed]), name
        assert qp.relative_residual(x) < REL_TOL, name
        assert qp.objective(x) == pytest.approx(qp.objective(full.x), rel=OBJECTIVE_RTOL, abs=1e-6), name
        if name == "daqp":  # an exact active-set solve; with cond(H) ~ 1e10 interior-point answers
            # agree in the objective, not to 1e-4 in every variable
            assert np.max(np.abs(x - full.x)) < 1e-4 * (1.0 + np.max(np.abs(full.x)))


def test_controller_torques_do_not_depend_on_the_presolve():
    """The same state and references, a swing mode: torques with and without the presolve agree."""
    taus = []
    for presolve in ("fixed", "none"):
        ctrl, scene, q, v, refs = controller_at_start(ControllerConfig(codegen="vm", presolve=presolve))
        refs.foot_pos[[0, 3]] += [0.0, -0.02, 0.03]
        out = ctrl.step(q, v, refs, ctrl.contact_state([False, True, True, False]))
        assert out.success
        taus.append(out.tau.copy())
    assert np.allclose(taus[0], taus[1], rtol=1e-5, atol=1e-4 * np.max(np.abs(taus[1])))
