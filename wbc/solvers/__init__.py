"""QP solver adapters: one module per backend family, one :class:`Solution` shape."""

from .base import QPData, RawResult, Solution, SolverAdapter
from .registry import make_solver, require_solver, supports_soc, usable_solvers

__all__ = ["QPData", "RawResult", "Solution", "SolverAdapter", "make_solver", "require_solver", "supports_soc", "usable_solvers"]
