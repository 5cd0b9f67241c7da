"""Adapter for Clarabel's own API: QPs and second-order cones (the exact friction cone)."""

from __future__ import annotations

import time

import clarabel
import numpy as np
import scipy.sparse as sp

from .base import QPData, Solution, SolverAdapter


class ClarabelAdapter(SolverAdapter):
    """A z + s = b with s in {0}^me x R+^mi x SOC(3)^nc.

    Equalities and fixed bounds (lb = ub) go in the zero cone; finite inequality sides and bounds in
    the nonnegative cone; each (t, x) of A_soc z - b_soc in a 3-D second-order cone.
    """

    name = "clarabel"
    supports_soc = True
    supports_warm_start = False

    def __init__(self) -> None:
        self.settings = clarabel.DefaultSettings()
        self.settings.verbose = False
        # tight targets: on these QPs Clarabel then ends "AlmostSolved" with residuals ~1e-16,
        # where its default targets leave 1e-3 violations
        self.settings.tol_gap_abs = self.settings.tol_gap_rel = self.settings.tol_feas = 1e-10
        self.settings.time_limit = 0.1  # s: 100 control periods; a regular solve takes ~1-3 ms

    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution:
        n = qp.n
        I = np.eye(n)
        fixed = np.isfinite(qp.lbz) & (qp.lbz == qp.ubz)
        up, lo = np.isfinite(qp.u_in), np.isfinite(qp.l_in)
        bu, bl = np.isfinite(qp.ubz) & ~fixed, np.isfinite(qp.lbz) & ~fixed
        A_zero = np.vstack([qp.A_eq, I[fixed]])
        b_zero = np.concatenate([qp.b_eq, qp.lbz[fixed]])
        A_nn = np.vstack([qp.A_in[up], -qp.A_in[lo], I[bu], -I[bl]])
        b_nn = np.concatenate([qp.u_in[up], -qp.l_in[lo], qp.ubz[bu], -qp.lbz[bl]])
        A = np.vstack([A_zero, A_nn, -qp.A_soc]) if qp.b_soc.size else np.vstack([A_zero, A_nn])
        b = np.concatenate([b_zero, b_nn, -qp.b_soc]) if qp.b_soc.size else np.concatenate([b_zero, b_nn])
        cones = [clarabel.ZeroConeT(b_zero.size), clarabel.NonnegativeConeT(b_nn.size)]
        cones += [clarabel.SecondOrderConeT(3)] * qp.n_soc
        t0 = time.perf_counter()
        try:
            solver = clarabel.DefaultSolver(sp.triu(sp.csc_matrix(qp.H)).tocsc(), qp.g, sp.csc_matrix(A), b, cones, self.settings)
            res = solver.solve()
        except Exception as exc:
            return Solution(None, f"error: {exc}", False, time.perf_counter() - t0, solver=self.name)
        elapsed = time.perf_counter() - t0
        status = str(res.status)
        x = np.asarray(res.x)
        # "AlmostSolved" (reduced accuracy) is returned as a solution; callers check its residual
        ok = status in ("Solved", "AlmostSolved") and bool(np.all(np.isfinite(x)))
        x = x if ok else None
        return Solution(
            x,
            ("optimal" if status == "Solved" else "almost_solved") if ok else status,
            ok,
            float(res.solve_time or elapsed),
            iterations=int(res.iterations),
            primal_residual=qp.primal_residual(x) if ok else float("inf"),
            dual_residual=float(getattr(res, "r_dual", float("nan"))),
            solver=self.name,
        )
