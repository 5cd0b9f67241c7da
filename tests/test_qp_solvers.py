"""Every backend on QPs of every contact mode and on QPs recorded from the closed loop; the registry."""

import builtins

import numpy as np
import pytest

from benchmarks.episode import QPRecorder
from helpers import controller_at_start, stand, swing_refs
from wbc.cones import inside_cone, inside_polyhedral
from wbc.config import ControllerConfig
from wbc.solvers import make_solver, usable_solvers
from wbc.solvers.settings import PROFILES

MODES = {
    "four_legs": [True, True, True, True],
    "fl_br_swing": [False, True, True, False],
    "fr_bl_swing": [True, False, False, True],
}
OBJECTIVE_RTOL = 1e-4
# HiGHS's QP method stops with ~1e-4 primal infeasibility or an unset status on part of these QPs
# (its own KKT check rejects them); when it does return a solution, that solution must agree.
FRAGILE = {"highs", "casadi:highs", "casadi:qrqp"}
ACTIVE_SET = {"daqp", "quadprog", "casadi:qpoases", "casadi:daqp"}
REL_TOL = ControllerConfig().residual_tol  # what the controller accepts: 1e-6 of the QP's scale


def mode_qp(stance):
    ctrl, est, refs = controller_at_start()
    out = ctrl.step(est, swing_refs(refs, stance), ctrl.contact_state(stance))
    assert out.success
    return ctrl, ctrl.qp.copy()


@pytest.fixture(scope="module")
def mode_qps():
    return {name: mode_qp(st) for name, st in MODES.items()}


@pytest.mark.parametrize("mode", list(MODES))
def test_every_backend_solves_every_contact_mode(mode_qps, mode):
    ctrl, qp = mode_qps[mode]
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
        # a swinging foot's coefficients enter nothing but their regularisation: exactly zero for
        # active-set solvers (interior-point ones keep a margin from the bound lambda >= 0 there)
        if name in ACTIVE_SET:
            assert np.all(np.abs(lam[swing]) < 1e-8), name


def test_daqp_keeps_its_duals(mode_qps):
    _, qp = mode_qps["four_legs"]
    sol = make_solver("daqp").solve(qp)
    assert sol.duals is not None and sol.duals.size == qp.n + qp.b_eq.size + qp.l_in.size
    assert np.any(np.abs(sol.duals) > 0)


@pytest.mark.slow
def test_solvers_agree_on_recorded_closed_loop_qps():
    """QPs copied every 150 ticks of a standing run (with a push, so they differ), by a hook."""
    rec = QPRecorder(every=150)
    stand(["sim.push_force=[0.0, 20.0, 0.0]", "sim.push_start=0.3", "sim.push_duration=0.3"], duration=1.0, hooks=[rec])
    assert len(rec.qps) >= 3 and rec.index[:2] == [0, 150]
    solved = {name: 0 for name in usable_solvers()}
    for qp in rec.qps:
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
        assert count == len(rec.qps) or name in FRAGILE, (name, count)


@pytest.mark.parametrize("cone, edges", [("inner", 4), ("inner", 6), ("outer", 4), ("exact", 4)])
def test_realised_forces_satisfy_their_cone(cone, edges):
    solver = "clarabel" if cone == "exact" else "daqp"
    mu = 0.7
    s = stand([f"controller.cone={cone}", f"controller.cone_edges={edges}", f"controller.solver={solver}",
               f"object.friction={mu}"], duration=0.3)
    f = s.log["tray_forces_qp"].reshape(-1, 3)
    g = s.log["ground_forces_qp"].reshape(-1, 3)
    mu_g = ControllerConfig().ground_friction
    if cone == "exact":
        assert np.all(inside_cone(f, mu, tol=1e-6)) and np.all(inside_cone(g, mu_g, tol=1e-6))
    else:
        assert np.all(inside_polyhedral(f, mu, cone, edges, tol=1e-6))
        assert np.all(inside_polyhedral(g, mu_g, cone, edges, tol=1e-6))
    if cone == "inner":  # inscribed: inside the true cone too
        assert np.all(inside_cone(f, mu, tol=1e-6))


def test_a_failing_backend_import_removes_only_that_backend(monkeypatch):
    """The registry imports each family in its own try block: a broken clarabel package takes out
    the 'clarabel' name and nothing else."""
    from wbc.solvers import registry

    before = set(registry.usable_solvers())
    real_import = builtins.__import__

    def broken(name, *args, **kwargs):
        if name == "clarabel" or name.startswith("clarabel."):
            raise ImportError("clarabel is broken here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", broken)
    monkeypatch.delitem(__import__("sys").modules, "wbc.solvers.clarabel_conic", raising=False)
    monkeypatch.delitem(__import__("sys").modules, "clarabel", raising=False)
    registry.candidates.cache_clear()
    registry.usable_solvers.cache_clear()
    try:
        after = set(registry.usable_solvers())
    finally:
        monkeypatch.undo()
        registry.candidates.cache_clear()
        registry.usable_solvers.cache_clear()
    assert "clarabel" in before and before - after == {"clarabel"}
    assert set(registry.usable_solvers()) == before  # restored


ITERATIVE = ("clarabel", "piqp", "proxqp")  # OSQP polishes its answer: exact at any profile it converges in


@pytest.mark.parametrize("profile", list(PROFILES))
def test_every_backend_accepts_every_settings_profile(mode_qps, profile):
    """Each profile's options are valid for every backend (a rejected option name would fail the
    solve): every backend returns a solution of a four-legged stance QP under every profile. OSQP's
    ADMM may need more than its caps for 1e-9 (an iteration limit, not a rejected option)."""
    _, qp = mode_qps["four_legs"]
    for name in usable_solvers():
        sol = make_solver(name, settings=profile).solve(qp)
        capped = name == "osqp" and profile == "high_accuracy"
        assert sol.success or name in FRAGILE or capped, (name, profile, sol.status)


@pytest.mark.parametrize("name", [n for n in ITERATIVE if n in usable_solvers()])
def test_the_settings_profile_sets_the_accuracy(mode_qps, name):
    """An iterative backend asked for 1e-9 ends closer to DAQP's (active-set, exact) optimum than the
    same backend asked for 1e-3, in objective gap plus constraint violation: the profile reaches
    the backend's own tolerances. (The optimal x itself is ill-determined: cond(H) ~ 5e10.)"""
    _, qp = mode_qps["fl_br_swing"]
    f_ref = qp.objective(make_solver("daqp").solve(qp).x)

    def error(profile):
        x = make_solver(name, settings=profile).solve(qp).x
        return abs(qp.objective(x) - f_ref) / abs(f_ref) + qp.relative_residual(x)

    err = {p: error(p) for p in ("low_accuracy", "high_accuracy")}
    assert err["high_accuracy"] < 0.1 * err["low_accuracy"], err


def test_a_solver_of_the_solvers_extra_that_is_missing_names_the_extra(monkeypatch):
    """Without the osqp package, asking for 'osqp' says which extra installs it."""
    from robots.errors import WaiterError
    from wbc.solvers import registry

    installed = {k: v for k, v in registry.candidates().items() if k != "osqp"}
    monkeypatch.setattr(registry, "candidates", lambda: installed)
    monkeypatch.setattr(registry, "usable_solvers", lambda: ("daqp", "clarabel"))
    with pytest.raises(WaiterError, match=r"osqp package: pip install 'legged-waiter\[solvers\]'"):
        registry.require_solver("osqp")
