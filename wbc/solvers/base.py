"""The shapes every solver adapter shares: :class:`QPData` in, :class:`Solution` out, and the
adapters' common tail (timing, errors, finiteness, residual) written once in :meth:`SolverAdapter.solve`."""

from __future__ import annotations

import time
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..quiet import quiet_if


@dataclass
class QPData:
    """min 1/2 z'Hz + g'z  s.t. A_eq z = b_eq, l_in <= A_in z <= u_in, lbz <= z <= ubz,
    and (A_soc z - b_soc) split in consecutive 3-D second-order cones (t, x): ||x|| <= t."""

    H: np.ndarray
    g: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    A_in: np.ndarray
    l_in: np.ndarray
    u_in: np.ndarray
    lbz: np.ndarray
    ubz: np.ndarray
    A_soc: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    b_soc: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n(self) -> int:
        return self.g.size

    @property
    def n_soc(self) -> int:
        return self.b_soc.size // 3

    def copy(self) -> "QPData":
        return QPData(*(np.array(getattr(self, k), copy=True) for k in self.__dataclass_fields__))

    def primal_residual(self, x: np.ndarray) -> float:
        """Largest violation of any constraint at x (inf norm), cones included."""
        r = max(0.0, float((self.lbz - x).max(initial=0.0)), float((x - self.ubz).max(initial=0.0)))
        if self.b_eq.size:
            r = max(r, float(np.abs(self.A_eq @ x - self.b_eq).max()))
        if self.l_in.size:
            a = self.A_in @ x
            r = max(r, float((self.l_in - a).max()), float((a - self.u_in).max()))
        if self.b_soc.size:
            s = (self.A_soc @ x - self.b_soc).reshape(-1, 3)
            r = max(r, float((np.sqrt(s[:, 1] ** 2 + s[:, 2] ** 2) - s[:, 0]).max()))
        return r

    def scale(self) -> float:
        """1 + the largest finite right-hand side or bound: the unit of the relative residual."""
        m = 0.0
        for a in (self.b_eq, self.l_in, self.u_in, self.lbz, self.ubz, self.b_soc):
            if a.size:
                b = np.abs(a)
                m = max(m, float(b.max(where=b < np.inf, initial=0.0)))
        return 1.0 + m

    def relative_residual(self, x: np.ndarray) -> float:
        """:meth:`primal_residual` divided by :meth:`scale`."""
        return self.primal_residual(x) / self.scale()

    def objective(self, x: np.ndarray) -> float:
        return float(0.5 * x @ self.H @ x + self.g @ x)


@dataclass
class Solution:
    """What every adapter returns. ``duals`` are the backend's multipliers when it reports them
    (bounds first, then the rows, in the backend's own sign convention)."""

    x: np.ndarray | None
    status: str
    success: bool
    solve_time_s: float
    iterations: int = -1
    primal_residual: float = float("nan")
    solver: str = ""
    duals: np.ndarray | None = None
    relaxed_x: np.ndarray | None = None
    """The point a solver returned for a QP it did not solve within the tolerance, when it returns
    one (an augmented-Lagrangian compromise on an infeasible QP); ``x`` is then None."""


@dataclass
class RawResult:
    """What a backend's :meth:`SolverAdapter._solve` reports; the adapter base turns it into a Solution."""

    x: np.ndarray | None
    ok: bool
    status: str
    solve_time_s: float | None = None
    iterations: int = -1
    duals: np.ndarray | None = None
    relaxed: bool = False
    """Not solved, but ``x`` is the solver's compromise point (kept as :attr:`Solution.relaxed_x`)."""


class SolverAdapter(ABC):
    """One backend family. :meth:`solve` never raises on a failed solve: it reports it in the Solution.

    Capabilities are class attributes: ``supports_soc`` (second-order cones), ``supports_warm_start``
    (the previous solution is used), ``noisy`` (prints from C: silenced around the call).
    """

    name: str = ""
    supports_soc: bool = False
    supports_warm_start: bool = False
    noisy: bool = False

    @abstractmethod
    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult: ...

    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution:
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with quiet_if(self.noisy):
                    raw = self._solve(qp, x0 if self.supports_warm_start else None)
        except Exception as exc:  # a backend error is a failed solve, never a crash
            return Solution(None, f"error: {type(exc).__name__}: {exc}", False, time.perf_counter() - t0, solver=self.name)
        elapsed = time.perf_counter() - t0
        x = None if raw.x is None else np.asarray(raw.x, dtype=float)
        ok = raw.ok and x is not None and bool(np.all(np.isfinite(x)))
        if ok:
            status = raw.status or "optimal"
        elif raw.ok:
            status = "no finite solution"
        else:
            status = raw.status or "failed"
        return Solution(
            x if ok else None,
            status,
            ok,
            float(raw.solve_time_s) if raw.solve_time_s else elapsed,
            iterations=raw.iterations,
            primal_residual=qp.primal_residual(x) if ok else float("inf"),
            solver=self.name,
            duals=raw.duals if ok else None,
            relaxed_x=x if raw.relaxed and x is not None and bool(np.all(np.isfinite(x))) else None,
        )
