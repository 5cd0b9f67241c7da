"""Adapter for DAQP's own Python API (dual active-set, dense): the fastest path for these QPs.

One call with the QP as it is: simple bounds first, then [A_eq; A_in] with two-sided bounds;
equality rows and fixed variables are marked immutable (sense 5), infinite sides become +-1e30.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import numpy as np

from .base import QPData, RawResult, SolverAdapter
from .rows import clip_infinite
from .settings import CLOSED_LOOP, backend_options

DAQP_INF = 1e30
EQUALITY = 5


class DaqpAdapter(SolverAdapter):
    name = "daqp"

    def __init__(self, settings: str = CLOSED_LOOP) -> None:
        self._shape = None
        self.options = backend_options("daqp", settings)

    def _allocate(self, n: int, me: int, mi: int) -> None:
        self._shape = (n, me, mi)
        self.A = np.zeros((me + mi, n))
        self.bu = np.zeros(n + me + mi)
        self.bl = np.zeros(n + me + mi)
        self.sense = np.zeros(n + me + mi, dtype=c_int)

    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult:
        n, me, mi = qp.n, qp.b_eq.size, qp.l_in.size
        if self._shape != (n, me, mi):
            self._allocate(n, me, mi)
        A, bu, bl = self.A, self.bu, self.bl
        A[:me] = qp.A_eq
        A[me:] = qp.A_in
        bu[:n], bl[:n] = qp.ubz, qp.lbz
        bu[n : n + me] = bl[n : n + me] = qp.b_eq
        bu[n + me :], bl[n + me :] = qp.u_in, qp.l_in
        clip_infinite(bu, DAQP_INF)
        clip_infinite(bl, DAQP_INF)
        np.equal(bl, bu, out=self.sense, casting="unsafe")
        self.sense *= EQUALITY
        x, _, flag, info = daqp.solve(np.ascontiguousarray(qp.H), qp.g, A, bu, bl, self.sense, **self.options)
        return RawResult(x, flag > 0, "optimal" if flag > 0 else f"exitflag {flag}",
                         float(info.get("solve_time", 0.0) + info.get("setup_time", 0.0)) or None,
                         int(info.get("iterations", -1)), np.asarray(info["lam"]) if "lam" in info else None)
