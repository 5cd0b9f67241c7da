"""Adapter for Clarabel's own API: QPs and second-order cones (the exact friction cone)."""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp

from .base import QPData, RawResult, SolverAdapter
from .rows import equalities_first, fixed_as_equalities, one_sided
from .settings import CLOSED_LOOP, backend_options


class ClarabelAdapter(SolverAdapter):
    """A z + s = b with s in {0}^me x R+^mi x SOC(3)^nc.

    Equalities and fixed bounds (lb = ub) go in the zero cone; finite inequality sides and bounds in
    the nonnegative cone; each (t, x) of A_soc z - b_soc in a 3-D second-order cone.
    """

    name = "clarabel"
    supports_soc = True

    def __init__(self, settings: str = CLOSED_LOOP) -> None:
        self.settings = clarabel.DefaultSettings()
        self.settings.verbose = False
        for key, value in backend_options("clarabel", settings).items():
            setattr(self.settings, key, value)

    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult:
        qp = equalities_first(qp)
        A_zero, b_zero, lb, ub = fixed_as_equalities(qp)
        G_rows, h_rows = one_sided(qp.A_in, qp.l_in, qp.u_in)
        G_box, h_box = one_sided(np.eye(qp.n), lb, ub)
        A_nn, b_nn = np.vstack([G_rows, G_box]), np.concatenate([h_rows, h_box])
        blocks = [A_zero, A_nn] + ([-qp.A_soc] if qp.b_soc.size else [])
        rhs = [b_zero, b_nn] + ([-qp.b_soc] if qp.b_soc.size else [])
        cones = [clarabel.ZeroConeT(b_zero.size), clarabel.NonnegativeConeT(b_nn.size)]
        cones += [clarabel.SecondOrderConeT(3)] * qp.n_soc
        solver = clarabel.DefaultSolver(sp.triu(sp.csc_matrix(qp.H)).tocsc(), qp.g, sp.csc_matrix(np.vstack(blocks)),
                                        np.concatenate(rhs), cones, self.settings)
        res = solver.solve()
        status = str(res.status)
        # "AlmostSolved" (reduced accuracy) is returned as a solution; callers check its residual
        ok = status in ("Solved", "AlmostSolved")
        return RawResult(np.asarray(res.x), ok, ("optimal" if status == "Solved" else "almost_solved") if ok else status,
                         float(res.solve_time or 0.0) or None, int(res.iterations), np.asarray(res.z))
