"""Adapter for CasADi's conic plugins (``casadi:qpoases``, ``casadi:daqp``, ``casadi:osqp``, ...).

The conic function is created once for the QP's (dense) sparsity and evaluated through
``Function.buffer()`` into preallocated arrays; the previous primal and dual solutions warm start it.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..quiet import quiet_c_stdout
from .base import QPData, RawResult, SolverAdapter
from .rows import clip_infinite, stacked
from .settings import CLOSED_LOOP, backend_options

PLUGIN_OPTIONS = {
    # options beside the settings profile: quiet, dense, OSQP's polishing
    "qpoases": {"printLevel": "none", "sparse": False, "schur": False, "hessian_type": "posdef"},
    "daqp": {"daqp": {}},
    "osqp": {"osqp": {"verbose": False, "polish": True}},
    "proxqp": {"proxqp": {}},
    "piqp": {"piqp": {"verbose": False}},
    "highs": {"highs": {"output_flag": False}},
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False},
}
UNSUPPORTED = {"daqp": {"time_limit"}, "osqp": {"time_limit"}}
"""Profile options CasADi 3.8's interfaces to these backends do not pass on (they reject them)."""
# CasADi 3.8.2's piqp plugin stops at its iteration limit on this project's whole-body QPs (qpsolvers'
# piqp solves the same QPs), so it is not offered.
BROKEN = {"piqp"}
CANDIDATES = tuple(p for p in PLUGIN_OPTIONS if p not in BROKEN)
WARM_STARTED = {"qpoases", "osqp", "proxqp", "qrqp"}
NOISY = {"qpoases", "highs"}  # print banners from C
CLIPPED = {"qpoases", "daqp", "qrqp"}  # take infinity as 1e20 / 1e30, not inf
INFINITY = 1e20


def conic_options(plugin: str, settings: str = CLOSED_LOOP) -> dict:
    """The options of CasADi's conic ``plugin`` for settings profile ``settings``: the profile's
    tolerances (in a dictionary under the plugin's name where the plugin takes its backend's own
    options), quiet, and no exception on failure (the status is read instead)."""
    opts = {k: dict(v) if isinstance(v, dict) else v for k, v in PLUGIN_OPTIONS.get(plugin, {}).items()}
    tolerances = {k: v for k, v in backend_options(plugin, settings).items() if k not in UNSUPPORTED.get(plugin, ())}
    if isinstance(opts.get(plugin), dict):
        opts[plugin].update(tolerances)
    else:
        opts.update(tolerances)
    opts["error_on_fail"] = False
    return opts


class CasadiConicAdapter(SolverAdapter):
    """Stacks [A_eq; A_in] with lba/uba; bounds go in lbx/ubx."""

    def __init__(self, plugin: str, settings: str = CLOSED_LOOP) -> None:
        self.name = f"casadi:{plugin}"
        self.plugin = plugin
        self.supports_warm_start = plugin in WARM_STARTED
        self.noisy = plugin in NOISY
        self.options = conic_options(plugin, settings)
        self._shape = None

    def _build(self, n: int, m: int) -> None:
        self._shape = (n, m)
        with quiet_c_stdout():
            self.conic = ca.conic("wbc", self.plugin, {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(m, n)},
                                  self.options)
        names = [self.conic.name_in(i) for i in range(self.conic.n_in())]
        self._in = {nm: np.zeros(self.conic.nnz_in(i)) for i, nm in enumerate(names)}
        self._out = {self.conic.name_out(i): np.zeros(self.conic.nnz_out(i)) for i in range(self.conic.n_out())}
        self._buf, self._trigger = self.conic.buffer()
        for i, nm in enumerate(names):
            self._buf.set_arg(i, memoryview(self._in[nm]))
        for i in range(self.conic.n_out()):
            self._buf.set_res(i, memoryview(self._out[self.conic.name_out(i)]))
        self._h = self._in["h"].reshape(n, n)  # column-major of a symmetric matrix: same values
        self._a = self._in["a"].reshape(n, m)  # column-major (m x n) stored as its transpose

    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult:
        A, lo, hi = stacked(qp)
        n, m = qp.n, A.shape[0]
        if self._shape != (n, m):
            self._build(n, m)
        self._h[:] = qp.H.T
        self._a[:] = A.T
        self._in["g"][:] = qp.g
        self._in["lba"][:], self._in["uba"][:] = lo, hi
        self._in["lbx"][:], self._in["ubx"][:] = qp.lbz, qp.ubz
        if self.plugin in CLIPPED:
            for k in ("lba", "uba", "lbx", "ubx"):
                clip_infinite(self._in[k], INFINITY)
        if x0 is not None:
            self._in["x0"][:] = x0
            self._in["lam_x0"][:] = self._out["lam_x"]
            self._in["lam_a0"][:] = self._out["lam_a"]
        self._trigger()
        stats = self._buf.stats()
        it = stats.get("iter_count", -1)
        ok = bool(stats.get("success", False))
        return RawResult(self._out["x"].copy(), ok, "optimal" if ok else str(stats.get("return_status", "unknown")),
                         float(stats.get("t_proc_total", 0.0) or 0.0) or None, int(it) if isinstance(it, (int, float)) else -1,
                         np.concatenate([self._out["lam_x"], self._out["lam_a"]]))
