"""Adapter for DAQP's own Python API (dual active-set, dense): the fastest path for these QPs.

One call with the QP as it is: simple bounds first, then [A_eq; A_in] with two-sided bounds;
equality rows and fixed variables are marked immutable (sense 5), infinite sides become +-1e30.
"""

from __future__ import annotations

import time
from ctypes import c_int

import daqp
import numpy as np

from .base import QPData, Solution, SolverAdapter

DAQP_INF = 1e30
EQUALITY = 5


class DaqpAdapter(SolverAdapter):
    name = "daqp"

    def __init__(self) -> None:
        self._shape = None

    def _allocate(self, n: int, me: int, mi: int) -> None:
        self._shape = (n, me, mi)
        self.A = np.zeros((me + mi, n))
        self.bu = np.zeros(n + me + mi)
        self.bl = np.zeros(n + me + mi)
        self.sense = np.zeros(n + me + mi, dtype=c_int)
        self.sense[n : n + me] = EQUALITY
        self._fixed = np.zeros(n, dtype=bool)

    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution:
        n, me, mi = qp.n, qp.b_eq.size, qp.l_in.size
        if self._shape != (n, me, mi):
            self._allocate(n, me, mi)
        A, bu, bl = self.A, self.bu, self.bl
        A[:me] = qp.A_eq
        A[me:] = qp.A_in
        bu[:n], bl[:n] = qp.ubz, qp.lbz
        bu[n : n + me] = bl[n : n + me] = qp.b_eq
        bu[n + me :], bl[n + me :] = qp.u_in, qp.l_in
        np.clip(bu, -DAQP_INF, DAQP_INF, out=bu)
        np.clip(bl, -DAQP_INF, DAQP_INF, out=bl)
        np.equal(qp.lbz, qp.ubz, out=self._fixed)
        self.sense[:n] = self._fixed
        self.sense[:n] *= EQUALITY
        t0 = time.perf_counter()
        try:
            x, _, flag, info = daqp.solve(qp.H, qp.g, A, bu, bl, self.sense)
        except Exception as exc:
            return Solution(None, f"error: {exc}", False, time.perf_counter() - t0, solver=self.name)
        elapsed = time.perf_counter() - t0
        ok = flag > 0 and bool(np.all(np.isfinite(x)))
        return Solution(
            np.asarray(x) if ok else None,
            "optimal" if ok else f"exitflag {flag}",
            ok,
            float(info.get("solve_time", elapsed) + info.get("setup_time", 0.0)),
            iterations=int(info.get("iterations", -1)),
            primal_residual=qp.primal_residual(x) if ok else float("inf"),
            solver=self.name,
        )
