"""controller.terms = "symbolic": CasADi robot terms against Pinocchio, the QP data of both backends,
the one-graph state function and its C export, and the course with symbolic terms."""

from __future__ import annotations

import subprocess

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from benchmarks.config import load_config
from benchmarks.scenario import run_episode
from robots import ObjectSpec, Robot
from wbc.codegen import c_compiler
from wbc.config import ControllerConfig
from wbc.controller import WholeBodyController
from wbc.robot_terms import TERM_BLOCKS, RobotTerms
from wbc.robot_terms_symbolic import build_terms_function
from wbc.state_function import export_c, parameter_layout, state_qp_function

SIDE = 0.08


def _random_states(robot: Robot, n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    lo = np.r_[-np.ones(3), -np.ones(4), robot.limits.lower]
    hi = np.r_[np.ones(3), np.ones(4), robot.limits.upper]
    for _ in range(n):
        yield pin.randomConfiguration(robot.model, lo, hi), rng.normal(scale=1.0, size=robot.nv)


def _blocks(vector: np.ndarray, robot: Robot) -> dict[str, np.ndarray]:
    sizes = {"nv": robot.nv, "nj": robot.nj}
    out, off = {}, 0
    for name, (r, c) in TERM_BLOCKS.items():
        r, c = sizes.get(r, r), sizes.get(c, c)
        out[name] = vector[off : off + r * c].reshape(c, r).T
        off += r * c
    return out


def _numeric(terms: RobotTerms, name: str) -> np.ndarray:
    a = np.asarray(getattr(terms, name), float)
    a = a.reshape(a.shape[0], -1)
    return np.triu(a) + np.triu(a, 1).T if name == "M" else a


def test_symbolic_terms_equal_pinocchio_at_random_states(robot):
    f, backend = build_terms_function(robot, SIDE)
    assert backend in ("adam", "pinocchio.casadi")
    num = RobotTerms(robot, SIDE)
    for q, v in _random_states(robot, 6):
        num.update(q, v)
        sym = _blocks(np.asarray(f(q, v)).ravel(), robot)
        for name in TERM_BLOCKS:
            assert np.allclose(sym[name], _numeric(num, name), rtol=0, atol=1e-8), name


def test_com_velocity_is_the_time_derivative_of_the_com(robot):
    """Both backends' v_com against a central difference of the CoM along v (the numeric path once
    read Pinocchio's data.vcom, which ccrba leaves unset)."""
    f, _ = build_terms_function(robot, SIDE)
    num = RobotTerms(robot, SIDE)
    data = robot.model.createData()
    eps = 1e-6
    for q, v in _random_states(robot, 3, seed=1):
        fd = (pin.centerOfMass(robot.model, data, pin.integrate(robot.model, q, eps * v))
              - pin.centerOfMass(robot.model, data, pin.integrate(robot.model, q, -eps * v))) / (2 * eps)
        num.update(q, v)
        assert np.allclose(num.vcom, fd, atol=1e-6)
        assert np.allclose(_blocks(np.asarray(f(q, v)).ravel(), robot)["vcom"].ravel(), fd, atol=1e-6)


@pytest.fixture(scope="module")
def course_states():
    """(q, v) of 12 ticks spread over the first 3 s of the default course (a walk with swings)."""
    cfg = load_config(None, ["controller.codegen=vm", "scenario.duration=3.0"])
    log = run_episode(cfg, keep_log=True)["_log"]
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
        fin = np.isfinite(x)
        assert np.array_equal(fin, np.isfinite(y)), name
        scale = max(1.0, float(np.abs(x[fin]).max(initial=0.0)))
        assert np.abs(x[fin] - y[fin]).max(initial=0.0) <= rtol * scale, name


def test_qp_data_of_both_backends_agree_on_course_states(course_states):
    obj = ObjectSpec()
    num = WholeBodyController(Robot(), ControllerConfig(codegen="vm"), obj)
    sym = WholeBodyController(Robot(), ControllerConfig(codegen="vm", terms="symbolic"), obj)
    fused = state_qp_function(sym)
    n_terms = sym.builder.n_params - sum(b["rows"] * b["cols"] for b in parameter_layout(sym))
    for q, v, stance in course_states:
        a = _qp_data(num, q, v, stance)
        b = _qp_data(sym, q, v, stance)
        _assert_same(a, b, num.compiled.names_out)
        c = [np.asarray(o) for o in fused(q, v, sym.params.vector[n_terms:])]
        _assert_same(b, c, num.compiled.names_out, rtol=1e-12)


@pytest.mark.skipif(c_compiler() is None, reason="no C compiler on this machine")
def test_exported_c_compiles_and_matches_the_python_path(course_states, tmp_path):
    ctrl = WholeBodyController(Robot(), ControllerConfig(codegen="vm", terms="symbolic"), ObjectSpec())
    files = export_c(ctrl, tmp_path / "export")
    assert files["source"].parent == tmp_path / "export" and files["header"].is_file()
    lib = tmp_path / "libwbc.so"
    subprocess.run([c_compiler(), "-O1", "-fPIC", "-shared", str(files["source"]), "-o", str(lib), "-lm"], check=True)
    ext = ca.external("wbc_qp_state", str(lib))
    n_p = ext.size1_in(2)
    for q, v, stance in course_states[::3]:
        py = _qp_data(ctrl, q, v, stance)
        c = [np.asarray(o) for o in ext(q, v, ctrl.params.vector[-n_p:])]
        _assert_same(py, c, ctrl.compiled.names_out, rtol=1e-10)


def test_course_with_symbolic_terms_matches_numeric(default_course):
    s = run_episode(load_config(None, ["controller.codegen=vm", "controller.terms=symbolic"]))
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
