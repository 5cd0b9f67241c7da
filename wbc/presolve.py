"""Substitution of the fixed variables of the whole-body QP before the solve.

One compiled QP serves every contact mode (the QP issue's fixed sparsity), so each tick some
variables are pinned by their bounds (lbz = ubz): the slacks gamma of the stance feet (10) and the
forces Lambda_gr of the swinging feet, 12 to 14 of the 86. An active-set solver carries them as
active bounds and pays for them in its factorisation (DAQP: about half its time on these QPs,
``python -m benchmarks.qp_reduction``). :class:`FixedVariables` removes them: with F the free
and X the fixed indices, z_X = lbz_X,

    min 1/2 z_F' H_FF z_F + (g_F + H_FX z_X)' z_F  s.t. the constraints' F columns, their
    right-hand sides shifted by the X columns times z_X,

the same optimum in z_F. The index sets depend only on the contact mode, so they are cached.
"""

from __future__ import annotations

import numpy as np

from .solvers.base import QPData


class FixedVariables:
    """Builds the QP without its fixed variables (:meth:`reduce`) and maps solutions back (:meth:`expand`)."""

    def __init__(self) -> None:
        self._key: bytes | None = None
        self._fixed = np.zeros(0, dtype=bool)
        self.free = np.zeros(0, dtype=int)
        self.fixed = np.zeros(0, dtype=int)
        self.z_fixed = np.zeros(0)

    def _index(self, qp: QPData) -> None:
        if self._fixed.size != qp.n:
            self._fixed = np.zeros(qp.n, dtype=bool)
        np.equal(qp.lbz, qp.ubz, out=self._fixed)
        key = self._fixed.tobytes()
        if key != self._key:
            self._key = key
            self.free = np.flatnonzero(~self._fixed)
            self.fixed = np.flatnonzero(self._fixed)

    def reduce(self, qp: QPData) -> QPData:
        """The QP in the free variables (new arrays; ``qp`` is not modified)."""
        self._index(qp)
        F, X = self.free, self.fixed
        self.z_fixed = z = qp.lbz[X]
        # column selections first: the compiled function's outputs are column-major (indexing as
        # below is several times faster than np.ix_ or np.take on them)
        H_F = qp.H[:, F]
        A_eq, A_in = qp.A_eq[:, F], qp.A_in[:, F]
        A_soc = qp.A_soc[:, F] if qp.b_soc.size else qp.A_soc
        g, b_eq, l_in, u_in, b_soc = qp.g[F], qp.b_eq, qp.l_in, qp.u_in, qp.b_soc
        if z.any():  # the usual fixed values are zeros: no shift
            g = g + qp.H[:, X][F] @ z
            b_eq = b_eq - qp.A_eq[:, X] @ z
            c = qp.A_in[:, X] @ z
            l_in, u_in = l_in - c, u_in - c
            if b_soc.size:
                b_soc = b_soc - qp.A_soc[:, X] @ z
        return QPData(H_F[F], g, A_eq, b_eq, A_in, l_in, u_in, qp.lbz[F], qp.ubz[F], A_soc, b_soc)

    def restrict(self, z: np.ndarray | None) -> np.ndarray | None:
        """The free part of a full vector (a warm start), or None."""
        return None if z is None or z.size != self._fixed.size else z[self.free]

    def expand(self, y: np.ndarray) -> np.ndarray:
        """The full decision vector of the free part ``y`` of the last reduced QP."""
        z = np.empty(self._fixed.size)
        z[self.free] = y
        z[self.fixed] = self.z_fixed
        return z
