"""Adapter for CasADi's conic plugins (``casadi:qpoases``, ``casadi:daqp``, ``casadi:osqp``, ...).

The conic function is created once for the QP's (dense) sparsity and evaluated through
``Function.buffer()`` into preallocated arrays; the previous primal and dual solutions warm start it.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..quiet import quiet_c_stdout, quiet_if
from .base import QPData, Solution, SolverAdapter

PLUGIN_OPTIONS = {
    "qpoases": {"printLevel": "none", "sparse": False, "schur": False, "hessian_type": "posdef", "error_on_fail": False},
    "daqp": {"error_on_fail": False},
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "polish": True, "max_iter": 20000}, "error_on_fail": False},
    "proxqp": {"proxqp": {"eps_abs": 1e-8}, "error_on_fail": False},
    "piqp": {"piqp": {"verbose": False}, "error_on_fail": False},
    "highs": {"highs": {"output_flag": False, "time_limit": 0.1, "qp_iteration_limit": 20000}, "error_on_fail": False},
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
}
# CasADi 3.8.2's piqp plugin stops at its iteration limit on this project's whole-body QPs (fixed
# bounds and free slacks; qpsolvers' piqp solves the same QPs), so it is not offered.
BROKEN = {"piqp"}
CANDIDATES = tuple(p for p in PLUGIN_OPTIONS if p not in BROKEN)
WARM_STARTED = {"qpoases", "osqp", "proxqp", "qrqp"}
NOISY = {"qpoases", "highs"}  # print banners from C


class CasadiConicAdapter(SolverAdapter):
    """Stacks [A_eq; A_in] with lba/uba; bounds go in lbx/ubx. The conic is built for one dense
    sparsity, so this adapter gets the full QP (no fixed-variable presolve)."""

    fixed_size = True

    def __init__(self, plugin: str) -> None:
        self.name = f"casadi:{plugin}"
        self.plugin = plugin
        self.supports_warm_start = plugin in WARM_STARTED
        self._n = None

    def _build(self, n: int, m: int) -> None:
        self._n, self._m = n, m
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

    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution:
        n, me, mi = qp.n, qp.b_eq.size, qp.l_in.size
        if self._n != n or self._m != me + mi:
            self._build(n, me + mi)
        self._h[:] = qp.H.T
        self._a[:, :me] = qp.A_eq.T
        self._a[:, me:] = qp.A_in.T
        self._in["g"][:] = qp.g
        self._in["lba"][:me] = qp.b_eq
        self._in["uba"][:me] = qp.b_eq
        self._in["lba"][me:] = qp.l_in
        self._in["uba"][me:] = qp.u_in
        self._in["lbx"][:] = qp.lbz
        self._in["ubx"][:] = qp.ubz
        if self.plugin in ("qpoases", "daqp", "qrqp"):
            for k in ("lba", "uba", "lbx", "ubx"):
                np.clip(self._in[k], -1e20, 1e20, out=self._in[k])
        if self.supports_warm_start and x0 is not None:
            self._in["x0"][:] = x0
            self._in["lam_x0"][:] = self._out["lam_x"]
            self._in["lam_a0"][:] = self._out["lam_a"]
        t0 = time.perf_counter()
        try:
            with quiet_if(self.plugin in NOISY):
                self._trigger()
        except Exception as exc:
            return Solution(None, f"error: {exc}", False, time.perf_counter() - t0, solver=self.name)
        elapsed = time.perf_counter() - t0
        stats = self._buf.stats()
        x = self._out["x"].copy()
        ok = bool(stats.get("success", False)) and bool(np.all(np.isfinite(x)))
        status = str(stats.get("return_status", "unknown"))
        return Solution(
            x if ok else None,
            "optimal" if ok else status,
            ok,
            float(stats.get("t_proc_total", elapsed) or elapsed),
            iterations=int(stats.get("iter_count", -1)) if isinstance(stats.get("iter_count", -1), (int, float)) else -1,
            primal_residual=qp.primal_residual(x) if ok else float("inf"),
            solver=self.name,
        )

