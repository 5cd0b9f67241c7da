"""The shapes every solver adapter shares: :class:`QPData` in, :class:`Solution` out."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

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
    """What every adapter returns."""

    x: np.ndarray | None
    status: str
    success: bool
    solve_time_s: float
    iterations: int = -1
    primal_residual: float = float("nan")
    dual_residual: float = float("nan")
    solver: str = ""


class SolverAdapter(ABC):
    """One backend family. ``solve`` never raises on a failed solve: it reports it in the Solution."""

    name: str = ""
    supports_soc: bool = False
    supports_warm_start: bool = False
    fixed_size: bool = False
    """True when the adapter is built for one QP size (it then gets the QP with every variable)."""

    @abstractmethod
    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution: ...

