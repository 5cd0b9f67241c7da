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

PLUGIN_OPTIONS = {
    "qpoases": {"printLevel": "none", "sparse": False, "schur": False, "hessian_type": "posdef", "error_on_fail": False},
    "daqp": {"error_on_fail": False},
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "polish": True, "max_iter": 20000}, "error_on_fail": False},
    "proxqp": {"proxqp": {"eps_abs": 1e-8}, "error_on_fail": False},
    "piqp": {"piqp": {"verbose": False}, "error_on_fail": False},
    "highs": {"highs": {"output_flag": False, "time_limit": 0.1, "qp_iteration_limit": 20000}, "error_on_fail": False},
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
}
# CasADi 3.8.2's piqp plugin stops at its iteration limit on this project's whole-body QPs (qpsolvers'
# piqp solves the same QPs), so it is not offered.
BROKEN = {"piqp"}
CANDIDATES = tuple(p for p in PLUGIN_OPTIONS if p not in BROKEN)
WARM_STARTED = {"qpoases", "osqp", "proxqp", "qrqp"}
NOISY = {"qpoases", "highs"}  # print banners from C
CLIPPED = {"qpoases", "daqp", "qrqp"}  # take infinity as 1e20 / 1e30, not inf
INFINITY = 1e20


class CasadiConicAdapter(SolverAdapter):
    """Stacks [A_eq; A_in] with lba/uba; bounds go in lbx/ubx."""

    def __init__(self, plugin: str) -> None:
        self.name = f"casadi:{plugin}"
        self.plugin = plugin
        self.supports_warm_start = plugin in WARM_STARTED
        self.noisy = plugin in NOISY
        self._shape = None

    def _build(self, n: int, m: int) -> None:
        self._shape = (n, m)
        opts = dict(PLUGIN_OPTIONS.get(self.plugin, {"error_on_fail": False}))
        with quiet_c_stdout():
            self.conic = ca.conic("wbc", self.plugin, {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(m, n)}, opts)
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
