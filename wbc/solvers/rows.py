"""Row conversions between :class:`~wbc.solvers.base.QPData` and the forms backends take, in one place.

- :func:`one_sided`: two-sided rows l <= A z <= u as G z <= h (finite sides only);
- :func:`equalities_first`: rows with equal sides (a stance foot's rows, an equality of the tick)
  moved to the equality rows, so that no backend sees them as two opposite inequalities;
- :func:`fixed_as_equalities`: variables with lbz = ubz as equality rows (two opposite bounds on one
  variable are degenerate for several active-set back ends), their bounds freed;
- :func:`stacked`: [A_eq; A_in] with lower and upper row bounds (lb = ub on the equalities);
- :func:`clip_infinite`: infinite sides as a solver's large number.
"""

from __future__ import annotations

import numpy as np

from .base import QPData


def one_sided(A: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(G, h) with G z <= h equivalent to lo <= A z <= hi; infinite sides are dropped."""
    up, down = np.isfinite(hi), np.isfinite(lo)
    return np.vstack([A[up], -A[down]]), np.concatenate([hi[up], -lo[down]])


def equalities_first(qp: QPData) -> QPData:
    """The same QP with every two-sided row whose sides are equal moved to the equality rows."""
    eq = np.isfinite(qp.l_in) & (qp.l_in == qp.u_in)
    if not eq.any():
        return qp
    return QPData(qp.H, qp.g, np.vstack([qp.A_eq, qp.A_in[eq]]), np.concatenate([qp.b_eq, qp.l_in[eq]]),
                  qp.A_in[~eq], qp.l_in[~eq], qp.u_in[~eq], qp.lbz, qp.ubz, qp.A_soc, qp.b_soc)


def fixed_as_equalities(qp: QPData) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, b, lb, ub): the equality rows with one row per fixed variable appended, and bounds without them."""
    fixed = qp.lbz == qp.ubz
    A = np.vstack([qp.A_eq, np.eye(qp.n)[fixed]])
    b = np.concatenate([qp.b_eq, qp.lbz[fixed]])
    return A, b, np.where(fixed, -np.inf, qp.lbz), np.where(fixed, np.inf, qp.ubz)


def stacked(qp: QPData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """([A_eq; A_in], lower, upper): every row two-sided, the equalities with equal sides."""
    return (np.vstack([qp.A_eq, qp.A_in]), np.concatenate([qp.b_eq, qp.l_in]), np.concatenate([qp.b_eq, qp.u_in]))


def clip_infinite(b: np.ndarray, big: float) -> np.ndarray:
    """``b`` with +-inf replaced by +-big (in place when it is a float array)."""
    return np.clip(b, -big, big, out=b)
