"""controller.terms = "symbolic": CasADi robot terms against Pinocchio, the QP data of both backends,
the one-graph state function and its C export, and the observer's in-graph pieces."""

from __future__ import annotations

import subprocess

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from robots import Robot
from wbc.codegen import c_compiler
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.robot_terms import TERM_BLOCKS, RobotTerms, TermVector
from wbc.robot_terms_symbolic import build_terms_function
from wbc.state_function import export_c, state_qp_function


def _random_states(robot: Robot, n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    lo = np.r_[-np.ones(3), -np.ones(4), robot.limits.lower]
    hi = np.r_[np.ones(3), np.ones(4), robot.limits.upper]
    for _ in range(n):
        yield pin.randomConfiguration(robot.model, lo, hi), rng.normal(scale=1.0, size=robot.nv)


def _blocks(vector: np.ndarray, robot: Robot) -> TermVector:
    t = TermVector(robot.nv)
    t.vector[:] = vector
    return t


def _dense(t: TermVector, name: str) -> np.ndarray:
    a = np.asarray(getattr(t, name), float)
    a = a.reshape(a.shape[0], -1)
    return np.triu(a) + np.triu(a, 1).T if name == "M" else a


def test_symbolic_terms_equal_pinocchio_at_random_states(robot):
    f, backend = build_terms_function(robot)
    assert backend in ("adam", "pinocchio.casadi")
    num = RobotTerms(robot)
    for q, v in _random_states(robot, 6):
        num.update(q, v)
        sym = _blocks(np.asarray(f(q, v)).ravel(), robot)
        for name in TERM_BLOCKS:
            assert np.allclose(_dense(sym, name), _dense(num, name), rtol=0, atol=1e-8), name


@pytest.mark.skipif(c_compiler() is None, reason="no C compiler on this machine")
def test_a_start_with_the_terms_in_the_cache_index_loads_them_without_the_graph(robot, tmp_path, monkeypatch):
    """The second start finds the optimised library through the index and builds no graph; its
    terms are the built function's to the bit. A library missing from the cache (or another robot)
    finds nothing, and the graph is built and compiled as on a first start."""
    from wbc import codegen
    from wbc.robot_terms_symbolic import SymbolicRobotTerms, terms_index

    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(codegen, "TIERED_MIN_BYTES", 1 << 40)  # one -O2 build: the index names it at once
    first = SymbolicRobotTerms(robot, "jit")
    first.compiled.wait()
    assert first._function is not None and not first.compiled.cache_hit
    second = SymbolicRobotTerms(robot, "jit")
    assert second._function is None and second.compiled.library == first.compiled.library
    for q, v in _random_states(robot, 4, seed=2):
        first.update(q, v)
        second.update(q, v)
        assert np.array_equal(first.vector, second.vector)
    assert second._function is None  # evaluating did not build it either
    assert terms_index(robot, "adam") != terms_index(Robot(object_side=robot.object_side + 0.01), "adam")
    first.compiled.library.unlink()
    third = SymbolicRobotTerms(robot, "jit")
    assert third._function is not None and not third.compiled.cache_hit


def test_mass_matrix_rate_is_c_plus_c_transpose_times_v(robot):
    """dM/dt v of both backends against a central difference of M along the motion."""
    f, _ = build_terms_function(robot)
    num = RobotTerms(robot)
    data = robot.model.createData()
    eps = 1e-6
    for q, v in _random_states(robot, 3, seed=2):
        def M_at(s):
            Mq = pin.crba(robot.model, data, pin.integrate(robot.model, q, s * v))
            return np.triu(Mq) + np.triu(Mq, 1).T
        fd = (M_at(eps) - M_at(-eps)) / (2 * eps) @ v
        num.update(q, v)
        assert np.allclose(num.Mdot_v, fd, atol=1e-5)
        assert np.allclose(_blocks(np.asarray(f(q, v)).ravel(), robot).Mdot_v, fd, atol=1e-5)


def test_com_velocity_is_the_time_derivative_of_the_com(robot):
    """Both backends' v_com against a central difference of the CoM along v (the numeric path once
    read Pinocchio's data.vcom, which ccrba leaves unset)."""
    f, _ = build_terms_function(robot)
    num = RobotTerms(robot)
    data = robot.model.createData()
    eps = 1e-6
    for q, v in _random_states(robot, 3, seed=1):
        fd = (pin.centerOfMass(robot.model, data, pin.integrate(robot.model, q, eps * v))
              - pin.centerOfMass(robot.model, data, pin.integrate(robot.model, q, -eps * v))) / (2 * eps)
        num.update(q, v)
        assert np.allclose(num.vcom, fd, atol=1e-6)
        assert np.allclose(_blocks(np.asarray(f(q, v)).ravel(), robot).vcom.ravel(), fd, atol=1e-6)


def test_observer_swing_term_equals_the_projected_formula(robot):
    """The in-graph J_sw M_c^-1 P J_sw' F_hat_sw (tree factorization, no projector formed) against
    the direct formula with P = I - J_st^+ J_st and M_c = P M + I - P (the paper's (14))."""
    ctrl = WholeBodyController(robot, ControllerConfig(codegen="vm", terms="numeric", tick="staged"))
    swing_term = ca.Function("swing", ctrl.builder._inputs(), [ca.vec(ctrl.symbols.obs_swing)])
    stance = np.array([False, True, True, False])
    rows = np.repeat(stance, 3)
    t = RobotTerms(robot)
    for q, v in _random_states(robot, 3, seed=5):
        t.update(q, v)
        M = np.triu(t.M) + np.triu(t.M, 1).T
        r = np.random.default_rng(0).normal(size=robot.nv)
        # r = K (M v - p0 - integral): with K = 1 and no integral, p0 = M v - r gives this r
        ctrl.params["obs_gain"][:] = 1.0
        ctrl.params["obs_int"][:] = 0.0
        ctrl.params["obs_p0"][:] = M @ t.v - r
        ctrl.params["stance"][:] = stance
        J = t.J_feet
        F = np.linalg.solve(J @ J.T + 1e-9 * np.eye(12), J @ r)
        Jst, Jsw = J[rows], J[~rows]
        P = np.eye(robot.nv) - Jst.T @ np.linalg.solve(Jst @ Jst.T, Jst)
        Mc = P @ M + np.eye(robot.nv) - P
        ref = Jsw @ np.linalg.solve(Mc, P @ (Jsw.T @ F[~rows]))
        got = np.asarray(swing_term(t.vector, ctrl.params.vector)).reshape(4, 3)
        assert np.allclose(got[~stance].ravel(), ref, atol=1e-8 * (1 + np.abs(ref).max()))
        assert np.allclose(got[stance], 0.0)


@pytest.fixture(scope="module")
def course_states():
    """(q, v, stance) of 12 ticks spread over the first 3 s of the default course (a walk with swings)."""
    log = run_episode(load_config(None, ["scenario.duration=3.0"]), keep_log=True).log
    idx = np.linspace(0, len(log["t"]) - 1, 12).astype(int)
    states = []
    for i in idx:
        quat = log["base_quat_wxyz"][i].astype(float)
        quat /= np.linalg.norm(quat)
        q = np.r_[log["base_pos"][i], quat[1:], quat[0], log["joint_pos"][i]]
        v = np.r_[log["base_vel"][i], log["joint_vel"][i]]
        states.append((q, v, log["stance"][i].copy()))
    assert any(not st.all() for _, _, st in states), "no swing phase among the recorded states"
    return states


def _qp_data(ctrl: WholeBodyController, q, v, stance) -> list[np.ndarray]:
    ctrl.terms.update(q, v)
    ctrl.params["stance"][:] = stance
    ctrl.params["f_min"][:] = np.where(stance, 2.0, 0.0)
    ctrl.compiled()
    return [o.copy() for o in ctrl.compiled.outputs]


def _assert_same(a: list[np.ndarray], b: list[np.ndarray], names: list[str], rtol: float = 1e-9) -> None:
    for name, x, y in zip(names, a, b):
        x, y = np.asarray(x).ravel(order="F"), np.asarray(y).ravel(order="F")
        fin = np.isfinite(x)
        assert np.array_equal(fin, np.isfinite(y)), name
        scale = max(1.0, float(np.abs(x[fin]).max(initial=0.0)))
        assert np.abs(x[fin] - y[fin]).max(initial=0.0) <= rtol * scale, name


@pytest.mark.slow
def test_qp_data_of_both_backends_agree_on_course_states(course_states):
    num = WholeBodyController(Robot(), ControllerConfig(codegen="vm", terms="numeric", tick="staged"))
    sym = WholeBodyController(Robot(), ControllerConfig(codegen="vm", terms="symbolic", tick="staged"))
    fused = state_qp_function(sym)
    names = num.compiled.names_out
    fused_names = [fused.name_out(i) for i in range(fused.n_out())]
    for q, v, stance in course_states:
        a = _qp_data(num, q, v, stance)
        b = _qp_data(sym, q, v, stance)
        _assert_same(a, b, names)
        c = dict(zip(fused_names, (np.asarray(o) for o in fused(q, v, sym.params.vector))))
        _assert_same(b, [c[n] for n in names], names, rtol=1e-12)


@pytest.mark.slow
@pytest.mark.skipif(c_compiler() is None, reason="no C compiler on this machine")
def test_exported_c_compiles_and_matches_the_python_path(course_states, tmp_path):
    ctrl = WholeBodyController(Robot(), ControllerConfig(codegen="vm", terms="symbolic", tick="staged"))
    files = export_c(ctrl, tmp_path / "export")
    assert files["source"].parent == tmp_path / "export" and files["header"].is_file()
    lib = tmp_path / "libwbc.so"
    subprocess.run([c_compiler(), "-O1", "-fPIC", "-shared", str(files["source"]), "-o", str(lib), "-lm"], check=True)
    ext = ca.external("wbc_qp_state", str(lib))
    ext_names = [ext.name_out(i) for i in range(ext.n_out())]
    assert "A_tau" in ext_names and "c_tau" in ext_names  # a runtime applies the torque map itself
    for q, v, stance in course_states[::3]:
        py = _qp_data(ctrl, q, v, stance)
        c = dict(zip(ext_names, (np.asarray(o) for o in ext(q, v, ctrl.params.vector))))
        _assert_same(py, [c[n] for n in ctrl.compiled.names_out], ctrl.compiled.names_out, rtol=1e-10)


@pytest.mark.slow
def test_course_with_numeric_terms_matches_symbolic(default_course):
    s = run_episode(load_config(None, ["controller.terms=numeric"]))
    ref = default_course
    assert s["success"], s["status"]
    assert s["qp_failures"] == 0
    # same terms to ~1e-12: the two closed loops stay within these bounds of each other
    assert abs(s["R"] - ref["R"]) < 0.01
    assert abs(s["T"] - ref["T"]) < 0.5e-3
    assert abs(s["slip_max_m"] - ref["slip_max_m"]) < 1e-3
    assert abs(s["object_goal_error_m"] - ref["object_goal_error_m"]) < 2e-3


def test_terms_option_is_validated_and_export_cli_names_the_backend(tmp_path, capsys):
    from benchmarks.cli import main
    from robots.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="controller.terms"):
        ControllerConfig(terms="analytic").validate()
    assert main(["export-c", "--out", str(tmp_path), "--set", "object.side=0.06"]) == 0
    out = capsys.readouterr().out
    assert "robot terms: adam" in out or "robot terms: pinocchio.casadi" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "wbc_qp_state.c", "wbc_qp_state.h", "wbc_qp_state.json"]
