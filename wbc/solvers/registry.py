"""Which solver names are usable here, what each supports, and the factory ``make_solver``.

Names: every installed qpsolvers backend by its own name (``daqp``, ``piqp``, ``proxqp``, ``osqp``,
``quadprog``, ``highs``, ...; ``daqp`` and ``clarabel`` go through their own APIs: DAQP's is the
fastest path, Clarabel's takes second-order cones), and CasADi conic plugins as ``casadi:<plugin>``. A name is usable when its package imports
and it solves a tiny QP; the check runs once per process.
"""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np

from robots.errors import UnknownNameError, WaiterError

from ..quiet import quiet_c_stdout
from .base import QPData, SolverAdapter
from .casadi_conic import CANDIDATES as CASADI_PLUGINS
from .casadi_conic import CasadiConicAdapter
from .clarabel_conic import ClarabelAdapter
from .daqp_direct import DaqpAdapter
from .qpsolvers_backend import QpsolversAdapter

SOC_SOLVERS = ("clarabel",)


def _factory(name: str) -> SolverAdapter:
    if name == "clarabel":
        return ClarabelAdapter()
    if name == "daqp":
        return DaqpAdapter()
    if name.startswith("casadi:"):
        return CasadiConicAdapter(name.split(":", 1)[1])
    return QpsolversAdapter(name)


def _tiny_qp() -> QPData:
    H = np.diag([2.0, 1.0, 1.0])
    return QPData(
        H=H, g=np.array([-1.0, 0.0, 1.0]), A_eq=np.array([[1.0, 1.0, 0.0]]), b_eq=np.array([1.0]),
        A_in=np.array([[0.0, 1.0, 1.0]]), l_in=np.array([-np.inf]), u_in=np.array([2.0]),
        lbz=np.array([0.0, 0.0, -np.inf]), ubz=np.array([np.inf, np.inf, 0.0]),
    )


def _candidates() -> list[str]:
    names = []
    try:
        import qpsolvers

        names += [s for s in sorted(qpsolvers.available_solvers) if s != "clarabel"]
    except ImportError:  # pragma: no cover - qpsolvers is a dependency
        pass
    try:
        import clarabel  # noqa: F401

        names.append("clarabel")
    except ImportError:  # pragma: no cover
        pass
    try:
        import casadi as ca

        names += [f"casadi:{p}" for p in CASADI_PLUGINS if ca.has_conic(p)]
    except ImportError:  # pragma: no cover
        pass
    return names


@lru_cache(maxsize=1)
def usable_solvers() -> tuple[str, ...]:
    """Solver names that import and solve a tiny QP correctly on this machine."""
    qp = _tiny_qp()
    expected = np.array([2.0 / 3.0, 1.0 / 3.0, -1.0])
    ok = []
    for name in _candidates():
        try:
            with quiet_c_stdout(), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sol = _factory(name).solve(qp)
        except Exception:
            continue
        if sol.success and np.allclose(sol.x, expected, atol=1e-4):
            ok.append(name)
    return tuple(ok)


def make_solver(name: str, *, soc: bool = False) -> SolverAdapter:
    """The adapter for ``name``; a clear error if unknown, unusable, or without SOC when needed."""
    require_solver(name, soc=soc)
    return _factory(name)


def require_solver(name: str, *, soc: bool = False, key: str = "controller.solver") -> None:
    """Raise a clear error unless ``name`` is usable here (and handles SOC cones when ``soc``)."""
    usable = usable_solvers()
    if name not in usable:
        raise UnknownNameError(key, name, usable)
    if soc and name not in SOC_SOLVERS:
        raise WaiterError(
            f"controller.solver = {name!r} cannot handle controller.cone = 'exact' (second-order cones); "
            f"use one of: {', '.join(repr(s) for s in SOC_SOLVERS if s in usable)}"
        )
