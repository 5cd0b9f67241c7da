"""Which solver names are usable here, what each supports, and the factory ``make_solver``.

Names: every installed qpsolvers backend by its own name (``piqp``, ``proxqp``, ``osqp``,
``quadprog``, ``highs``, ...; ``daqp`` and ``clarabel`` go through their own APIs: DAQP's is the
fastest path, Clarabel's takes second-order cones), CasADi conic plugins as ``casadi:<plugin>`` and,
with the optional ``alglib`` extra, ALGLIB's dense QP solvers as ``alglib:<algorithm>``.
Each backend family is imported in its own try block, so a package that is missing (or broken)
removes only its names. A name is usable when its adapter imports and solves a tiny QP correctly;
the check runs once per process. Capabilities (second-order cones, warm start) are the adapter
class's attributes.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import lru_cache

import numpy as np

from robots.errors import UnknownNameError, WaiterError

from ..quiet import quiet_c_stdout
from .base import QPData, SolverAdapter
from .settings import CLOSED_LOOP

FAMILIES: dict[str, tuple[str, str]] = {
    # family: (adapter module, adapter class)
    "daqp": ("wbc.solvers.daqp_direct", "DaqpAdapter"),
    "clarabel": ("wbc.solvers.clarabel_conic", "ClarabelAdapter"),
    "qpsolvers": ("wbc.solvers.qpsolvers_backend", "QpsolversAdapter"),
    "casadi": ("wbc.solvers.casadi_conic", "CasadiConicAdapter"),
    "alglib": ("wbc.solvers.alglib_qp", "AlglibAdapter"),
}
"""The adapter families; each is imported alone (a failing import removes only that family)."""
EXTRA_SOLVERS = {"piqp": "piqp", "proxqp": "proxsuite", "osqp": "osqp", "quadprog": "quadprog", "highs": "highspy"}
"""Backends of the ``solvers`` extra (name: its PyPI package); DAQP and Clarabel are always installed."""
ALGLIB_EXTRA = "pip install 'legged-waiter[alglib]' (xalglib, ALGLIB's free edition: GPLv3)"
"""How to get the ``alglib:<algorithm>`` names (an optional extra, never a default: its license)."""
OWN_API = ("daqp", "clarabel")
"""Backends with an adapter of their own: qpsolvers' adapter does not offer these names."""


def _load(family: str):
    module, cls = FAMILIES[family]
    try:
        return getattr(importlib.import_module(module), cls)
    except Exception:  # noqa: BLE001 - a missing or broken backend package removes that family only
        return None


@lru_cache(maxsize=1)
def candidates() -> dict[str, Callable[..., SolverAdapter]]:
    """Every solver name whose adapter family imports here, with a factory for its adapter
    (``factory(settings=CLOSED_LOOP)``, a profile of :mod:`wbc.solvers.settings`)."""
    out: dict[str, Callable[[], SolverAdapter]] = {}
    for family in OWN_API:
        cls = _load(family)
        if cls is not None:
            out[family] = cls
    qps = _load("qpsolvers")
    if qps is not None:
        import qpsolvers

        for name in sorted(qpsolvers.available_solvers):
            if name not in OWN_API:
                out[name] = (lambda settings=CLOSED_LOOP, n=name: qps(n, settings))
    conic = _load("casadi")
    if conic is not None:
        import casadi as ca

        from .casadi_conic import CANDIDATES

        for plugin in CANDIDATES:
            if ca.has_conic(plugin):
                out[f"casadi:{plugin}"] = (lambda settings=CLOSED_LOOP, p=plugin: conic(p, settings))
    alglib = _load("alglib")
    if alglib is not None:
        from .alglib_qp import ALGORITHMS

        for algorithm in ALGORITHMS:
            out[f"alglib:{algorithm}"] = (lambda settings=CLOSED_LOOP, a=algorithm: alglib(a, settings))
    return out


def _tiny_qp() -> QPData:
    H = np.diag([2.0, 1.0, 1.0])
    return QPData(
        H=H, g=np.array([-1.0, 0.0, 1.0]), A_eq=np.array([[1.0, 1.0, 0.0]]), b_eq=np.array([1.0]),
        A_in=np.array([[0.0, 1.0, 1.0]]), l_in=np.array([-np.inf]), u_in=np.array([2.0]),
        lbz=np.array([0.0, 0.0, -np.inf]), ubz=np.array([np.inf, np.inf, 0.0]),
    )


@lru_cache(maxsize=1)
def usable_solvers() -> tuple[str, ...]:
    """Solver names that import and solve a tiny QP correctly on this machine."""
    qp = _tiny_qp()
    expected = np.array([2.0 / 3.0, 1.0 / 3.0, -1.0])
    ok = []
    for name, factory in candidates().items():
        try:
            with quiet_c_stdout():
                sol = factory().solve(qp)
        except Exception:  # noqa: BLE001 - an adapter that cannot even be built is not usable
            continue
        if sol.success and np.allclose(sol.x, expected, atol=1e-4):
            ok.append(name)
    return tuple(ok)


def solver_class(name: str) -> type[SolverAdapter]:
    """The adapter class behind ``name`` (for its capabilities); the name must be a candidate."""
    family = name if name in OWN_API else next((f for f in ("casadi", "alglib") if name.startswith(f"{f}:")), "qpsolvers")
    return _load(family)


def supports_soc(name: str) -> bool:
    """Whether the backend ``name`` takes second-order cones (the exact friction cone)."""
    cls = solver_class(name)
    return bool(cls is not None and cls.supports_soc)


def require_solver(name: str, *, soc: bool = False, key: str = "controller.solver") -> None:
    """Raise a clear error unless ``name`` is usable here (and handles SOC cones when ``soc``)."""
    usable = usable_solvers()
    if name not in usable and name in EXTRA_SOLVERS and name not in candidates():
        raise WaiterError(f"{key} = {name!r} needs the {EXTRA_SOLVERS[name]} package: pip install 'legged-waiter[solvers]' "
                          f"(usable here: {', '.join(usable)})")
    if name not in usable and name.startswith("alglib:") and _load("alglib") is None:
        raise WaiterError(f"{key} = {name!r} needs ALGLIB: {ALGLIB_EXTRA} (usable here: {', '.join(usable)})")
    if name not in usable:
        raise UnknownNameError(key, name, usable)
    if soc and not supports_soc(name):
        raise WaiterError(
            f"{key} = {name!r} cannot handle controller.cone = 'exact' (second-order cones); "
            f"use one of: {', '.join(repr(s) for s in usable if supports_soc(s))}"
        )


def make_solver(name: str, *, soc: bool = False, settings: str = CLOSED_LOOP) -> SolverAdapter:
    """The adapter for ``name`` with settings profile ``settings``; a clear error if unknown,
    unusable, or without SOC when needed."""
    require_solver(name, soc=soc)
    return candidates()[name](settings)
