"""Adapters for ALGLIB's dense QP solvers (``xalglib``, the free edition: GPLv3, an optional extra).

The paper's controller solved its QP with ALGLIB's dense augmented-Lagrangian solver (paper IV);
these names put it, and ALGLIB's other QP algorithms that take general linear constraints, beside
the other backends:

- ``alglib:denseaul``: dense AUL (``minqpsetalgodenseaul``). An augmented-Lagrangian method with a
  finite penalty does not fail on an infeasible QP: it returns a point that trades the violated rows
  against the cost. ALGLIB then still reports success; this adapter checks the point's violation
  of every row and bound and reports such a solve as ``infeasible (violation ...)``: unsolved, with
  the point kept as ``Solution.relaxed_x`` (``controller.on_failure = "apply"`` applies it, as the
  paper's controller did, and the tick still counts as a QP failure);
- ``alglib:denseipm``: dense interior point (``minqpsetalgodenseipm``);
- ``alglib:bleic``: the active-set BLEIC solver (``minqpsetalgobleic``).

ALGLIB's QuickQP takes bounds only (no general rows; it answers -5 "inappropriate solver" on these
QPs), so it is not offered. Settings (:data:`AUL_RHO`, :data:`AUL_OUTER_ITERATIONS`, the tolerances
from the profile) are stated below with where they come from.

The QP goes in as dense row-major matrices: H (upper triangle), g, the bounds, and [A_eq; A_in]
with two-sided row bounds (equal sides on the equality rows; rows free on both sides left out). The variables are scaled by the
Hessian's diagonal (``minqpsetscaleautodiag``), which ALGLIB's dense solvers are written for. The
package's list-of-lists interface converts element by element in Python (about 5 ms for these
QPs); the adapter hands ALGLIB the NumPy buffers through the same C entry points instead, and
falls back to the list interface when those entry points are not there.
"""

from __future__ import annotations

import ctypes

import numpy as np

from .base import QPData, RawResult, SolverAdapter
from .rows import stacked
from .settings import CLOSED_LOOP, profile

from xalglib import xalglib as _xa  # noqa: E402  (the optional extra: a missing package removes this family)

ALGORITHMS = ("denseaul", "denseipm", "bleic")
"""ALGLIB's QP algorithms offered as ``alglib:<name>``."""
AUL_RHO = 1.0e4
"""The AUL's penalty. ALGLIB's manual asks for at least 10 max(S' diag(H) S) with S the variable
scale; with the Hessian-diagonal scale used here that bound is 10. These QPs need far more: with
1000 the AUL left feasible QPs of the paper grid (DAQP and Clarabel solve them to 1e-13) violated
by up to 98 (their scale ~1200) in its 10 outer iterations, in the floating-base (9) and object
(11) equality rows; with 1e4 it solves them within 1e-6 (results/README.md, paper_controller)."""
AUL_OUTER_ITERATIONS = 10
"""The AUL's outer (multiplier) iterations: ALGLIB's automatic choice (what 0 selects) written out."""
DT_REAL, OWN_CALLER = 3, 1


def _direct_entry_points() -> bool:
    """Whether the package exposes the C entry points and descriptors this adapter passes buffers through."""
    names = ("_lib_alglib", "x_matrix", "x_vector", "x_multiptr")
    lib = getattr(_xa, "_lib_alglib", None)
    return all(hasattr(_xa, n) for n in names) and all(
        hasattr(lib, f"alglib_xv2_{f}") for f in ("minqpsetquadraticterm", "minqpsetlinearterm", "minqpsetbc", "minqpsetlc2dense"))


class _Buffers:
    """ALGLIB matrix and vector descriptors over preallocated NumPy arrays (row-major), for one QP size."""

    def __init__(self, n: int, m: int) -> None:
        self.H = np.zeros((n, n))
        self.A = np.zeros((max(m, 1), n))
        self.g, self.lb, self.ub = np.zeros(n), np.zeros(n), np.zeros(n)
        self.al, self.au = np.zeros(max(m, 1)), np.zeros(max(m, 1))
        self.m = m
        self.xH, self.xA = self._matrix(self.H), self._matrix(self.A)
        self.xg, self.xlb, self.xub, self.xal, self.xau = (self._vector(v) for v in (self.g, self.lb, self.ub, self.al, self.au))

    @staticmethod
    def _matrix(a: np.ndarray):
        x = _xa.x_matrix()
        x.rows, x.cols, x.stride, x.datatype, x.owner, x.last_action = a.shape[0], a.shape[1], a.shape[1], DT_REAL, OWN_CALLER, 0
        x.ptr.p_ptr = a.ctypes.data
        return x

    @staticmethod
    def _vector(v: np.ndarray):
        x = _xa.x_vector()
        x.cnt, x.datatype, x.owner, x.last_action = v.size, DT_REAL, OWN_CALLER, 0
        x.ptr.p_ptr = v.ctypes.data
        return x


def _call(name: str, *args) -> None:
    err = ctypes.c_char_p(0)
    ret = getattr(_xa._lib_alglib, f"alglib_xv2_{name}")(ctypes.byref(err), *(ctypes.byref(a) for a in args), 0)
    if ret != 0:
        raise RuntimeError(f"ALGLIB {name}: {(err.value or b'error').decode(errors='replace')}")


class AlglibAdapter(SolverAdapter):
    """One of :data:`ALGORITHMS`; ``settings`` is a profile of :mod:`wbc.solvers.settings`."""

    def __init__(self, algorithm: str = "denseaul", settings: str = CLOSED_LOOP) -> None:
        if algorithm not in ALGORITHMS:
            raise ValueError(f"ALGLIB QP algorithm {algorithm!r} is not one of {ALGORITHMS}")
        self.algorithm = algorithm
        self.name = f"alglib:{algorithm}"
        prof = profile(settings)
        self.tol = prof.primal if prof.primal is not None else 0.0  # 0: ALGLIB's automatic choice
        self.max_iter = prof.max_iter
        self.direct = _direct_entry_points()
        self._n: int | None = None
        self._state = None
        self._buf: _Buffers | None = None

    def describe(self) -> dict:
        """The settings this adapter passes to ALGLIB (recorded beside the profile)."""
        out = {"algorithm": self.algorithm, "eps": self.tol}
        if self.algorithm == "denseaul":
            out.update(rho=AUL_RHO, outer_iterations=AUL_OUTER_ITERATIONS)
        return out

    def _new_state(self, n: int):
        s = _xa.minqpcreate(n)
        if self.algorithm == "denseaul":
            _xa.minqpsetalgodenseaul(s, self.tol, AUL_RHO, AUL_OUTER_ITERATIONS)
        elif self.algorithm == "denseipm":
            _xa.minqpsetalgodenseipm(s, self.tol)
        else:
            _xa.minqpsetalgobleic(s, 0.0, 0.0, self.tol, self.max_iter)
        return s

    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult:
        n = qp.n
        A, lo, hi = stacked(qp)
        live = np.isfinite(lo) | np.isfinite(hi)  # a row free on both sides constrains nothing (the IPM refuses it)
        if not live.all():
            A, lo, hi = A[live], lo[live], hi[live]
        m = A.shape[0]
        if self._n != n:
            self._state, self._n, self._buf = self._new_state(n), n, None
        s = self._state
        if self.direct:
            b = self._buf
            if b is None or b.m != m:
                b = self._buf = _Buffers(n, m)
            b.H[:] = qp.H
            b.g[:], b.lb[:], b.ub[:] = qp.g, qp.lbz, qp.ubz
            upper = ctypes.c_uint64(1)
            _call("minqpsetquadraticterm", s.ptr, b.xH, upper)
            _call("minqpsetlinearterm", s.ptr, b.xg)
            _call("minqpsetbc", s.ptr, b.xlb, b.xub)
            if m:
                b.A[:m], b.al[:m], b.au[:m] = A, lo, hi
                _call("minqpsetlc2dense", s.ptr, b.xA, b.xal, b.xau, _xa.x_int(val=m))
        else:
            _xa.minqpsetquadraticterm(s, qp.H.tolist(), True)
            _xa.minqpsetlinearterm(s, qp.g.tolist())
            _xa.minqpsetbc(s, qp.lbz.tolist(), qp.ubz.tolist())
            if m:
                _xa.minqpsetlc2dense(s, A.tolist(), lo.tolist(), hi.tolist(), m)
        _xa.minqpsetscaleautodiag(s)
        _xa.minqpoptimize(s)
        x, rep = _xa.minqpresults(s)
        x = np.asarray(x, float)
        code = int(rep.terminationtype)
        iterations = max(int(rep.inneriterationscount), int(rep.outeriterationscount))
        if code <= 0 or x.size != n:
            return RawResult(None, False, f"alglib termination {code}", iterations=iterations)
        violation = qp.primal_residual(x)
        if violation > max(self.tol, 1e-9) * 10.0 * qp.scale():
            return RawResult(x, False, f"infeasible (violation {violation:.3g}; alglib termination {code})",
                             iterations=iterations, relaxed=True)
        return RawResult(x, True, "optimal", iterations=iterations,
                         duals=np.concatenate([rep.lagbc, rep.laglc]) if rep.lagbc else None)
