"""Adapter for every qpsolvers backend (piqp, proxqp, osqp, quadprog, highs, ...)."""

from __future__ import annotations

import numpy as np
import qpsolvers
import scipy.sparse as sp

from .base import QPData, RawResult, SolverAdapter
from .rows import equalities_first, fixed_as_equalities, one_sided
from .settings import CLOSED_LOOP, backend_options

# Backends whose qpsolvers interface uses the initial guess.
WARM_STARTED = {"osqp", "proxqp", "piqp", "highs", "qpalm", "gurobi", "mosek", "scs"}
NOISY = {"highs"}  # prints a banner from C
# Options beside the settings profile's tolerances: quiet, OSQP's solution polishing.
QUIET = {
    "osqp": dict(polish=True, verbose=False),
    "highs": dict(verbose=False, log_to_console=False, output_flag=False),
}


def to_qpsolvers_problem(qp: QPData) -> qpsolvers.Problem:
    """The QP in qpsolvers' form: rows with equal sides and fixed variables (lb = ub) as equality
    rows, the other two-sided rows as G x <= h (infinite sides dropped)."""
    qp = equalities_first(qp)
    G, h = one_sided(qp.A_in, qp.l_in, qp.u_in)
    A, b, lb, ub = fixed_as_equalities(qp)
    return qpsolvers.Problem(np.ascontiguousarray(qp.H), qp.g, G, h, A if b.size else None, b if b.size else None, lb, ub)


class QpsolversAdapter(SolverAdapter):
    """The QP through :func:`qpsolvers.solve_problem` with the backend's name."""

    def __init__(self, backend: str, settings: str = CLOSED_LOOP) -> None:
        self.name = backend
        self.backend = backend
        self.supports_warm_start = backend in WARM_STARTED
        self.noisy = backend in NOISY
        self.options = {"verbose": False, **QUIET.get(backend, {}), **backend_options(backend, settings)}
        self.sparse = backend in qpsolvers.sparse_solvers and backend not in qpsolvers.dense_solvers

    def _solve(self, qp: QPData, x0: np.ndarray | None) -> RawResult:
        problem = to_qpsolvers_problem(qp)
        if self.sparse:
            problem.P, problem.G = sp.csc_matrix(problem.P), sp.csc_matrix(problem.G)
            problem.A = sp.csc_matrix(problem.A) if problem.A is not None else None
        sol = qpsolvers.solve_problem(problem, solver=self.backend, initvals=x0, **self.options)
        found = bool(sol.found) and sol.x is not None
        return RawResult(sol.x, found, "optimal" if found else "failed", getattr(sol, "solve_time", None),
                         _iterations(sol.extras or {}), None)


def _iterations(extras: dict) -> int:
    """Iteration count from a backend's extras, when it reports one."""
    for key in ("iter", "iterations", "iter_count"):
        if key in extras:
            it = np.asarray(extras[key]).ravel()
            return int(it[0]) if it.size else -1
    info = extras.get("info")
    for attr in ("iter", "iterations", "iter_count"):
        if info is not None and hasattr(info, attr):
            return int(getattr(info, attr))
    return -1
