"""DAQP on the whole-body QP in its least-distance form, with the Hessian's block structure
(``controller.tick = "structured"``; the C code: ``structured_daqp.c``).

DAQP solves min 1/2 z'Hz + g'z by the least-distance problem of u = R z + R^-T g (H = R'R): its own
set-up forms R, R^-1 and M = A R^-1 densely, every tick here (H changes with the state), and that is
most of its time on these QPs (one or two active-set iterations at the median). The QP's H is block
diagonal: the accelerations and the contact forces have no cross term in the cost (paper eq. (12):
the tasks are in accelerations or in forces, the regularisation diagonal), so R and R^-1 are block
diagonal too. The C code forms them block by block and M from A's nonzeros, and gives DAQP the
least-distance problem itself, which DAQP then solves without a factorisation of its own. Same QP,
same solver, the same solution to DAQP's tolerance; the blocks are read off H's symbolic sparsity.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import casadi as ca
import numpy as np

from ..codegen import NativeCall, daqp_link, load_source

SOURCE = Path(__file__).with_name("structured_daqp.c")
_LIBRARY: ctypes.CDLL | None = None


def hessian_blocks(sparsity: ca.Sparsity) -> np.ndarray:
    """``block_end[j]``: one past the last variable of variable j's diagonal block, for the finest
    split of the variables into consecutive blocks with no nonzero of H across two of them."""
    n = sparsity.size1()
    reach = np.arange(n)  # the farthest column each row touches, at least itself
    rows, cols = sparsity.get_triplet()
    np.maximum.at(reach, np.asarray(rows), np.asarray(cols))
    np.maximum.at(reach, np.asarray(cols), np.asarray(rows))
    ends, start, far = np.zeros(n, dtype=np.int32), 0, 0
    for j in range(n):
        far = max(far, int(reach[j]))
        if far == j:  # nothing in rows start..j reaches past j: a block ends here
            ends[start : j + 1] = j + 1
            start = j + 1
    return ends


def _library() -> ctypes.CDLL:
    global _LIBRARY
    if _LIBRARY is None:
        lib = load_source(SOURCE, daqp_link())
        ptr = ctypes.c_void_p
        lib.wbc_ldp_new.restype = ptr
        lib.wbc_ldp_new.argtypes = [ctypes.c_int, ctypes.c_int, ptr, *([ptr] * 9), ctypes.c_double, ctypes.c_int]
        lib.wbc_ldp_solve.restype = ctypes.c_int
        lib.wbc_ldp_solve.argtypes = [ptr]
        lib.wbc_ldp_free.argtypes = [ptr]
        lib.wbc_tick_new.restype = ptr
        lib.wbc_tick_new.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr, ctypes.c_int, ptr, ptr, ctypes.c_int, ptr, ptr]
        lib.wbc_tick_step.restype = ctypes.c_int
        lib.wbc_tick_step.argtypes = [ptr, ctypes.c_double]
        lib.wbc_tick_free.argtypes = [ptr]
        _LIBRARY = lib
    return _LIBRARY


class StructuredDaqp:
    """One QP's solver over the caller's buffers (flat float64, CasADi's column-major layout): H
    (n x n), g, A (m x n), lba, uba, lbz, ubz; it writes ``x``. Calling solves and returns 0 on an
    optimum; :attr:`violation`, :attr:`exitflag`, :attr:`iterations`, :attr:`seconds` describe the
    last call."""

    def __init__(self, sparsity_h: ca.Sparsity, m: int, buffers: dict[str, np.ndarray], x: np.ndarray,
                 primal_tol: float | None, iter_limit: int) -> None:
        self.n = n = sparsity_h.size1()
        self.block_end = hessian_blocks(sparsity_h)
        sizes = {"H": n * n, "g": n, "A": m * n, "lba": m, "uba": m, "lbz": n, "ubz": n}
        for key, size in sizes.items():
            b = buffers[key]
            if b.dtype != np.float64 or not b.flags.c_contiguous or b.size != size:
                raise ValueError(f"structured DAQP: buffer {key} must hold {size} contiguous floats")
        if x.size != n or x.dtype != np.float64 or not x.flags.c_contiguous:
            raise ValueError(f"structured DAQP: x must hold {n} contiguous floats")
        self._keep = (buffers, x)  # the C side holds their addresses
        self.info = np.zeros(4)
        self._lib = _library()
        addr = lambda a: a.ctypes.data  # noqa: E731
        self._handle = self._lib.wbc_ldp_new(n, m, addr(self.block_end), *(addr(buffers[k]) for k in sizes), addr(x),
                                             addr(self.info), float(primal_tol or 0.0), int(iter_limit))
        if not self._handle:
            raise MemoryError("structured DAQP: out of memory")
        self._solve = self._lib.wbc_ldp_solve

    def __call__(self) -> int:
        return self._solve(self._handle)

    violation = property(lambda self: float(self.info[0]), doc="the solution's largest violation of the QP's rows and bounds")
    exitflag = property(lambda self: int(self.info[1]), doc="DAQP's exit flag (1 optimal; -9 H not positive definite)")
    iterations = property(lambda self: int(self.info[2]), doc="DAQP's iterations")
    seconds = property(lambda self: float(self.info[3]), doc="the wall time of the last call (s)")

    def __del__(self) -> None:
        handle, self._handle = getattr(self, "_handle", None), None
        if handle:
            self._lib.wbc_ldp_free(handle)


class StructuredTick:
    """The QP function, this solve and the post function in one call from Python (``wbc_tick_step``):
    the QP's data evaluated into the solver's buffers, solved, and on an optimum within ``tol`` the
    solution copied to ``x`` (the post function's input), the post function evaluated and its flat
    outputs ``computed`` copied to ``applied``, the observer's next integral ``obs_next`` to
    ``obs_int``. Calling returns 0 (applied), 1 (solved, violation above ``tol``: the caller
    judges and applies) or 2 (not solved); the solver's :attr:`~StructuredDaqp.violation` and
    exit flag describe the solve as they do when it is called alone."""

    def __init__(self, solver: StructuredDaqp, qp: NativeCall, post: NativeCall, x: np.ndarray, applied: np.ndarray,
                 computed: np.ndarray, obs_int: np.ndarray | None, obs_next: np.ndarray | None) -> None:
        for a in (x, applied, computed, *((obs_int, obs_next) if obs_int is not None else ())):
            if a.dtype != np.float64 or not a.flags.c_contiguous:
                raise ValueError("structured tick: every array must be contiguous floats")
        if applied.size != computed.size or x.size != solver.n:
            raise ValueError("structured tick: the applied and computed outputs, x and the solution must match in size")
        n_obs = 0 if obs_int is None else obs_int.size
        if obs_int is not None and obs_next.size != n_obs:
            raise ValueError("structured tick: the observer's integral and its next value must match in size")
        self._keep = (solver, qp, post, x, applied, computed, obs_int, obs_next)
        lib = solver._lib
        observer = (obs_int.ctypes.data, obs_next.ctypes.data) if n_obs else (None, None)
        self._handle = lib.wbc_tick_new(solver._handle, qp.address, ctypes.addressof(qp.pointers), post.address,
                                        ctypes.addressof(post.pointers), x.ctypes.data, applied.size, applied.ctypes.data,
                                        computed.ctypes.data, n_obs, *observer)
        if not self._handle:
            raise MemoryError("structured tick: out of memory")
        self._lib = lib
        self._step = lib.wbc_tick_step

    def __call__(self, tol: float) -> int:
        return self._step(self._handle, tol)

    def __del__(self) -> None:
        handle, self._handle = getattr(self, "_handle", None), None
        if handle:
            self._lib.wbc_tick_free(handle)
