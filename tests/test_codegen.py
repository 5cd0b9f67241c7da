"""Compiled functions equal CasADi's VM; the compile cache verifies what it loads and falls back to the VM."""

import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from helpers import controller_at_start, swing_refs
from wbc import codegen
from wbc.codegen import BufferedFunction, c_compiler
from wbc.config import ControllerConfig

needs_cc = pytest.mark.skipif(c_compiler() is None, reason="no C compiler on this machine")


def small_function(k: float = 2.0) -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("waiter_cache_probe", [x], [k * ca.sin(x) + ca.dot(x, x)], ["x"], ["y"])


@needs_cc
def test_the_qp_function_compiled_equals_the_vm():
    ctrl, est, refs = controller_at_start(ControllerConfig(codegen="vm", tick="staged"))
    est.v[:] = np.random.default_rng(0).normal(scale=0.1, size=est.v.size)
    est.update()
    stance = [False, True, True, False]
    ctrl.step(est, swing_refs(refs, stance), ctrl.contact_state(stance))  # every parameter block set
    ctrl.compiled()
    vm_out = [o.copy() for o in ctrl.compiled.outputs]
    jit = BufferedFunction(ctrl.function, "jit", inputs=[ctrl.terms.vector, ctrl.params.vector])
    assert jit.mode == "jit"
    jit()
    for name, a, b in zip(jit.names_out, vm_out, jit.outputs):
        finite = np.isfinite(a)
        assert np.array_equal(finite, np.isfinite(b)), name
        assert np.allclose(a[finite], b[finite], rtol=1e-12, atol=1e-12), name


@pytest.mark.parametrize("mode", ["jit", "vm"])
def test_a_call_that_cannot_fail_skips_the_status_and_one_that_can_reads_it(mode):
    """An SX function without calls of other functions evaluates on every call and returns 0 without
    reading CasADi's status; a function with a nested QP solver that fails returns CasADi's nonzero
    status (the outputs computed before the solver written)."""
    if mode == "jit" and c_compiler() is None:
        pytest.skip("no C compiler on this machine")
    f = BufferedFunction(small_function(), mode)
    assert f._cannot_fail
    for x in ([0.1, 0.2, 0.3], [1.0, -2.0, 0.5]):
        f.inputs[0][:] = x
        assert f() == 0
        assert np.allclose(f.outputs[0], 2.0 * np.sin(x) + np.dot(x, x), rtol=1e-14)
    z, p = ca.SX.sym("z"), ca.SX.sym("p")
    qp = ca.qpsol("probe_infeasible", "qpoases", {"x": z, "f": z**2, "g": ca.vertcat(z - p, z + p), "p": p},
                  {"printLevel": "none", "error_on_fail": False})
    X, P = ca.MX.sym("X"), ca.MX.sym("P")
    sol = qp(x0=X, p=P, lbg=ca.vertcat(1.0, -ca.inf), ubg=ca.vertcat(ca.inf, -1.0))  # z >= 1 + p and z <= -1 - p
    g = BufferedFunction(ca.Function("probe_nested", [X, P], [2 * P, sol["x"]]), "vm")
    assert not g._cannot_fail
    g.inputs[1][:] = 1.0  # z >= 2 and z <= -2: infeasible
    assert g() != 0 and g.outputs[0][0] == 2.0


@needs_cc
def test_the_native_entry_point_evaluates_what_the_buffered_call_does():
    """A compiled function called at its C entry point (CasADi's calling convention, the pointers
    NativeCall binds) writes the buffers the buffered call writes, the same values to the bit; an
    empty output is a null pointer it skips; in CasADi's VM there is no native call."""
    import ctypes

    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    f = ca.Function("waiter_native_probe", [x, y], [ca.sin(x) * y[0] + ca.dot(x, x), ca.DM.zeros(0, 1), ca.cos(y) / (1 + x[:2])],
                    ["x", "y"], ["a", "none", "b"])
    buffered = BufferedFunction(f, "jit")
    native = buffered.native()
    assert native is not None and native.res[1] is None
    call = ctypes.CFUNCTYPE(ctypes.c_int, *([ctypes.c_void_p] * 4), ctypes.c_int)(native.address)
    for values in ([0.1, 0.2, 0.3, 0.5, -1.0], [1.0, -2.0, 0.5, 3.0, 0.25]):
        buffered.inputs[0][:], buffered.inputs[1][:] = values[:3], values[3:]
        buffered()
        expected = [o.copy() for o in buffered.outputs]
        for o in buffered.outputs:
            o[:] = np.nan
        assert call(*native.pointers, 0) == 0
        for a, b in zip(buffered.outputs, expected):
            assert np.array_equal(a, b)
    assert BufferedFunction(f, "vm").native() is None


def _build(tmp_path, monkeypatch, k=2.0) -> BufferedFunction:
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path))
    f = BufferedFunction(small_function(k), "jit")
    f.inputs[0][:] = [0.1, 0.2, 0.3]
    f()
    return f


@needs_cc
def test_a_second_build_comes_from_the_cache_and_the_cache_is_private(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    first = _build(cache, monkeypatch)
    assert not first.cache_hit and first.mode == "jit"
    second = _build(cache, monkeypatch)
    assert second.cache_hit
    assert np.allclose(second.outputs[0], 2 * np.sin([0.1, 0.2, 0.3]) + 0.14)
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700
    assert len(list(cache.glob("*.so"))) == 1 and len(list(cache.glob("*.sha256"))) == 1


@needs_cc
@pytest.mark.parametrize("damage", ["truncated", "empty", "foreign", "no digest"])
def test_a_damaged_or_foreign_cached_library_is_rebuilt_not_loaded(tmp_path, monkeypatch, damage):
    cache = tmp_path / "cache"
    _build(cache, monkeypatch)
    lib = next(cache.glob("*.so"))
    if damage == "truncated":
        lib.write_bytes(lib.read_bytes()[: lib.stat().st_size // 3])
    elif damage == "empty":
        lib.write_bytes(b"")
    elif damage == "foreign":  # another (valid) library under this one's name
        other = _build(tmp_path / "other", monkeypatch, k=5.0)
        assert not other.cache_hit
        lib.write_bytes(next((tmp_path / "other").glob("*.so")).read_bytes())
        monkeypatch.setenv("LEGGED_WAITER_CACHE", str(cache))
    else:
        lib.with_suffix(".sha256").unlink()
    again = _build(cache, monkeypatch)
    assert not again.cache_hit  # rebuilt
    assert np.allclose(again.outputs[0], 2 * np.sin([0.1, 0.2, 0.3]) + 0.14)  # the right code ran


def mixing_function() -> ca.Function:
    """Chains of products, sums, divisions and transcendental functions: where a compiler's
    optimisation could change the bits (contraction into FMAs, reassociation), it would here."""
    x = ca.SX.sym("x", 8)
    y = x
    for k in range(12):
        y = ca.sin(y) * (1.0 + 0.1 * k) + ca.tanh(y * y / (2.0 + ca.cos(ca.vertcat(y[1:], y[0])))) - ca.sqrt(1.0 + y * y) * 0.3
    return ca.Function("waiter_tier_probe", [x], [y, ca.sum1(y * y)], ["x"], ["y", "s"])


def _library_of(f: ca.Function, tmp_path, flags) -> Path:
    src = codegen.generate_c(f, tmp_path / "src")
    return codegen.library_path(c_compiler(), src, f.name(), (), flags)


def _wait_for(lib, seconds: float = 120.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if codegen._verified(lib) and not codegen.claim_path(lib).exists():
            return True
        time.sleep(0.1)
    return False


@needs_cc
def test_a_large_function_runs_its_quick_build_first_and_its_optimised_build_from_the_next_start(tmp_path, monkeypatch):
    monkeypatch.setattr(codegen, "TIERED_MIN_BYTES", 0)
    monkeypatch.setattr(codegen, "QUICK_CFLAGS", ("-O1", "-fPIC", "-shared", "-fno-math-errno"))
    monkeypatch.setattr(codegen, "DEFER_OPTIMISED", False)  # the job need not wait for this test session to end
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    f = mixing_function()
    optimised = _library_of(f, tmp_path, codegen.CFLAGS)
    first = BufferedFunction(f, "jit")
    assert first.mode == "jit" and not first.cache_hit
    assert first.library == _library_of(f, tmp_path, codegen.QUICK_CFLAGS) != optimised
    assert _wait_for(optimised), "the detached -O2 build did not land"
    assert not list((tmp_path / "cache").glob(".*")), "the job left its source copy or its claim"
    second = BufferedFunction(f, "jit")
    assert second.cache_hit and second.library == optimised
    for x in np.random.default_rng(1).normal(scale=2.0, size=(20, 8)):
        outs = []
        for fn in (first, second):
            fn.inputs[0][:] = x
            fn()
            outs.append([o.copy() for o in fn.outputs])
        for a, b in zip(*outs):
            assert np.all(np.isfinite(a)) and np.array_equal(a, b)  # the two tiers give the same bits


@needs_cc
def test_a_live_claim_keeps_a_second_job_from_starting_and_a_dead_one_is_taken_over(tmp_path, monkeypatch):
    monkeypatch.setattr(codegen, "DEFER_OPTIMISED", False)
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    f = mixing_function()
    src = codegen.generate_c(f, tmp_path / "src")
    lib = codegen.library_path(c_compiler(), src, f.name(), (), codegen.CFLAGS)
    claim = codegen.claim_path(lib)
    claim.write_text(str(os.getpid()))  # a live process holds it
    codegen._build_later(c_compiler(), src, lib, (), codegen.CFLAGS)
    assert claim.read_text() == str(os.getpid()) and not lib.with_name(f".{lib.stem}.c").exists()
    time.sleep(0.5)
    assert not lib.exists()
    gone = subprocess.Popen(["true"])
    gone.wait()
    claim.write_text(str(gone.pid))  # a job that died
    codegen._build_later(c_compiler(), src, lib, (), codegen.CFLAGS)
    assert _wait_for(lib) and codegen._verified(lib)


@needs_cc
def test_the_optimised_build_waits_for_the_process_that_started_it(tmp_path, monkeypatch):
    """The job compiles only once the process it follows has ended: it takes no core from its run."""
    from wbc import library_install

    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    src = codegen.generate_c(mixing_function(), tmp_path / "src")
    lib = codegen.library_path(c_compiler(), src, "waiter_tier_probe", (), codegen.CFLAGS)
    starter = subprocess.Popen(["sleep", "5"])
    job = subprocess.Popen([sys.executable, library_install.__file__, c_compiler(), str(src), str(lib), str(starter.pid),
                            *codegen.CFLAGS, "--"])
    time.sleep(1.5)
    assert job.poll() is None and not lib.exists()  # still waiting
    starter.wait()
    ended = time.time()
    assert job.wait(timeout=120) == 0 and codegen._verified(lib)
    assert lib.stat().st_mtime > ended - 0.5  # written after the starter ended, not during its 5 s (a compile is < 1 s)


def test_a_failing_compiler_falls_back_to_the_vm_with_its_error(tmp_path, monkeypatch):
    broken = tmp_path / "cc"
    broken.write_text("#!/bin/sh\necho 'cc: error: unsupported option -O2 on this target' >&2\nexit 1\n")
    broken.chmod(0o755)
    monkeypatch.setenv("CC", str(broken))
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    with pytest.warns(RuntimeWarning, match="unsupported option -O2.*VM"):
        f = BufferedFunction(small_function(), "jit")
    assert f.mode == "vm" and "exit 1" in f.fallback_reason
    f.inputs[0][:] = [0.1, 0.2, 0.3]
    f()
    assert np.allclose(f.outputs[0], 2 * np.sin([0.1, 0.2, 0.3]) + 0.14)
    assert os.environ["CC"] == str(broken)
