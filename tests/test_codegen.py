"""The compiled (JIT) QP function equals CasADi's VM, and a second build comes from the disk cache."""

import numpy as np

from helpers import controller_at_start
from wbc.codegen import BufferedFunction, c_compiler
from wbc.config import ControllerConfig

import pytest


@pytest.mark.skipif(c_compiler() is None, reason="no C compiler on this machine")
def test_jit_matches_vm_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path))
    ctrl, scene, q, v, refs = controller_at_start(ControllerConfig(codegen="vm"))
    rng = np.random.default_rng(0)
    v = rng.normal(scale=0.1, size=v.size)
    ctrl.step(q, v, refs, ctrl.contact_state([False, True, True, False]))
    vm_out = [o.copy() for o in ctrl.compiled.outputs]
    jit = BufferedFunction(ctrl.function, "jit")
    assert not jit.cache_hit and jit.compile_time_s > 0
    jit.inputs[0][:] = ctrl.compiled.inputs[0]
    jit()
    for name, a, b in zip(jit.names_out, vm_out, jit.outputs):
        finite = np.isfinite(a)
        assert np.array_equal(finite, np.isfinite(b)), name
        assert np.allclose(a[finite], b[finite], rtol=1e-12, atol=1e-12), name
    again = BufferedFunction(ctrl.function, "jit")
    assert again.cache_hit
    assert list(tmp_path.glob("*.so"))
