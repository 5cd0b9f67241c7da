"""The structured DAQP tick (``controller.tick = "structured"``): the Hessian's blocks, the same
solutions as DAQP's own set-up on the controller's QPs, failures reported, and the same closed loop."""

import casadi as ca
import numpy as np
import pytest

from helpers import controller_at_start, swing_refs
from wbc.config import ControllerConfig
from wbc.solvers import QPData, make_solver
from wbc.solvers.structured_daqp import StructuredDaqp, hessian_blocks

STANCES = ([True] * 4, [False, True, True, False], [True, False, False, True])


def _pattern(n: int, entries: list[tuple[int, int]]) -> ca.Sparsity:
    rows = list(range(n)) + [i for i, _ in entries] + [j for _, j in entries]
    cols = list(range(n)) + [j for _, j in entries] + [i for i, _ in entries]
    return ca.Sparsity.triplet(n, n, rows, cols)


def test_the_blocks_are_the_finest_split_no_nonzero_crosses():
    assert hessian_blocks(_pattern(5, [(0, 1), (2, 4)])).tolist() == [2, 2, 5, 5, 5]
    assert hessian_blocks(_pattern(4, [])).tolist() == [1, 2, 3, 4]  # diagonal: one block per variable
    assert hessian_blocks(_pattern(4, [(0, 3)])).tolist() == [4] * 4  # a far corner joins everything between
    assert hessian_blocks(ca.Sparsity.dense(3, 3)).tolist() == [3, 3, 3]


def _solver(qp: QPData, sparsity: ca.Sparsity):
    """A StructuredDaqp over column-major copies of ``qp`` (as CasADi's buffers hold them)."""
    A = np.vstack([qp.A_eq, qp.A_in])
    bufs = {"H": np.ascontiguousarray(qp.H.T).ravel(), "g": qp.g.copy(), "A": np.ascontiguousarray(A.T).ravel(),
            "lba": np.concatenate([qp.b_eq, qp.l_in]), "uba": np.concatenate([qp.b_eq, qp.u_in]),
            "lbz": qp.lbz.copy(), "ubz": qp.ubz.copy()}
    x = np.zeros(qp.n)
    return StructuredDaqp(sparsity, A.shape[0], bufs, x, 1e-7, 20000), bufs, x


@pytest.fixture(scope="module")
def stance_qps():
    out = []
    for stance in STANCES:
        ctrl, est, refs = controller_at_start()
        assert ctrl.step(est, swing_refs(refs, stance), ctrl.contact_state(stance)).success
        out.append((ctrl, ctrl.qp.copy()))
    return out


def test_the_controllers_hessian_is_block_diagonal_accelerations_and_forces(stance_qps):
    ctrl, qp = stance_qps[0]
    ends = hessian_blocks(ctrl.builder.hessian_sparsity())
    assert len(set(ends.tolist())) >= 2 and ends[-1] == ctrl.layout.size
    first = int(ends[0])
    assert np.all(qp.H[:first, first:] == 0.0) and first == ctrl.robot.nv  # the accelerations' block


@pytest.mark.parametrize("k", range(len(STANCES)))
def test_the_same_optimum_as_daqps_own_set_up(stance_qps, k):
    ctrl, qp = stance_qps[k]
    ref = make_solver("daqp").solve(qp)
    solve, _, x = _solver(qp, ctrl.builder.hessian_sparsity())
    assert solve() == 0 and solve.exitflag == 1
    assert qp.relative_residual(x) < 1e-9
    assert abs(solve.violation - qp.primal_residual(x)) <= 1e-9 * qp.scale()
    assert qp.objective(x) == pytest.approx(qp.objective(ref.x), rel=1e-9, abs=1e-9)
    assert np.max(np.abs(x - ref.x)) <= 1e-5 * (1.0 + np.max(np.abs(ref.x)))


def test_an_infeasible_qp_and_a_hessian_not_positive_definite_are_failures(stance_qps):
    ctrl, qp = stance_qps[0]
    bad = qp.copy()
    bad.lbz[-1], bad.ubz[-1] = 1.0, -1.0  # contradictory bounds
    solve, _, _ = _solver(bad, ctrl.builder.hessian_sparsity())
    assert solve() != 0 and solve.exitflag < 0 and solve.violation == np.inf
    flat = qp.copy()
    flat.H[0, :] = flat.H[:, 0] = 0.0
    solve, _, _ = _solver(flat, ctrl.builder.hessian_sparsity())
    assert solve() != 0 and solve.exitflag == -9


def test_the_structured_tick_applies_what_the_fused_tick_applies():
    """One tick of each at the same state: the torques and the QP's forces agree to DAQP's tolerance."""
    outs = {}
    for tick in ("fused", "structured"):
        ctrl, est, refs = controller_at_start(ControllerConfig(codegen="jit", tick=tick))
        out = ctrl.step(est, refs, ctrl.contact_state())
        assert out.success and ctrl.describe()["tick"] == tick
        outs[tick] = (out.tau.copy(), out.ground_forces.copy(), out.tray_forces.copy())
    for a, b in zip(outs["fused"], outs["structured"]):
        assert np.allclose(a, b, rtol=1e-6, atol=1e-6 * (1 + np.abs(a).max()))


def test_the_structured_tick_without_a_c_entry_point_applies_what_the_one_call_applies():
    """In CasADi's VM the generated functions have no C entry point: the structured tick then
    evaluates, solves and applies by separate calls, with the same torques and forces."""
    outs = {}
    for codegen in ("jit", "vm"):
        ctrl, est, refs = controller_at_start(ControllerConfig(codegen=codegen, tick="structured"))
        out = ctrl.step(est, swing_refs(refs, STANCES[1]), ctrl.contact_state(STANCES[1]))
        assert out.success and ctrl.describe()["tick"] == "structured"
        assert (ctrl._tick is not None) is (codegen == "jit")
        outs[codegen] = (out.tau.copy(), out.ground_forces.copy(), out.tray_forces.copy(), ctrl.params["obs_int"].copy())
    for a, b in zip(outs["jit"], outs["vm"]):
        assert np.allclose(a, b, rtol=1e-6, atol=1e-6 * (1 + np.abs(a).max()))  # the two evaluations round differently


@pytest.mark.slow
def test_the_one_call_structured_tick_runs_the_loop_its_two_calls_run_to_the_bit():
    """The structured tick in one C call (the QP function, the solve and the post function at their
    entry points) against the same tick by separate calls from Python: 1.5 s of the course (stance,
    the first swings) gives the same run log, every array but the timings identical."""
    from benchmarks.config import load_config
    from benchmarks.episode import Episode

    logs = []
    for one_call in (True, False):
        ep = Episode(load_config(None, ["scenario.duration=1.5", "controller.codegen=jit"]))
        if not one_call:
            ep.controller._tick_pending = False  # no one-call tick: the separate calls
        ep.run(keep_log=True)
        assert (ep.controller._tick is not None) is one_call and ep.controller.describe()["tick"] == "structured"
        logs.append({k: v[: ep.log.n].copy() for k, v in ep.log.data.items() if not k.endswith("_us")})
    assert logs[0].keys() == logs[1].keys()
    for k in logs[0]:
        assert np.array_equal(logs[0][k], logs[1][k]), k


def test_the_structured_tick_needs_daqp():
    from benchmarks.config import load_config

    with pytest.raises(ValueError, match="controller.tick = 'structured' solves with DAQP.*'staged'"):
        load_config(None, ["controller.tick=structured", "controller.solver=osqp"])
