"""Adapter for every qpsolvers backend (daqp, piqp, proxqp, osqp, quadprog, clarabel, highs, ...)."""

from __future__ import annotations

import time
import warnings

import numpy as np
import qpsolvers
import scipy.sparse as sp

from ..quiet import quiet_if
from .base import QPData, Solution, SolverAdapter

# Backends whose qpsolvers interface uses the initial guess.
WARM_STARTED = {"osqp", "proxqp", "piqp", "highs", "qpalm", "gurobi", "mosek", "scs"}
NOISY = {"highs"}  # prints a banner from C
# Solver options: quiet, and tolerances tight enough for the closed loop.
OPTIONS = {
    "osqp": dict(eps_abs=1e-7, eps_rel=1e-7, max_iter=20000, polish=True, verbose=False),
    "proxqp": dict(eps_abs=1e-8, eps_rel=0.0, max_iter=1000, verbose=False),  # bounded: an infeasible QP otherwise runs for minutes
    "piqp": dict(verbose=False),
    "clarabel": dict(verbose=False),
    "highs": dict(verbose=False, log_to_console=False, output_flag=False, time_limit=0.1, qp_iteration_limit=20000),
    "scs": dict(verbose=False, eps_abs=1e-7, eps_rel=1e-7),
}


class QpsolversAdapter(SolverAdapter):
    """l <= A_in z <= u becomes G z <= h (finite sides only); bounds pass as lb/ub."""

    def __init__(self, backend: str) -> None:
        self.name = backend
        self.backend = backend
        self.supports_warm_start = backend in WARM_STARTED
        self.options = OPTIONS.get(backend, {})
        self.sparse = backend in qpsolvers.sparse_solvers and backend not in qpsolvers.dense_solvers

    def solve(self, qp: QPData, x0: np.ndarray | None = None) -> Solution:
        problem = to_qpsolvers_problem(qp)
        if self.sparse:
            problem.P, problem.G = sp.csc_matrix(problem.P), sp.csc_matrix(problem.G)
            problem.A = sp.csc_matrix(problem.A) if problem.A is not None else None
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with quiet_if(self.backend in NOISY):
                    init = x0 if self.supports_warm_start else None
                    sol = qpsolvers.solve_problem(problem, solver=self.backend, initvals=init, **self.options)
        except Exception as exc:  # a backend error is a failed solve, never a crash
            return Solution(None, f"error: {type(exc).__name__}: {exc}", False, time.perf_counter() - t0, solver=self.name)
        elapsed = time.perf_counter() - t0
        found = bool(sol.found) and sol.x is not None and bool(np.all(np.isfinite(sol.x)))
        solve_time = getattr(sol, "solve_time", None) or elapsed
        return Solution(
            sol.x if found else None,
            "optimal" if found else "failed",
            found,
            float(solve_time),
            iterations=_iterations(sol.extras or {}),
            primal_residual=qp.primal_residual(sol.x) if found else float("inf"),
            dual_residual=_dual_residual(sol) if found else float("nan"),
            solver=self.name,
        )


def to_qpsolvers_problem(qp: QPData) -> qpsolvers.Problem:
    """The QP in qpsolvers' form: two-sided rows split into G x <= h (infinite sides dropped);
    fixed variables (lb = ub, e.g. a swinging foot's force) become equality rows, because two
    opposite bounds on one variable are degenerate for several active-set back ends (quadprog)."""
    up, lo = np.isfinite(qp.u_in), np.isfinite(qp.l_in)
    G = np.vstack([qp.A_in[up], -qp.A_in[lo]])
    h = np.concatenate([qp.u_in[up], -qp.l_in[lo]])
    fixed = qp.lbz == qp.ubz
    A = np.vstack([qp.A_eq, np.eye(qp.n)[fixed]])
    b = np.concatenate([qp.b_eq, qp.lbz[fixed]])
    lb = np.where(fixed, -np.inf, qp.lbz)
    ub = np.where(fixed, np.inf, qp.ubz)
    return qpsolvers.Problem(qp.H, qp.g, G, h, A if b.size else None, b if b.size else None, lb, ub)


def _dual_residual(sol: qpsolvers.Solution) -> float:
    try:
        return float(sol.dual_residual())
    except Exception:  # some backends do not return every dual vector
        return float("nan")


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
