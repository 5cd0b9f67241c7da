"""QP solver adapters: one module per backend family, one :class:`Solution` shape."""

from .base import QPData, Solution, SolverAdapter
from .registry import SOC_SOLVERS, make_solver, usable_solvers

__all__ = ["SOC_SOLVERS", "QPData", "Solution", "SolverAdapter", "make_solver", "usable_solvers"]
